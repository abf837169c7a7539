"""The MarkSet: re-exported from :mod:`yawkit.contracts.tables`, where it lives.

The contract is plain data that the io layer imports as well as the domain,
so it sits in the contracts layer; this module keeps the old import path.
"""

from yawkit.contracts.tables import (  # noqa: F401
    BORDER_COLUMNS,
    CENTRELINE_COLUMNS,
    KINDS,
    STATE_COLUMNS,
    STRIATION_COLUMNS,
    STRIPE_COLUMNS,
    MarkSet,
    _empty,
    _nan_joined,
    _split,
)

__all__ = [
    "BORDER_COLUMNS",
    "CENTRELINE_COLUMNS",
    "KINDS",
    "STATE_COLUMNS",
    "STRIATION_COLUMNS",
    "STRIPE_COLUMNS",
    "MarkSet",
]
