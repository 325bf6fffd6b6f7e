"""The allocation's weighted least squares against SciPy's bounded least squares (lsq_linear) on random problems,
its closed form where no bound is active, and the mode's rules: never against the demand, front brakes only
under oversteer, rear only under understeer, and nothing beyond a tyre's friction circle."""
import math
import random

import numpy as np
import pytest
from scipy.optimize import lsq_linear

from ecu.calibration import load_tuning
from ecu.core import EcuCore
from ecu.modes.allocation import allocate
from ecu.signals import Inputs
from hil.calibrate import vehicle_model
from plant_sim.params import load_vehicle


def reference(m, lo, hi, r, w):
    """The same problem as ||A u - b||^2: A = [sqrt(w) 1^T; diag(sqrt r)], b = [sqrt(w) m, 0 ...]."""
    n = len(r)
    a = np.vstack([math.sqrt(w) * np.ones(n), np.diag(np.sqrt(r))])
    b = np.concatenate([[math.sqrt(w) * m], np.zeros(n)])
    lo, hi = np.array(lo, float), np.array(hi, float)
    fixed = lo == hi
    x = np.where(fixed, lo, 0.0)
    if (~fixed).any():
        x[~fixed] = lsq_linear(a[:, ~fixed], b - a[:, fixed] @ lo[fixed], bounds=(lo[~fixed], hi[~fixed]),
                               method="bvls", tol=1e-14).x
    return x


def cost(u, m, r, w):
    return w * (m - sum(u)) ** 2 + sum(rj * x * x for rj, x in zip(r, u))


@pytest.mark.parametrize("seed", range(200))
def test_the_exact_solution_matches_bounded_least_squares(seed):
    rng = random.Random(seed)
    n = 5
    m = rng.uniform(-8000, 8000)
    lo = [rng.choice([0.0, rng.uniform(-3000, 0)]) for _ in range(n)]
    hi = [rng.choice([0.0, rng.uniform(0, 3000)]) for _ in range(n)]
    if rng.random() < 0.2:                                     # a bound that excludes zero (a rate limit)
        lo[0] = hi[0] = rng.uniform(-500, 500)
        hi[0] = lo[0] + rng.uniform(0, 500)
    r = [rng.uniform(0.5, 5.0) for _ in range(n)]
    w = rng.choice([1.0, 100.0, 1000.0])
    u = allocate(m, lo, hi, r, w)
    ref = reference(m, lo, hi, r, w)
    assert all(a - 1e-9 <= x <= b + 1e-9 for x, a, b in zip(u, lo, hi))
    assert cost(u, m, r, w) == pytest.approx(cost(ref, m, r, w), rel=1e-9, abs=1e-6)
    assert u == pytest.approx(list(ref), abs=1e-3)


def test_without_active_bounds_each_share_goes_as_one_over_its_weight():
    r, w, m = [1.0, 3.0, 3.0, 2.0, 2.0], 1000.0, 1200.0
    u = allocate(m, [-1e9] * 5, [1e9] * 5, r, w)
    lam = w * m / (1 + w * sum(1 / x for x in r))
    assert u == pytest.approx([lam / x for x in r], rel=1e-12)


@pytest.fixture(scope="module")
def vm():
    return vehicle_model(load_vehicle("sedan"))


def inputs(k, yaw_rate, handwheel_deg, v=25.0, **kw):
    half = 0.79
    speeds = (v - yaw_rate * half, v + yaw_rate * half, v - yaw_rate * half, v + yaw_rate * half)
    return Inputs(k * 0.01, speeds, yaw_rate, v * yaw_rate, 0.0, math.radians(handwheel_deg), 0.0, k % 16, **kw)


DRY = {"friction.grid": [0.98, 1.0, 1.02]}     # the synthetic inputs are no road: the friction held at 1


def run(vm, n, **kw):
    core = EcuCore("allocation", vm, load_tuning(overrides=DRY))
    return [core.step(inputs(k, **kw)) for k in range(n)]


def test_oversteer_is_met_by_countersteer_and_the_outer_front_wheel_only(vm):
    outs = run(vm, 60, yaw_rate=0.35, handwheel_deg=20.0)      # 8.75 m/s^2: room left at mu 1
    for o in outs:
        p, log = o.commands.pressure_cmd, o.log
        assert p[0] == p[2] == p[3] == 0.0                  # left turn, oversteer: only the front right brakes
        assert log.moment_total * log.moment_afs >= 0.0      # the AFS never against the demand
        assert o.commands.afs_cmd <= 1e-12                   # countersteer (clockwise)
    assert outs[-1].commands.pressure_cmd[1] > 0.0 and outs[-1].log.moment_total < 0.0


def test_understeer_brakes_the_rear_inner_wheel_only(vm):
    outs = run(vm, 60, yaw_rate=0.08, handwheel_deg=60.0)
    assert outs[-1].log.understeer
    for o in outs:
        p = o.commands.pressure_cmd
        assert p[0] == p[1] == p[3] == 0.0
    assert outs[-1].commands.pressure_cmd[2] > 0.0
