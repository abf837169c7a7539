"""Vehicle dynamics: full 3D and fast planar models on TMeasy tires, producing WheelTracks.

* :func:`simulate` runs the full model (3D chassis, 4 suspension travels, 4
  wheel spins, TMeasy tire dynamics; :mod:`yawkit.vehicle.full`) or the fast
  planar one (:mod:`yawkit.vehicle.planar`) on a :class:`Maneuver` and returns
  a :class:`SimResult` with a ``body`` table and a ``wheels`` WheelTrack.
* :func:`wheel_tracks_from_motion` makes the WheelTrack of measured or
  imported body motion (eq. 27 of the reference paper, its Stage 1).
* Parameter files are read by :func:`yawkit.parameters.load_vehicle` /
  :func:`yawkit.parameters.builtin_vehicle` and a case file by
  :func:`yawkit.case_file.load_case` (orchestration: the physics does no
  file I/O).
"""

from yawkit.vehicle.maneuver import (
    BodyObs,
    CircleDriver,
    Maneuver,
    SpeedHold,
    TimeTable,
    brake_torque,
    constant_brake,
    ramp_steer,
    step_steer,
)
from yawkit.vehicle.motion import wheel_tracks_from_motion
from yawkit.vehicle.params import (
    WHEELS,
    VehicleParams,
    quasi_static_loads,
    steer_angles,
)
from yawkit.vehicle.result import BODY_COLUMNS, SimResult, wheel_slips
from yawkit.vehicle.simulate import simulate

__all__ = [
    "BODY_COLUMNS",
    "WHEELS",
    "BodyObs",
    "CircleDriver",
    "Maneuver",
    "SimResult",
    "SpeedHold",
    "TimeTable",
    "VehicleParams",
    "brake_torque",
    "constant_brake",
    "quasi_static_loads",
    "ramp_steer",
    "simulate",
    "steer_angles",
    "step_steer",
    "wheel_slips",
    "wheel_tracks_from_motion",
]
