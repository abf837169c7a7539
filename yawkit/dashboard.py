"""The case dashboard: a notebook served by Voilà on the loopback interface.

``yawkit dashboard CASE.toml`` serves the case notebook (notebook 03) with its
code hidden, on ``127.0.0.1`` and a free port, and prints the URL. The case
file reaches the notebook's kernel through the environment variable
``YAWKIT_CASE`` (an absolute path); the folder the report button writes to
comes in ``YAWKIT_REPORT_DIR``. No browser is opened unless asked for.

Voilà runs in a child process in its own process group. It stops on
:meth:`Dashboard.stop` (SIGTERM, so that Voilà shuts its kernels down, then
SIGKILL after a grace period), and also by itself when the process that
started it dies. The page is rendered with the ``yawkit`` Voilà template
(``yawkit/data/voila/templates/yawkit``): Voilà's lab template without its links to a
CDN, so that the dashboard works on a machine with no network.

Widget contract for dashboard notebooks (the browser tests and
``benchmarks/bench_dashboard.py`` find the widgets by these CSS classes, set
with ``widget.add_class``): ``yawkit-pitch`` and ``yawkit-p-percent`` (the
sliders the tests move), ``yawkit-overlay`` (the overlay image),
``yawkit-numbers`` (the comparison numbers), ``yawkit-report-button`` (writes
the report into ``YAWKIT_REPORT_DIR``) and ``yawkit-case`` (shows the case
file's name). The case notebook adds ``yawkit-pitch-text`` (the exact T
[mm]), ``yawkit-pattern``, ``yawkit-status`` (the settings in use, next to
the controls), ``yawkit-live`` (critical speed and slips),
``yawkit-report-status`` and the click tool's classes (:mod:`yawkit.digitise`).
Cells tagged ``yawkit-dashboard-hide`` run but are not shown.
"""

from __future__ import annotations

import ipaddress
import os
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
import webbrowser
from dataclasses import dataclass, field
from importlib.util import find_spec
from pathlib import Path

ENV_CASE = "YAWKIT_CASE"
ENV_REPORT_DIR = "YAWKIT_REPORT_DIR"
TEMPLATE = "yawkit"
NOTEBOOK_NAME = "03_case_analysis.ipynb"
# root of the Jupyter data folder that holds voila/templates/yawkit
_TEMPLATE_ROOT = Path(__file__).resolve().parent / "data"
_READY_LINE = b"is running at"


def default_notebook() -> Path:
    """The case notebook the dashboard serves (``notebooks/03_case_analysis.ipynb``).

    Raises
    ------
    ValueError
        If the notebook is not there (it ships with the source tree, not yet
        with an installed wheel); pass ``notebook=`` (``--notebook``) then.
    """
    path = Path(__file__).resolve().parents[1] / "notebooks" / NOTEBOOK_NAME
    if not path.is_file():
        raise ValueError(
            f"notebook: the case notebook {NOTEBOOK_NAME} is not at {path}; "
            "give one with --notebook"
        )
    return path


def free_port(host: str = "127.0.0.1") -> int:
    """A TCP port on ``host`` that nothing listens on right now (the OS picks it)."""
    with socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET) as s:
        s.bind((host, 0))
        return int(s.getsockname()[1])


def _check_loopback(host: str) -> None:
    try:
        ok = ipaddress.ip_address(host).is_loopback
    except ValueError:
        ok = False
    if not ok:
        raise ValueError(
            f"host: the dashboard serves only a loopback address such as 127.0.0.1, got {host!r}"
        )


#: a kernel whose page is gone is stopped after this long without activity [s]
CULL_IDLE_TIMEOUT = 120.0
#: how often the server looks for such kernels [s]
CULL_INTERVAL = 30.0


