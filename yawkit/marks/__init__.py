"""Striated yaw mark deposition: Section 5 of the reference paper (eqs. 13-26).

Plain functions on numpy arrays, vectorised over time steps and blocks, plus
the :class:`MarkSet` container they fill. The input is any WheelTrack
(DESIGN.md), so the model runs on our simulator's output, the kinematic
import of measured motion, or another program's data.

Example::

    from yawkit.marks import Tread, deposit_marks
    tread = Tread.uniform(r0=0.317, c_R=265e3, width=0.205, n_blocks=64)
    marks = deposit_marks(wheeltrack, tread, p_percent=95)
    marks.summary()
"""

from yawkit.marks.deposition import (
    KINEMATICS,
    WheelArrays,
    advance_alpha0,
    block_angles,
    block_position,
    border_curvature,
    contact_blocks,
    deposit_marks,
    frame_rates,
    imprint_radius,
    imprint_scale,
    lateral_offset,
    longitudinal_offset,
    mark_condition,
    prepare_track,
    print_radius,
    print_window,
    printed_theta_S,
    rolling_offset,
    shoulder_side,
)
from yawkit.marks.markset import MarkSet
from yawkit.marks.tread import (
    Tread,
    block_offsets,
    check_pitches,
    tread_from_mapping,
    uniform_pitches,
)
from yawkit.marks.wheeltrack import (
    CAR_WHEELS,
    MARK_INPUT_COLUMNS,
    WHEELTRACK_COLUMNS,
    is_wheel_id,
    validate_wheeltrack,
)

__all__ = [
    "CAR_WHEELS",
    "KINEMATICS",
    "MARK_INPUT_COLUMNS",
    "WHEELTRACK_COLUMNS",
    "MarkSet",
    "Tread",
    "WheelArrays",
    "advance_alpha0",
    "block_angles",
    "block_offsets",
    "block_position",
    "border_curvature",
    "check_pitches",
    "contact_blocks",
    "deposit_marks",
    "frame_rates",
    "imprint_radius",
    "imprint_scale",
    "is_wheel_id",
    "lateral_offset",
    "longitudinal_offset",
    "mark_condition",
    "prepare_track",
    "print_radius",
    "print_window",
    "printed_theta_S",
    "rolling_offset",
    "shoulder_side",
    "tread_from_mapping",
    "uniform_pitches",
    "validate_wheeltrack",
]
