"""A tyre's parameters as the compiled TMeasy kernel reads them (a flat array laid out by `layout.TYRE`), and the
load dependence of TMeasy's parameters. Plain Python: `tmeasy` compiles the same functions, and `derived` uses
them without a compiler.
"""
from __future__ import annotations

import numpy as np

from . import layout as L
from .params import Tyre, TyreCurve


def pack_tyre(t: Tyre) -> np.ndarray:
    a = np.zeros(L.N_TYRE)
    for base, c in ((L.T_X, t.longitudinal), (L.T_Y, t.lateral)):
        _pack_curve(a, base, c)
    a[L.T_FZN] = t.nominal_load_n
    a[L.T_R0], a[L.T_CZ], a[L.T_DZ] = t.unloaded_radius_m, t.vertical_stiffness_npm, t.vertical_damping_nspm
    a[L.T_CX], a[L.T_CY] = t.long_stiffness_npm, t.lat_stiffness_npm
    a[L.T_DX], a[L.T_DY] = t.long_damping_nspm, t.lat_damping_nspm
    a[L.T_RR], a[L.T_VN], a[L.T_MUREF], a[L.T_J] = (t.rolling_resistance, t.slip_velocity_offset_mps,
                                                    t.reference_friction, t.spin_inertia_kgm2)
    return a


def _pack_curve(a: np.ndarray, base: int, c: TyreCurve) -> None:
    for off, pair in ((L.DF0, c.initial_slope_n), (L.FM, c.max_force_n), (L.SM, c.slip_at_max),
                      (L.FS, c.sliding_force_n), (L.SS, c.slip_at_sliding)):
        a[base + off], a[base + off + 1] = pair


def force_param(q, y1, y2):
    """Force-type parameter at q = F_z/F_zN: the parabola through (0, 0), (1, y1) and (2, y2)."""
    return q * (2.0 * y1 - 0.5 * y2 - (y1 - 0.5 * y2) * q)


def slip_param(q, s1, s2):
    """Slip-type parameter, linear in the load through both load points."""
    return s1 + (s2 - s1) * (q - 1.0)