def voila_command(
    notebook: Path,
    port: int,
    host: str = "127.0.0.1",
    cull_idle_timeout: float = CULL_IDLE_TIMEOUT,
    cull_interval: float = CULL_INTERVAL,
) -> list[str]:
    """The command line of the child process that runs Voilà (see :func:`_child_main`).

    Closing a page normally tells Voilà to shut its kernel down; a page that
    goes without saying so (a crashed or killed browser, a lost connection)
    leaves a kernel that Jupyter's culler stops once it has had no
    connection and no activity for ``cull_idle_timeout`` [s], checked every
    ``cull_interval`` [s]. A page that is open is never culled.

    The page is rendered progressively: the widgets show while the cells
    still run, so the case page appears before its analysis is done.
    """
    if not (cull_idle_timeout > 0 and cull_interval > 0):
        raise ValueError(
            f"cull_idle_timeout and cull_interval must be positive [s], got "
            f"{cull_idle_timeout!r} and {cull_interval!r}"
        )
    return [
        sys.executable,
        "-c",
        "from yawkit.dashboard import _child_main; _child_main()",
        str(os.getpid()),
        str(notebook),
        "--no-browser",
        f"--port={port}",
        f"--Voila.ip={host}",
        "--Voila.port_retries=0",  # a taken port is an error, not a silent move
        f"--template={TEMPLATE}",
        "--show_tracebacks=True",  # loopback only: the analyst sees why a cell failed
        "--VoilaConfiguration.progressive_rendering=True",
        # the culler takes whole seconds
        f"--MappingKernelManager.cull_idle_timeout={max(1, round(cull_idle_timeout))}",
        f"--MappingKernelManager.cull_interval={max(1, round(cull_interval))}",
        "--MappingKernelManager.cull_connected=False",
        "--MappingKernelManager.cull_busy=False",
    ]


def _child_main() -> None:
    """Run Voilà, and stop it when the parent process (``argv[1]``) is gone.

    Voilà stops on SIGTERM and then shuts its kernels down; we send it to
    ourselves when the parent dies, so that a killed test run or a closed
    terminal leaves no server behind.
    """
    parent = int(sys.argv[1])

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(0.5)
        os.kill(os.getpid(), signal.SIGTERM)

    threading.Thread(target=watch, name="yawkit-parent-watch", daemon=True).start()
    from voila.app import main

    sys.argv = ["voila", *sys.argv[2:]]
    main()


def _descendants(pid: int) -> list[int]:
    """Process ids below ``pid`` (Linux ``/proc``; empty elsewhere)."""
    children: dict[int, list[int]] = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            text = stat.read_text()
        except OSError:
            continue
        fields = text[text.rindex(")") + 2 :].split()
        children.setdefault(int(fields[1]), []).append(int(stat.parent.name))
    out, todo = [], [pid]
    while todo:
        for child in children.get(todo.pop(), []):
            out.append(child)
            todo.append(child)
    return out


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:  # a zombie is gone for our purposes
        return Path(f"/proc/{pid}/stat").read_text().split(") ")[1][0] != "Z"
    except (OSError, IndexError):
        return True


