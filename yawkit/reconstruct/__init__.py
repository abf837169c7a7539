"""Reconstruct the maneuver from the marks: the speed at their start with a calibrated interval.

Plain functions (numpy, scipy, pandas; ``cma`` and ``emcee`` for the search
and the posterior, imported when used, with a clear message when missing):

* :mod:`~yawkit.reconstruct.params` - parameter vector <-> Maneuver;
* :mod:`~yawkit.reconstruct.forward` - the forward model on the fast vehicle
  model: theta, S and path offsets at the measured stations, start times;
* :mod:`~yawkit.reconstruct.likelihood` - robust (Student-t) likelihood, each
  term weighted by its own SD, with a model-discrepancy factor per type;
* :mod:`~yawkit.reconstruct.fit` - CMA-ES search, least-squares polish,
  emcee posterior, summaries and verdicts; every model evaluation goes
  through a ``map_fn`` handed in by the orchestrator;
* :mod:`~yawkit.reconstruct.run` - the whole chain, with one-line failures;
* :mod:`~yawkit.reconstruct.synthetic` - synthetic truths for tests and
  calibration.
"""

from yawkit.reconstruct.fit import serial_map, summarise
from yawkit.reconstruct.forward import MarkEvidence, Problem, marking, predict
from yawkit.reconstruct.params import maneuver_from_vector, parameter_space
from yawkit.reconstruct.run import (
    Reconstruction,
    ReconstructionError,
    make_problem,
    mark_evidence,
    reconstruct,
)

__all__ = [
    "MarkEvidence",
    "Problem",
    "Reconstruction",
    "ReconstructionError",
    "make_problem",
    "maneuver_from_vector",
    "mark_evidence",
    "marking",
    "parameter_space",
    "predict",
    "reconstruct",
    "serial_map",
    "summarise",
]
