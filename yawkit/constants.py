"""Physical constants and identifiers shared by every layer of yawkit.

Plain values only, importable from anywhere (contracts included).
"""

from __future__ import annotations

#: Standard gravity [m/s^2] (CGPM 1901, ISO 80000-3).
G = 9.80665
#: Wheel ids in the order used by every per-wheel array: front left, front right, rear left,
#: rear right.
WHEELS = ("FL", "FR", "RL", "RR")
#: km/h per m/s [-]: v_km_h = v_m_s * KMH.
KMH = 3.6
