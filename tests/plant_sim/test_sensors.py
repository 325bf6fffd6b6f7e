"""The ESC sensor cluster: what it reads against the plant's truth, its seeded noise, bias and resolution, and the
scenario's sensor faults: each kind changes only its own reading and only from start_s to end_s, a dropout clears
exactly its signal's quality bit on the wire, the truth is untouched, and a bad fault names the file and the key."""
import math
from dataclasses import replace

import numpy as np
import pytest

from config_support import edited, raises
from dbc.codec import Parser
from plant_sim import layout as L
from plant_sim.frames import PlantFrames
from plant_sim.model import N_WS, evaluate
from plant_sim.params import load_vehicle
from plant_sim.scenario import SCENARIO_DIR, SensorFault, load_scenario
from plant_sim.sensors import SensorCluster
from plant_sim.simulate import Run
from plant_sim.wire import WIRE


@pytest.fixture(scope="module")
def sedan():
    return load_vehicle("sedan")


@pytest.fixture(scope="module")
def run(sedan):
    """A steady turn at about 4 m/s^2 (the end of a step steer); the tests only read it."""
    run = Run(load_scenario("iso7401_step", {"duration_s": 5.0}), sedan)
    run.advance(run.n_steps - 1)
    return run


def test_clean_reading_matches_truth(sedan, run):
    r = SensorCluster.for_run(run, sedan.spec.sensors).read(run.x, run.u, 0.01, run.t)
    assert r[L.S_YAW_RATE] == pytest.approx(run.x[L.R], abs=1e-12)
    v = run.x[L.U]
    assert np.allclose(r[L.S_WHEEL_SPEED:L.S_WHEEL_SPEED + 4], v, rtol=0.03)
    # steady turn at ~4 m/s^2: the accelerometer also sees g sin(roll) of the rolled body
    roll = run.x[L.ROLL]
    ay_true = v * run.x[L.R]
    assert r[L.S_LAT_ACCEL] == pytest.approx(ay_true + 9.81 * math.sin(roll), rel=0.03)
    assert r[L.S_HANDWHEEL] == run.u[L.U_HANDWHEEL]


def test_noise_is_seeded_and_resolution_quantises(sedan, run):
    cfg = replace(sedan.spec.sensors, yaw_rate_noise_radps=0.01, yaw_rate_bias_radps=0.02,
                  yaw_rate_resolution_radps=0.001, seed=7)
    a = SensorCluster.for_run(run, cfg).read(run.x, run.u, 0.01, run.t)[L.S_YAW_RATE]
    b = SensorCluster.for_run(run, cfg).read(run.x, run.u, 0.01, run.t)[L.S_YAW_RATE]
    assert a == b                                                   # same seed, same reading
    c = SensorCluster.for_run(run, replace(cfg, seed=8)).read(run.x, run.u, 0.01, run.t)[L.S_YAW_RATE]
    assert c != a
    assert abs(a / 0.001 - round(a / 0.001)) < 1e-9                 # on the resolution grid
    many = SensorCluster.for_run(run, cfg)
    samples = np.array([many.read(run.x, run.u, 0.01, run.t)[L.S_YAW_RATE] for _ in range(400)])
    assert np.mean(samples) - run.x[L.R] == pytest.approx(0.02, abs=0.003)     # the bias
    assert np.std(samples) == pytest.approx(0.01, rel=0.2)                      # the noise


# --- sensor faults ------------------------------------------------------------------------------------------

SLOTS = L.SENSORS.slot_names()


def readings(faults: list[dict], scenario: str = "paper_sine", duration_s: float = 4.0):
    """Times, clean readings and faulty readings (every 10 ms along one run: both clusters read the same states)
    and the slots each faulty reading reports invalid."""
    veh = load_vehicle("sedan")
    run = Run(load_scenario(scenario, {"duration_s": duration_s, "sensor_faults": faults}), veh)
    clean = SensorCluster(veh.spec.sensors, run.p, run.prep.road, run.prep.derived.dynamic_radii_m)
    faulty = SensorCluster.for_run(run)
    ts, a, b, bad = [], [], [], []
    while not run.done:
        ts.append(run.t)
        a.append(clean.read(run.x, run.u, 0.01, run.t))
        b.append(faulty.read(run.x, run.u, 0.01, run.t))
        bad.append(faulty.invalid(run.t))
        run.advance(10)
    return np.array(ts), np.array(a), np.array(b), bad


