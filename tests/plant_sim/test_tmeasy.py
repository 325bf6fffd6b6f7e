"""TMeasy identities, checked against the curve's defining properties rather than against stored values."""
import math

import numpy as np
import pytest

from plant_sim.params import load_tyre
from plant_sim.layout import T_X, T_Y
from plant_sim.tmeasy import combined, curve, direction_params, force_param, slip_param
from plant_sim.tyre_params import pack_tyre

DF0, FM, SM, FS, SS = 80e3, 3650.0, 0.16, 3285.0, 0.48
ARGS = (DF0, FM, SM, FS, SS)


def slope(f, s, h=1e-7):
    return (f(s + h) - f(s - h)) / (2 * h)


def F(s):
    return curve(s, *ARGS)


def test_zero_and_initial_slope():
    assert F(0.0) == 0.0
    assert (F(1e-7) - F(0.0)) / 1e-7 == pytest.approx(DF0, rel=1e-5)


def test_peak_value_and_zero_slope_at_peak():
    assert F(SM) == pytest.approx(FM, rel=1e-12)
    left = (F(SM) - F(SM - 1e-6)) / 1e-6
    right = (F(SM + 1e-6) - F(SM)) / 1e-6
    assert abs(left) < 1e-3 * DF0 and abs(right) < 1e-3 * DF0


def test_sliding_beyond_ss_and_continuity():
    for s in (SS, SS * 1.5, 10.0):
        assert F(s) == pytest.approx(FS)
    for knot in (SM, SS):
        assert F(knot - 1e-9) == pytest.approx(F(knot + 1e-9), abs=1e-3)
        assert slope(F, knot - 1e-5) == pytest.approx(slope(F, knot + 1e-5), abs=0.01 * DF0)


def test_curve_never_exceeds_peak_and_is_monotonic_to_peak():
    s = np.linspace(0, 1.0, 5001)
    f = np.array([F(v) for v in s])
    assert f.max() <= FM * (1 + 1e-12)
    rising = f[s <= SM]
    assert np.all(np.diff(rising) >= 0)


def test_load_interpolation_passes_through_both_points():
    assert force_param(1.0, 3.9, 7.4) == pytest.approx(3.9)
    assert force_param(2.0, 3.9, 7.4) == pytest.approx(7.4)
    assert force_param(0.0, 3.9, 7.4) == 0.0
    assert slip_param(1.0, 0.11, 0.15) == pytest.approx(0.11)
    assert slip_param(2.0, 0.11, 0.15) == pytest.approx(0.15)


@pytest.fixture(scope="module")
def tyre():
    return pack_tyre(load_tyre("tum_215_55r18"))


def test_pure_slip_reduces_to_single_curves(tyre):
    fz = 4200.0
    q = fz / 3500.0
    cx = direction_params(tyre, T_X, q, 1.0)
    cy = direction_params(tyre, T_Y, q, 1.0)
    for s in (0.01, 0.05, 0.12, 0.3, 0.8):
        fx, fy, _, _ = combined(s, 0.0, fz, 1.0, tyre)
        assert fy == pytest.approx(0.0, abs=1e-9)
        assert fx == pytest.approx(curve(s, *cx), rel=1e-9)
        fx, fy, _, _ = combined(0.0, -s, fz, 1.0, tyre)
        assert fx == pytest.approx(0.0, abs=1e-9)
        assert fy == pytest.approx(-curve(s, *cy), rel=1e-9)


def test_combined_force_never_above_combined_peak(tyre):
    fz = 5000.0
    q = fz / 3500.0
    fxm = direction_params(tyre, T_X, q, 1.0)[1]
    fym = direction_params(tyre, T_Y, q, 1.0)[1]
    rng = np.random.default_rng(1)
    for sx, sy in rng.uniform(-1.5, 1.5, size=(4000, 2)):
        fx, fy, _, _ = combined(sx, sy, fz, 1.0, tyre)
        f = math.hypot(fx, fy)
        # combined peak in the force direction: sqrt((FxM cos)^2 + (FyM sin)^2), never more than max(FxM, FyM)
        c, s = (fx / f, fy / f) if f > 0 else (1.0, 0.0)
        assert f <= math.hypot(fxm * c, fym * s) * (1 + 1e-9) + 1e-9


def test_friction_scales_peak_and_zero_load_gives_no_force(tyre):
    fx1, _, _, _ = combined(0.5, 0.0, 4000.0, 1.0, tyre)
    fx3, _, _, _ = combined(0.5, 0.0, 4000.0, 0.3, tyre)
    assert fx3 == pytest.approx(0.3 * fx1, rel=1e-9)        # both sliding: F^S scales with mu
    assert combined(0.3, 0.2, 0.0, 1.0, tyre)[:2] == (0.0, 0.0)


def test_generalised_stiffness_is_finite_at_zero_slip(tyre):
    _, _, gx, gy = combined(0.0, 0.0, 3500.0, 1.0, tyre)
    assert gx == pytest.approx(100e3) and gy == pytest.approx(80e3)
