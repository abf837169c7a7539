"""Reconstruct the maneuver from the marks (fit, posterior, calibration)."""
