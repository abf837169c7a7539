"""Contracts: the validated input schema and the tables every layer may import.

Plain data only. Nothing here imports the domain, io or the edges:

* :mod:`yawkit.contracts.base` - the strict pydantic base model (unknown keys
  refused with a "did you mean ..." hint), one-line error formatting
  (:func:`~yawkit.contracts.base.schema_error`, :func:`~yawkit.contracts.base.validate`)
  and :func:`~yawkit.contracts.base.check_value` for a single value such as a CLI flag;
* :mod:`yawkit.contracts.schema` - the case, vehicle and tire files, every unit and
  range declared once;
* :mod:`yawkit.contracts.reconstruct` - the case file's ``[reconstruct]`` and
  ``[evidence]`` tables;
* :mod:`yawkit.contracts.tables` - the WheelTrack and MarkSet tables (DESIGN.md)
  that the io layer and the domain share.
"""