@dataclass
class Dashboard:
    """A running dashboard server. Use :func:`launch` to start one.

    It is a context manager: leaving the ``with`` block stops the server.
    """

    url: str
    port: int
    notebook: Path
    case: Path
    report_dir: Path
    log_path: Path
    process: subprocess.Popen = field(repr=False)
    _own_log: bool = field(default=False, repr=False)

    @property
    def running(self) -> bool:
        """True while the Voilà process has not exited."""
        return self.process.poll() is None

    def log_text(self) -> str:
        """What Voilà has written to its log so far."""
        try:
            return self.log_path.read_bytes().decode("utf-8", "replace")
        except OSError:
            return ""

    def stop(self, timeout: float = 10.0) -> int:
        """Stop Voilà and its kernels; return Voilà's exit code.

        SIGTERM first, so that Voilà shuts its kernels down; after ``timeout``
        seconds [s] SIGKILL to its process group and to any kernel left over.
        Safe to call more than once.
        """
        proc = self.process
        family = _descendants(proc.pid) if proc.poll() is None else []
        if proc.poll() is None:
            try:
                os.killpg(proc.pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
            try:
                proc.wait(timeout)
            except subprocess.TimeoutExpired:
                try:
                    os.killpg(proc.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                proc.wait(5.0)
        deadline = time.monotonic() + 5.0
        while any(_alive(p) for p in family) and time.monotonic() < deadline:
            time.sleep(0.1)
        for pid in family:  # kernels run in sessions of their own
            if _alive(pid):
                try:
                    os.kill(pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
        if self._own_log:
            self.log_path.unlink(missing_ok=True)
        return int(proc.returncode)

    def __enter__(self) -> Dashboard:
        return self

    def __exit__(self, *exc) -> None:
        self.stop()


def launch(
    case: str | os.PathLike,
    notebook: str | os.PathLike | None = None,
    *,
    report_dir: str | os.PathLike | None = None,
    host: str = "127.0.0.1",
    port: int | None = None,
    startup_timeout: float = 60.0,
    log_path: str | os.PathLike | None = None,
    env: dict[str, str] | None = None,
    cull_idle_timeout: float = CULL_IDLE_TIMEOUT,
    cull_interval: float = CULL_INTERVAL,
) -> Dashboard:
    """Start Voilà on ``notebook`` for ``case`` and return once it accepts connections.

    Parameters
    ----------
    case : path-like
        The case TOML file; its absolute path goes to the kernel in ``YAWKIT_CASE``.
    notebook : path-like, optional
        The notebook to serve (default: :func:`default_notebook`).
    report_dir : path-like, optional
        Folder the report button writes to, in ``YAWKIT_REPORT_DIR``
        (default ``./yawkit-report``; created by the notebook when it writes).
    host : str
        Loopback address to listen on (default ``127.0.0.1``).
    port : int, optional
        TCP port (default: a free one, picked again if it is taken meanwhile).
    startup_timeout : float
        Longest wait for the server to listen [s].
    log_path : path-like, optional
        File for Voilà's output (default: a temporary file removed on stop).
    env : dict, optional
        Extra environment variables for Voilà and its kernels.
    cull_idle_timeout, cull_interval : float
        The kernel of a page that was closed without telling the server is
        stopped after ``cull_idle_timeout`` [s] idle and unconnected, looked
        for every ``cull_interval`` [s] (see :func:`voila_command`).

    Returns
    -------
    Dashboard
        The running server; call :meth:`Dashboard.stop` (or use ``with``).

    Raises
    ------
    ValueError
        Missing or unreadable case file or notebook, a host that is not a
        loopback address, or Voilà not installed.
    RuntimeError
        Voilà exited before it served; the message ends with its log.
    TimeoutError
        Voilà did not listen within ``startup_timeout``.
    """
    from yawkit.io.tomlio import load_toml

    _check_loopback(host)
    if port is not None and not 0 < int(port) < 65536:
        raise ValueError(f"port must be in 1..65535, got {port!r}")
    if not startup_timeout > 0:
        raise ValueError(f"startup_timeout must be positive, got {startup_timeout!r}")
    case = Path(case).resolve()
    load_toml(case)  # a missing or broken case file fails here, in one line
    notebook = default_notebook() if notebook is None else Path(notebook).resolve()
    if not notebook.is_file():
        raise ValueError(f"notebook: {notebook}: file not found")
    if find_spec("voila") is None:
        raise ValueError("the dashboard needs Voilà: pip install 'yawkit[dashboard]'")
    voila_command(notebook, 1, host, cull_idle_timeout, cull_interval)  # checks the values
    report_dir = Path("yawkit-report" if report_dir is None else report_dir).resolve()
    child_env = {**os.environ, **(env or {})}
    child_env[ENV_CASE] = str(case)
    child_env[ENV_REPORT_DIR] = str(report_dir)
    child_env["JUPYTER_PATH"] = os.pathsep.join(
        p for p in (str(_TEMPLATE_ROOT), child_env.get("JUPYTER_PATH", "")) if p
    )
    child_env["PYTHONUNBUFFERED"] = "1"
    own_log = log_path is None
    if own_log:
        fd, name = tempfile.mkstemp(prefix="yawkit-dashboard-", suffix=".log")
        os.close(fd)
        log_path = name
    log_path = Path(log_path)

    attempts = 1 if port is not None else 3
    for attempt in range(attempts):
        use_port = free_port(host) if port is None else int(port)
        with log_path.open("wb") as log:
            proc = subprocess.Popen(
                voila_command(notebook, use_port, host, cull_idle_timeout, cull_interval),
                stdin=subprocess.DEVNULL,
                stdout=log,
                stderr=subprocess.STDOUT,
                env=child_env,
                cwd=notebook.parent,
                start_new_session=True,  # own process group: stop() signals all of it
            )
        url_host = f"[{host}]" if ":" in host else host
        board = Dashboard(
            url=f"http://{url_host}:{use_port}/",
            port=use_port,
            notebook=notebook,
            case=case,
            report_dir=report_dir,
            log_path=log_path,
            process=proc,
        )
        deadline = time.monotonic() + startup_timeout
        try:
            while time.monotonic() < deadline:
                if proc.poll() is not None:
                    break
                if _READY_LINE in log_path.read_bytes() and _accepts(host, use_port):
                    board._own_log = own_log
                    return board
                time.sleep(0.1)
        except BaseException:  # Ctrl-C while waiting: leave no server behind
            board._own_log = own_log
            board.stop(5.0)
            raise
        text = board.log_text()
        if proc.poll() is None:
            board.stop(5.0)
            if own_log:
                log_path.unlink(missing_ok=True)
            raise TimeoutError(
                f"Voilà did not listen on {board.url} within {startup_timeout:g} s; "
                f"its log:\n{text[-3000:]}"
            )
        if "no available port" in text and attempt + 1 < attempts:
            continue  # someone took the free port between our pick and Voilà's bind
        if own_log:
            log_path.unlink(missing_ok=True)
        raise RuntimeError(
            f"Voilà exited with code {proc.returncode} before serving {notebook.name}; "
            f"its log:\n{text[-3000:]}"
        )
    raise AssertionError("unreachable")  # pragma: no cover


def _accepts(host: str, port: int) -> bool:
    try:
        with socket.create_connection((host, port), timeout=0.5):
            return True
    except OSError:
        return False


def serve(
    case: str | os.PathLike,
    notebook: str | os.PathLike | None = None,
    *,
    report_dir: str | os.PathLike | None = None,
    port: int | None = None,
    open_browser: bool = False,
    startup_timeout: float = 60.0,
) -> int:
    """Run the dashboard until Ctrl-C (or SIGTERM), printing its URL; return 0.

    The same parameters as :func:`launch`. Voilà's own output is not shown;
    if the server dies, its log is printed and the exit code is 1.
    """
    try:
        board = launch(
            case, notebook, report_dir=report_dir, port=port, startup_timeout=startup_timeout
        )
    except KeyboardInterrupt:
        print("yawkit dashboard: interrupted", file=sys.stderr)
        return 130
    stop_now = threading.Event()
    previous = signal.signal(signal.SIGTERM, lambda *_: stop_now.set())
    try:
        print(f"yawkit dashboard for {board.case.name}: {board.url}", flush=True)
        print(f"reports go to {board.report_dir}; press Ctrl-C to stop", flush=True)
        if open_browser:
            webbrowser.open(board.url)
        while board.running and not stop_now.wait(0.5):
            pass
        if not board.running:
            print(board.log_text()[-3000:], file=sys.stderr)
            print("yawkit dashboard: the server stopped", file=sys.stderr)
            return 1
    except KeyboardInterrupt:
        pass
    finally:
        signal.signal(signal.SIGTERM, previous)
        board.stop()
    print("yawkit dashboard: stopped", flush=True)
    return 0
