"""Contracts: the validated input schema and the tables every layer may import.

Plain data only. Nothing here imports the domain, io or the edges:

* :mod:`yawkit.contracts.base` - the strict pydantic base model (unknown keys
  refused with a "did you mean ..." hint) and one-line error formatting;
* :mod:`yawkit.contracts.reconstruct` - the case file's ``[reconstruct]`` and
  ``[evidence]`` tables;
* :mod:`yawkit.contracts.tables` - the WheelTrack and MarkSet tables (DESIGN.md)
  that the io layer and the domain share.
"""
