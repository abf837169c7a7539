"""The case file's ``[reconstruct]`` and ``[evidence]`` tables (see yawkit.reconstruct)."""

from __future__ import annotations

from yawkit.contracts.base import StrictModel


class ReconstructSpec(StrictModel):
    """The unknowns of a reconstruction with their priors (filled in by the reconstruction)."""


class EvidenceSpec(StrictModel):
    """Evidence beyond the marks: rest position, points passed (filled in by the reconstruction)."""
