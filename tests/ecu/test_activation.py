"""The activation logic on its own: eq. 20 (the yaw-rate error beyond an absolute and a relative threshold, the
relative one guarded near r_d = 0), eq. 21 (the sideslip beyond its threshold and growing), and the hold time."""
from __future__ import annotations

import math

import pytest

from ecu.activation import Activation, Activator, Triggers, triggers

CAL = Activation(yaw_error_radps=0.05, yaw_error_relative=0.2, yaw_ref_floor_radps=0.1, sideslip_deg=3.0,
                 hold_s=0.25)
NO_SLIP = (0.0, 0.0)


def yaw(error: float, ref: float, cal: Activation = CAL) -> bool:
    return triggers(cal, error, ref, *NO_SLIP).yaw


# --- eq. 20 -------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("error, ref, want", [
    (0.11, 0.5, True),        # 0.11 >= 0.05 and 0.11 / 0.5 = 0.22 >= 0.2
    (-0.11, 0.5, True),       # either sign of the error
    (0.11, -0.5, True),       # either sign of the reference
    (0.09, 0.5, False),       # large in absolute terms, 0.18 of r_d: too small relatively
    (0.04, 0.15, False),      # 0.27 of r_d, but below the absolute threshold
    (0.06, 0.25, True),       # 0.24 of r_d and above 0.05
    (0.0, 0.5, False),
])
def test_eq_20_needs_both_thresholds(error, ref, want):
    assert yaw(error, ref) is want


def test_eq_20_relative_test_is_guarded_near_zero_reference():
    """Near r_d = 0 the relative error |e| / |r_d| explodes; the floor replaces |r_d| there."""
    cal = Activation(yaw_error_radps=0.05, yaw_error_relative=0.2, yaw_ref_floor_radps=0.5, sideslip_deg=3.0)
    assert yaw(0.06, 0.0, cal) is False                        # 0.06 / 0.5 = 0.12: no division by zero, no trigger
    assert yaw(0.06, 1e-9, cal) is False                       # unguarded this would be 6e7
    assert yaw(0.06, 0.01, cal) is False                       # unguarded 6
    assert yaw(0.11, 0.0, cal) is True                         # 0.22 of the floor
    assert yaw(0.11, 0.5, cal) is True and yaw(0.11, 0.6, cal) is False      # above the floor: |r_d| itself


# --- eq. 21 -------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("beta_deg, rate, want", [
    (4.0, 0.1, True),         # beyond 3 deg and growing
    (-4.0, -0.1, True),       # the other way
    (4.0, -0.1, False),       # beyond, but coming back
    (-4.0, 0.1, False),
    (4.0, 0.0, False),        # not growing
    (2.5, 0.1, False),        # growing, but inside the threshold
    (-2.5, -0.1, False),
])
def test_eq_21_sideslip_beyond_its_threshold_and_growing(beta_deg, rate, want):
    got = triggers(CAL, 0.0, 0.3, math.radians(beta_deg), rate)
    assert got.sideslip is want and got.yaw is False and got.any is want


def test_either_trigger_activates():
    assert triggers(CAL, 0.2, 0.3, math.radians(5.0), 0.1) == Triggers(yaw=True, sideslip=True)
    assert Triggers(True, False).any and Triggers(False, True).any and not Triggers(False, False).any


# --- hold ---------------------------------------------------------------------------------------------------

ON, OFF = Triggers(True, False), Triggers(False, False)
DT = 1 / 64                                    # a binary fraction: the hold counts down without rounding


def test_inactive_without_a_trigger():
    act = Activator(CAL)
    assert not any(act.update(OFF, DT) for _ in range(50))


def test_hold_keeps_it_active_for_hold_s_after_the_last_trigger():
    act = Activator(CAL)
    assert act.update(ON, DT)
    after = [act.update(OFF, DT) for _ in range(40)]
    held = round(CAL.hold_s / DT)                              # 16 cycles: t_last + [0, hold_s)
    assert after[:held - 1] == [True] * (held - 1) and after[held - 1:] == [False] * (40 - held + 1)


def test_a_new_trigger_restarts_the_hold():
    act = Activator(CAL)
    act.update(ON, DT)
    for _ in range(10):
        assert act.update(OFF, DT)
    assert act.update(ON, DT)
    after = [act.update(OFF, DT) for _ in range(20)]
    assert after.index(False) == round(CAL.hold_s / DT) - 1   # counted from the second trigger


def test_zero_hold_follows_the_trigger():
    act = Activator(Activation(yaw_error_radps=0.05, yaw_error_relative=0.2, yaw_ref_floor_radps=0.1,
                               sideslip_deg=3.0, hold_s=0.0))
    assert [act.update(t, DT) for t in (ON, OFF, ON, ON, OFF, OFF)] == [True, False, True, True, False, False]


def test_reset_drops_the_hold():
    act = Activator(CAL)
    act.update(ON, DT)
    act.reset()
    assert act.update(OFF, DT) is False