def others_untouched(clean, faulty, slot):
    rest = [i for i, s in enumerate(SLOTS) if s != slot]
    assert np.array_equal(clean[:, rest], faulty[:, rest])


def window(t, start, end=np.inf):
    return (t >= start - 1e-9) & (t < end - 1e-9)


def test_an_offset_adds_its_value_from_start_to_end():
    t, clean, faulty, bad = readings([{"signal": "yaw_rate", "kind": "offset", "value": 15.0, "unit": "deg/s",
                                       "start_s": 1.0, "end_s": 2.5}])
    i, on = L.S_YAW_RATE, window(t, 1.0, 2.5)
    assert on.sum() == 150 and on[np.searchsorted(t, 1.0)] and not on[np.searchsorted(t, 2.5)]
    assert faulty[on, i] - clean[on, i] == pytest.approx(math.radians(15.0), abs=1e-12)
    assert np.array_equal(faulty[~on, i], clean[~on, i])
    others_untouched(clean, faulty, "yaw_rate")
    assert all(b == frozenset() for b in bad)


def test_an_offset_in_bar_is_converted_to_pascal():
    t, clean, faulty, _ = readings([{"signal": "master_pressure", "kind": "offset", "value": 20.0, "unit": "bar",
                                     "start_s": 0.5}], "brake_in_turn", 6.0)
    i, on = L.S_MASTER_PRESSURE, window(t, 0.5)
    assert faulty[on, i] - clean[on, i] == pytest.approx(20e5, abs=1e-6)
    others_untouched(clean, faulty, "master_pressure")          # the brake switch is a sensor of its own


def test_a_drift_grows_linearly_from_its_start():
    t, clean, faulty, _ = readings([{"signal": "lat_accel", "kind": "drift", "value": 0.5, "unit": "m/s^2",
                                     "start_s": 1.2, "end_s": 3.0}])
    i, on = L.S_LAT_ACCEL, window(t, 1.2, 3.0)
    assert faulty[on, i] - clean[on, i] == pytest.approx(0.5 * (t[on] - 1.2), abs=1e-12)
    assert np.array_equal(faulty[~on, i], clean[~on, i])
    others_untouched(clean, faulty, "lat_accel")


def test_a_stuck_sensor_holds_its_reading_at_the_start():
    t, clean, faulty, _ = readings([{"signal": "handwheel", "kind": "stuck", "start_s": 1.3, "end_s": 2.2}])
    i, on = L.S_HANDWHEEL, window(t, 1.3, 2.2)
    held = clean[np.searchsorted(t, 1.3 - 1e-9), i]
    assert np.ptp(clean[on, i]) > math.radians(20.0)             # the driver steers meanwhile
    assert np.all(faulty[on, i] == held)
    assert np.array_equal(faulty[~on, i], clean[~on, i])
    others_untouched(clean, faulty, "handwheel")


def test_a_dropout_sends_zero_and_says_invalid():
    t, clean, faulty, bad = readings([{"signal": "wheel_speed_rl", "kind": "dropout", "start_s": 1.5,
                                       "end_s": 3.0}])
    i, on = L.SENSORS.slot("wheel_speed_rl"), window(t, 1.5, 3.0)
    assert np.all(faulty[on, i] == 0.0) and np.all(clean[on, i] > 20.0)
    assert np.array_equal(faulty[~on, i], clean[~on, i])
    others_untouched(clean, faulty, "wheel_speed_rl")
    assert [b for b, o in zip(bad, on) if o] == [frozenset({"wheel_speed_rl"})] * int(on.sum())
    assert all(b == frozenset() for b, o in zip(bad, on) if not o)


