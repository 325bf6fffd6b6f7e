"""TMeasy tyre forces (G. Rill), as in REFERENCE: combined slip with normalisation, the generalised force curve,
load dependence from two load points, friction scaling. Compiled with numba; pure functions of their arguments.

A tyre's parameters travel as a flat float64 array laid out by `layout.TYRE` (see `tyre_params.pack_tyre`).
"""
from __future__ import annotations

import math

from common.jit import njit

from . import layout as L
from . import tyre_params
from .layout import DF0, FM, FS, SM, SS, T_MUREF, T_X, T_Y

SMALL_SLIP = 1e-9


@njit(cache=True, inline="always")
def curve(s, df0, fm, sm, fs, ss):
    """Generalised characteristic F(s) for s >= 0: slope df0 at 0, peak fm at sm, sliding fs beyond ss."""
    if s <= sm:
        sig = s / sm
        return df0 * s / (1.0 + sig * (sig + df0 * sm / fm - 2.0))
    if s < ss:
        sig = (s - sm) / (ss - sm)
        return fm - (fm - fs) * sig * sig * (3.0 - 2.0 * sig)
    return fs


force_param = njit(cache=True, inline="always")(tyre_params.force_param)
slip_param = njit(cache=True, inline="always")(tyre_params.slip_param)


@njit(cache=True)
def direction_params(tp, base, q, mu_scale):
    """dF0, FM, sM, FS, sS of one direction at load ratio q and friction scale mu/mu_ref."""
    df0 = force_param(q, tp[base + DF0], tp[base + DF0 + 1])
    fm = force_param(q, tp[base + FM], tp[base + FM + 1]) * mu_scale
    fs = force_param(q, tp[base + FS], tp[base + FS + 1]) * mu_scale
    sm = max(slip_param(q, tp[base + SM], tp[base + SM + 1]), 1e-3) * mu_scale
    ss = max(slip_param(q, tp[base + SS], tp[base + SS + 1]), 2e-3) * mu_scale
    return df0, fm, sm, fs, ss


@njit(cache=True)
def combined(sx, sy, fz, mu, tp):
    """Combined-slip forces.

    Returns (Fx, Fy, fx, fy) where fx = Fx/sx and fy = Fy/sy are the generalised stiffnesses used by the
    deflection dynamics (finite at zero slip). A tyre without load gives zero force and the no-load stiffness.
    """
    q = max(fz, 0.0) / tp[L.T_FZN]
    if q <= 1e-6:
        return 0.0, 0.0, 0.0, 0.0
    k = mu / tp[T_MUREF]
    dfx0, fxm, sxm, fxs, sxs = direction_params(tp, T_X, q, k)
    dfy0, fym, sym, fys, sys_ = direction_params(tp, T_Y, q, k)
    # normalisation (REFERENCE eq. 2): balances the two slips so that both peaks sit at s = 1-ish
    rx, ry = fxm / dfx0, fym / dfy0
    hx = sxm / (sxm + sym) + rx / (rx + ry)
    hy = sym / (sxm + sym) + ry / (rx + ry)
    sxn, syn = sx / hx, sy / hy
    s = math.sqrt(sxn * sxn + syn * syn)
    if s < SMALL_SLIP:
        return 0.0, 0.0, dfx0, dfy0
    c, sn = sxn / s, syn / s
    df0 = math.sqrt((dfx0 * hx * c) ** 2 + (dfy0 * hy * sn) ** 2)
    sm = math.sqrt((sxm / hx * c) ** 2 + (sym / hy * sn) ** 2)
    fm = math.sqrt((fxm * c) ** 2 + (fym * sn) ** 2)
    ss = math.sqrt((sxs / hx * c) ** 2 + (sys_ / hy * sn) ** 2)
    fs = math.sqrt((fxs * c) ** 2 + (fys * sn) ** 2)
    df0 = max(df0, 2.0 * fm / sm)       # keep the combined curve monotonic up to its peak
    ss = max(ss, sm * 1.001)
    f = curve(s, df0, fm, sm, fs, ss)
    g = f / s
    return f * c, f * sn, g / hx, g / hy
