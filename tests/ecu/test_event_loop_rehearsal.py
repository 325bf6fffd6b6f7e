"""The event loop's rehearsal (ecu.process.Rehearsal): fed the frames the ECU took, one cycle behind, it makes the
very command frames the ECU sent for that cycle (the same code on the same data: what it warms is what runs), and
it shares no state with the ECU; a cycle it had no time for is fed with the next, which it then steps."""
import can

from ecu.calibration import load_tuning
from ecu.core import EcuCore
from ecu.frames import EcuFrames
from ecu.process import Rehearsal, Sample
from dbc.wire import TIME_FRAME
from hil.calibrate import vehicle_model
from plant_sim.actuators import request_limits
from plant_sim.frames import PlantFrames
from plant_sim.params import load_vehicle
from plant_sim.scenario import load_scenario
from plant_sim.sensors import SensorCluster
from plant_sim.simulate import Run

KEY = bytes(range(16, 32))
MODE = "allocation"


def test_the_rehearsal_makes_what_the_ecu_sent_one_cycle_before():
    vehicle = load_vehicle("sedan")
    run = Run(load_scenario("fmvss126_swd", {"duration_s": 1.6}), vehicle)
    vm, tuning = vehicle_model(vehicle), load_tuning("default", {})
    sensors, plant = SensorCluster.for_run(run), PlantFrames(KEY, request_limits(vehicle))
    ecu, core, sample = EcuFrames(MODE, KEY), EcuCore(MODE, vm, tuning), Sample()
    rehearsal = Rehearsal(MODE, vm, tuning, KEY)
    assert rehearsal.core is not core and rehearsal.frames is not ecu
    sent, rehearsed, skipped = [], [], 0
    for k in range(160):
        t = run.t
        if k % 20 == 10:
            skipped += 1                    # no time to rehearse this cycle: the next rehearsal feeds it too
        elif k:
            rehearsed.append((len(sent) - 1, rehearsal()))
        commands = None
        for fid, data in plant.sensor_frames(sensors.read(run.x, run.u, tuning.period_s, t), t):
            msg = can.Message(arbitration_id=fid, data=data, is_extended_id=False)
            rehearsal.take(msg, t)
            for name in ecu.auth.feed_message(msg, t):
                if sample.complete(name, ecu.parser.is_valid(TIME_FRAME, t)):
                    commands = ecu.command_frames(core.step(ecu.inputs(t)), t)
        assert commands is not None
        sent.append(commands)
        rehearsal.cycle_done()
        for fid, data in commands:
            plant.feed(fid, data, t)
        plant.apply_requests(run.u, t)
        run.advance(10)
    assert skipped == 8 and all(frames for _, frames in rehearsed)
    # until the first cycle without a rehearsal, each is byte-exact (counters, freshness, MAC); after one, it has
    # stepped its core a cycle fewer, and makes the same frames
    exact = [(i, frames) for i, frames in rehearsed if i < 9]
    assert len(exact) == 9 and all(frames == sent[i] for i, frames in exact)
    assert all([fid for fid, _ in frames] == [fid for fid, _ in sent[i]] for i, frames in rehearsed)


def test_the_rehearsal_keeps_a_bounded_number_of_frames():
    """A sample that never completes (a sensor frame gone) must not make it hold every frame since."""
    vehicle = load_vehicle("sedan")
    rehearsal = Rehearsal(MODE, vehicle_model(vehicle), load_tuning("default", {}), KEY)
    frame = can.Message(arbitration_id=0x0A0, data=bytes(8), is_extended_id=False)
    for k in range(1000):
        rehearsal.take(frame, 0.01 * k)
        if k % 7 == 0:
            rehearsal.cycle_done()
    assert len(rehearsal.taking) <= Rehearsal.MAX_FRAMES and len(rehearsal.due) <= Rehearsal.MAX_FRAMES
    assert rehearsal() == []                # nothing it was fed made a sample: nothing stepped
    assert not rehearsal.due