def sent(reading, invalid, t=0.0) -> dict:
    """Each sensor frame as the HIL node decodes it off the wire."""
    frames, parser = PlantFrames(), Parser("HIL")
    for fid, data in frames.sensor_frames(reading, t, invalid):
        parser.feed(fid, data, t)
    return {name: parser.values(name) for name in ("ESC_WheelSpeeds", "ESC_Dynamics", "ESC_Driver")}


@pytest.mark.parametrize("slot,message,qf,bit", [("wheel_speed_rl", "ESC_WheelSpeeds", "WhlSpd_Qf", 2),
                                                  ("yaw_rate", "ESC_Dynamics", "Dyn_Qf", 0),
                                                  ("long_accel", "ESC_Dynamics", "Dyn_Qf", 2),
                                                  ("master_pressure", "ESC_Driver", "Drv_Qf", 1)])
def test_a_dropout_clears_exactly_its_signals_quality_bit(run, slot, message, qf, bit):
    """The bit order of each Qf as the DBC's comments give it (WhlSpd_Qf: FL FR RL RR; Dyn_Qf: yaw rate,
    lateral, longitudinal; Drv_Qf: steering angle, master pressure); all valid: 15, 7 and 3."""
    all_valid = {"WhlSpd_Qf": 15, "Dyn_Qf": 7, "Drv_Qf": 3}
    reading = SensorCluster.for_run(run).read(run.x, run.u, 0.01, run.t)
    got = sent(reading, frozenset({slot}))
    for name, values in got.items():
        for q, valid in all_valid.items():
            if q in values:
                assert values[q] == (valid & ~(1 << bit) if q == qf else valid), (name, q)
        assert WIRE.invalid(name, values) == ({slot} if name == message else set())
    assert sent(reading, frozenset())[message][qf] == all_valid[qf]


def test_the_truth_is_untouched():
    """The yaw-rate offset scenario without an ECU that acts: the plant's truth is that of a sound sensor."""
    veh = load_vehicle("sedan")
    faulty = Run(load_scenario("yaw_sensor_offset"), veh)
    sound = Run(load_scenario("yaw_sensor_offset", {"sensor_faults": []}), veh)
    a, b = SensorCluster.for_run(faulty), SensorCluster.for_run(sound)
    differ = 0
    while not faulty.done:
        ra, rb = a.read(faulty.x, faulty.u, 0.01, faulty.t), b.read(sound.x, sound.u, 0.01, sound.t)
        differ += ra[L.S_YAW_RATE] != rb[L.S_YAW_RATE]
        faulty.advance(10)
        sound.advance(10)
    assert differ == 300                                          # 2 s to 5 s at 100 Hz
    assert np.array_equal(faulty.rec.x, sound.rec.x) and np.array_equal(faulty.rec.y, sound.rec.y)


@pytest.mark.parametrize("old,new,key,words", [
    ('signal = "yaw_rate"', 'signal = "yaw_rat"', "sensor_faults[0].signal", "no sensor 'yaw_rat'; known:"),
    ('signal = "yaw_rate"', 'signal = "brake_switch"', "sensor_faults[0].signal", "no sensor 'brake_switch'"),
    ('kind = "offset"', 'kind = "noise"', "sensor_faults[0].kind", "expected one of"),
    ('unit = "deg/s"', 'unit = "furlong/s"', "sensor_faults[0].unit", "unknown unit 'furlong/s'"),
    ('unit = "deg/s"', 'unit = "m/s"', "sensor_faults[0].unit", "'m/s' does not convert to yaw_rate's unit 'rad/s'"),
    ('unit = "deg/s"\n', "", "sensor_faults[0].unit", "an 'offset' fault needs the unit"),
    ('kind = "offset"', 'kind = "stuck"', "sensor_faults[0].value", "a 'stuck' fault takes no value"),
    ('start_s = 2.0', 'start_s = 2.0\nend_s = 1.5', "sensor_faults[0].end_s", "must be after start_s"),
    ('start_s = 2.0', 'start_s = -1.0', "sensor_faults[0].start_s", "at least 0"),
    ('start_s = 2.0\n', '', "sensor_faults[0].start_s", "missing key"),
])
def test_bad_faults_name_the_file_and_the_key(tmp_path, old, new, key, words):
    raises(load_scenario, edited(SCENARIO_DIR / "yaw_sensor_offset.toml", tmp_path, old, new), key, words)


