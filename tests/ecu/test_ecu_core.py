"""The ECU core alone, driven by synthetic inputs: controller signs, wheel choice, fault handling, determinism."""
import math

import pytest

from config_support import edited, raises
from ecu.calibration import TUNING_DIR, load_tuning
from ecu.vehicle_model import load_vehicle_model
from ecu.core import EcuCore
from ecu.signals import Inputs
from hil.calibrate import write_for
from plant_sim.params import load_vehicle
from typedtoml import ConfigError

FL, FR, RL, RR = range(4)


@pytest.fixture(scope="module")
def vm(tmp_path_factory):
    return write_for(load_vehicle("sedan"), tmp_path_factory.mktemp("vm") / "ecu_vehicle.toml")


def inputs(t, yaw_rate, handwheel_deg, v=22.0, ay=None, counter=0, **kw):
    ay = v * yaw_rate if ay is None else ay
    half = 0.79
    speeds = (v - yaw_rate * half, v + yaw_rate * half, v - yaw_rate * half, v + yaw_rate * half)
    return Inputs(t, speeds, yaw_rate, ay, 0.0, math.radians(handwheel_deg), 0.0, counter, **kw)


def drive(core, n, **kw):
    out = None
    for k in range(n):
        out = core.step(inputs(k * core.dt, counter=k % 16, **kw))
    return out


def test_oversteer_brakes_the_front_outer_wheel_against_the_rotation(vm):
    core = EcuCore("esp", vm, load_tuning())
    # left turn: the driver asks for little yaw (30 deg handwheel) but the car yaws at 0.45 rad/s
    out = drive(core, 40, yaw_rate=0.45, handwheel_deg=30.0)
    assert out.log.oversteer and not out.log.understeer and out.log.esp_active
    assert out.log.yaw_moment < 0                         # clockwise: against the left rotation
    p = out.commands.pressure_cmd
    assert p[FR] > 1e5 and p[FL] == p[RL] == p[RR] == 0.0


def test_oversteer_right_turn_mirrors(vm):
    out = drive(EcuCore("esp", vm, load_tuning()), 40, yaw_rate=-0.45, handwheel_deg=-30.0)
    assert out.log.yaw_moment > 0 and out.commands.pressure_cmd[FL] > 1e5 and out.commands.pressure_cmd[FR] == 0.0


def test_understeer_brakes_the_rear_inner_wheel(vm):
    # a car that hardly answers its steering: the friction estimate is held at a dry road's, else it reads ice
    dry = load_tuning(overrides={"friction.grid": [0.98, 1.0, 1.02]})
    out = drive(EcuCore("esp", vm, dry), 40, yaw_rate=0.10, handwheel_deg=60.0)
    assert out.log.understeer and out.log.yaw_moment > 0
    p = out.commands.pressure_cmd
    assert p[RL] > 0.5e5 and p[FL] == p[FR] == p[RR] == 0.0


def test_afs_countersteers_an_oversteer(vm):
    out = drive(EcuCore("afs", vm, load_tuning()), 40, yaw_rate=0.45, handwheel_deg=30.0)
    assert out.log.afs_active and out.commands.afs_cmd < 0 and out.commands.pressure_cmd == (0.0, 0.0, 0.0, 0.0)
    assert abs(out.commands.afs_cmd) <= math.radians(vm.afs_max_deg) + 1e-12


def test_integrated_never_commands_opposing_moments(vm):
    core = EcuCore("integrated", vm, load_tuning())
    together = 0
    for k in range(200):
        r = 0.6 * math.sin(2 * math.pi * 0.8 * k * core.dt)
        out = core.step(inputs(k * core.dt, r, 40.0 * math.sin(2 * math.pi * 0.6 * k * core.dt), counter=k % 16))
        afs_moment, brake_moment = out.log.moment_afs, out.log.yaw_moment
        assert afs_moment * brake_moment >= 0.0
        together += afs_moment != 0.0 and brake_moment != 0.0
    assert together > 50                # both act at once often enough for the sign check to mean something


def test_none_commands_nothing_but_estimates(vm):
    out = drive(EcuCore("none", vm, load_tuning()), 30, yaw_rate=0.45, handwheel_deg=30.0)
    assert out.commands.afs_cmd == 0.0 and out.commands.pressure_cmd == (0.0,) * 4
    assert out.log.speed_est == pytest.approx(22.0, rel=0.02)    # the synthetic speeds know no loaded radii


@pytest.mark.parametrize("bad", [
    dict(yaw_rate=float("nan")),
    dict(ay=1e3),
    dict(v=-5.0),
    dict(timeout=True),
])
def test_bad_inputs_give_no_command_and_a_fault(vm, bad):
    core = EcuCore("integrated", vm, load_tuning())
    good = drive(core, 40, yaw_rate=0.45, handwheel_deg=30.0)
    assert good.commands.afs_cmd != 0.0                     # commanding before the fault
    kw = dict(yaw_rate=0.45, handwheel_deg=30.0)
    kw.update(bad)
    outs = [core.step(inputs(1.0 + k * core.dt, **kw)) for k in range(40)]
    for o in outs:
        assert o.commands.pressure_cmd == (0.0,) * 4 and o.degraded and o.faults.any
        assert not o.log.afs_active and not o.log.esp_active
    angles = [abs(o.commands.afs_cmd) for o in outs]
    assert all(b <= a for a, b in zip(angles, angles[1:])) and angles[-1] == 0.0     # ramps to zero
    assert outs[0].faults.timeout == bool(bad.get("timeout")) and outs[0].faults.range != bool(bad.get("timeout"))


def test_e2e_error_flags_without_stopping_control(vm):
    core = EcuCore("esp", vm, load_tuning())
    drive(core, 40, yaw_rate=0.45, handwheel_deg=30.0)
    out = core.step(inputs(1.0, 0.45, 30.0, e2e_error=True))
    assert out.faults.e2e and not out.degraded and out.log.esp_active


def test_core_is_deterministic(vm):
    a = drive(EcuCore("integrated", vm, load_tuning()), 60, yaw_rate=0.5, handwheel_deg=45.0)
    b = drive(EcuCore("integrated", vm, load_tuning()), 60, yaw_rate=0.5, handwheel_deg=45.0)
    assert a == b and a.log == b.log


def test_bad_tuning_file_names_file_and_key(tmp_path):
    src = TUNING_DIR / "default.toml"
    raises(load_tuning, edited(src, tmp_path, "period_s = 0.01", "period_s = -0.01"), "period_s",
           "must be greater than 0.0005, got -0.01")
    first = next(line.split("#")[0].strip() for line in src.read_text().splitlines()
                 if line.startswith("k_yaw_nmps"))                    # the [esp] section's, whatever its value
    raises(load_tuning, edited(src, tmp_path, first, 'k_yaw_nmps = "fast"'), "esp.k_yaw_nmps", "expected a number")


def test_bad_vehicle_model_names_file_and_key(tmp_path, vm):
    src = tmp_path / "vm.toml"
    write_for(load_vehicle("sedan"), src)
    text = src.read_text()
    (tmp_path / "missing.toml").write_text("\n".join(l for l in text.splitlines() if not l.startswith("lf_m")))
    with pytest.raises(ConfigError) as e:
        load_vehicle_model(tmp_path / "missing.toml")
    assert "'lf_m'" in str(e.value) and "missing key" in str(e.value)


def test_unknown_mode_is_refused(vm):
    with pytest.raises(ValueError, match="mode"):
        EcuCore("turbo", vm, load_tuning())
