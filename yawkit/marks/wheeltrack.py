"""The WheelTrack contract: re-exported from :mod:`yawkit.contracts.tables`, where it lives.

The contract is plain data that the io layer imports as well as the domain,
so it sits in the contracts layer; this module keeps the old import path.
"""

from yawkit.contracts.tables import (  # noqa: F401
    _AXLE_WHEEL,
    CAR_WHEELS,
    MARK_INPUT_COLUMNS,
    UNIT_TOL,
    WHEELTRACK_COLUMNS,
    is_wheel_id,
    validate_wheeltrack,
    wheel_ids,
)

__all__ = [
    "CAR_WHEELS",
    "MARK_INPUT_COLUMNS",
    "UNIT_TOL",
    "WHEELTRACK_COLUMNS",
    "is_wheel_id",
    "validate_wheeltrack",
    "wheel_ids",
]