def test_a_dropout_needs_a_quality_bit(tmp_path):
    src = SCENARIO_DIR / "yaw_sensor_offset.toml"
    text = src.read_text().split("[[sensor_faults]]")[0]
    p = tmp_path / "rate_dropout.toml"
    p.write_text(text + '[[sensor_faults]]\nsignal = "handwheel_rate"\nkind = "dropout"\nstart_s = 1.0\n')
    raises(load_scenario, p, "sensor_faults[0].kind", "has no quality bit in the DBC")
    p.write_text(text + '[[sensor_faults]]\nsignal = "handwheel"\nkind = "dropout"\nstart_s = 1.0\n')
    assert load_scenario(p).sensor_faults == (SensorFault("handwheel", "dropout", 1.0),)


def test_accelerometer_reads_the_rigid_body_acceleration_at_its_position(sedan, run):
    """The compiled reading against the rigid-body formula in numpy: v' + w x v + w' x rho + w x (w x rho) - g, in
    body axes, for a sensor off the CG on the rolled, pitched, yawing body of the turn."""
    rho = (0.7, -0.3, 0.2)
    cfg = replace(sedan.spec.sensors, imu_position_m=rho)
    x = run.x.copy()
    x[L.PITCH], x[L.P:L.P + 3] = 0.03, (0.05, -0.04, x[L.R])
    r = SensorCluster.for_run(run, cfg).read(x, run.u, 0.01, run.t)
    y = np.zeros(L.N_OUT)
    evaluate(x, run.u, run.p, run.prep.road, np.zeros(N_WS), y)
    v, w = x[L.U:L.U + 3], x[L.P:L.P + 3]
    acc = y[L.Y_VDOT:L.Y_VDOT + 3] + np.cross(w, v) + np.cross(y[L.Y_WDOT:L.Y_WDOT + 3], rho) \
        + np.cross(w, np.cross(w, rho))
    pitch, roll = x[L.PITCH], x[L.ROLL]
    gravity = 9.81 * np.array([-math.sin(pitch), math.cos(pitch) * math.sin(roll), math.cos(pitch) * math.cos(roll)])
    expect = acc + gravity          # specific force: the acceleration minus gravity (gravity is -g along ISO 8855 z)
    assert (r[L.S_LONG_ACCEL], r[L.S_LAT_ACCEL]) == pytest.approx((expect[0], expect[1]), abs=1e-9)


def test_handwheel_rate_pressure_and_switch(sedan, run):
    c = SensorCluster.for_run(run, sedan.spec.sensors)
    u = run.u.copy()
    u[L.U_HANDWHEEL], u[L.U_PEDAL] = 0.1, 1.5 * L.BRAKE_SWITCH_PA
    first = c.read(run.x, u, 0.01, 0.0)
    assert first[L.S_HANDWHEEL_RATE] == 0.0 and first[L.S_BRAKE_SWITCH] == 1.0
    u[L.U_HANDWHEEL], u[L.U_PEDAL] = 0.13, 0.5 * L.BRAKE_SWITCH_PA
    second = c.read(run.x, u, 0.01, 0.01)
    assert second[L.S_HANDWHEEL_RATE] == pytest.approx(3.0) and second[L.S_BRAKE_SWITCH] == 0.0
    noisy = SensorCluster.for_run(run, replace(sedan.spec.sensors, pressure_noise_pa=1e6, seed=1))
    u[L.U_PEDAL] = 0.0
    assert min(noisy.read(run.x, u, 0.01, 0.0)[L.S_MASTER_PRESSURE] for _ in range(50)) == 0.0   # never negative
