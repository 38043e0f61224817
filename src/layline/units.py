"""Units and angle wrapping: the constants where knots, degrees and nautical miles meet SI, the wraps.

Inside layline everything is SI (m, s, m/s, kg, N) and radians. At the edges (scenario files, CLI,
plots, exported files) a value converts by one of these constants, ``speed_kn * KNOT``,
``distance_nm * NAUTICAL_MILE``, ``angle_deg * DEG`` (and ``/`` back), so the same line reads the
same in compiled code and in Python. The angle wraps and the sign of a tack are compiled (the physics
calls them) when first used, so a module that needs only the constants does not import numba.
"""

import math

KNOT = 1852.0 / 3600.0  # m/s per knot, exact (BIPM)
NAUTICAL_MILE = 1852.0  # m per nautical mile, exact (BIPM)
DEG = math.pi / 180.0  # rad per degree
G = 9.80665  # standard gravity [m/s^2]
RHO_WATER = 1025.0  # sea water density [kg/m^3] (physics.md legend)
RHO_AIR = 1.225  # air density [kg/m^3] (physics.md legend)
NU_WATER = 1.19e-6  # kinematic viscosity of sea water [m^2/s] (physics.md legend)


def _wrap_pi(a):
    """Wrap an angle [rad] into (-pi, pi]."""
    w = a - 2.0 * math.pi * math.floor((a + math.pi) / (2.0 * math.pi))
    if w <= -math.pi:
        w += 2.0 * math.pi
    elif w > math.pi:
        w -= 2.0 * math.pi
    return w


def _wrap_2pi(a):
    """Wrap an angle [rad] into [0, 2 pi)."""
    w = a - 2.0 * math.pi * math.floor(a / (2.0 * math.pi))
    if w >= 2.0 * math.pi:
        w -= 2.0 * math.pi
    elif w < 0.0:
        w += 2.0 * math.pi
    return w


def _sign(x):
    """+1.0 for x >= 0, else -1.0 (the tack of a signed TWA or AWA: +1 starboard, DESIGN §4)."""
    return 1.0 if x >= 0.0 else -1.0


_COMPILED = {"wrap_pi": _wrap_pi, "wrap_2pi": _wrap_2pi, "sign": _sign}


def __getattr__(name: str):
    """``wrap_pi``, ``wrap_2pi`` and ``sign``, compiled with ``njit(cache=True)`` on first access (PEP 562)."""
    if name in _COMPILED:
        from numba import njit

        fn = njit(cache=True)(_COMPILED[name])
        globals()[name] = fn
        return fn
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
