"""Unit conversions at the edges of the package.

Everything inside rudder-rhc is SI with angles in radians. Degrees, knots and percent appear only in
the command line, tables and plots, and they are converted here and nowhere else.
"""

from __future__ import annotations

import math

import numpy as np

DEG = math.pi / 180.0
KNOT = 1852.0 / 3600.0


def to_deg(x):
    """Radians (or rad/s, rad/s^2) to degrees; works on scalars and arrays."""
    return np.asarray(x) / DEG if np.ndim(x) else float(x) / DEG


def to_rad(x):
    """Degrees to radians; works on scalars and arrays."""
    return np.asarray(x) * DEG if np.ndim(x) else float(x) * DEG


def knots_to_ms(x: float) -> float:
    """Knots to metres per second."""
    return float(x) * KNOT


def check_positive(name: str, value, unit: str = "") -> float:
    """``value`` as a float if it is a positive finite real number, else a ``ValueError`` naming ``name``."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        v = math.nan
    if isinstance(value, bool) or not (math.isfinite(v) and v > 0):
        raise ValueError(f"{name} must be a positive finite number{' in ' + unit if unit else ''}, got {value!r}")
    return v
