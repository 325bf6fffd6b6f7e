"""The plant's journal: the rows a bus run leaves on disk read back, even with a row torn by a kill."""
import numpy as np


def test_journal_round_trip_and_a_torn_last_row(tmp_path):
    from plant_sim.journal import Journal, filled_rows, read_journal
    from plant_sim.params import load_vehicle
    from plant_sim.scenario import load_scenario
    from plant_sim.simulate import Run
    run = Run(load_scenario("straight", {"duration_s": 0.2}), load_vehicle("sedan"))
    j = Journal(tmp_path / "r.f64", run.rec.dt)
    for _ in range(12):
        run.advance(10)
        j.sync(run)
    j.close()
    rec = read_journal(tmp_path / "r.f64")
    n = filled_rows(run)
    assert n == 12 and rec.t.size == n and rec.dt == run.rec.dt
    for a, b in ((rec.t, run.rec.t), (rec.x, run.rec.x), (rec.y, run.rec.y), (rec.u, run.rec.u)):
        assert np.array_equal(a, b[:n]) and a.flags.c_contiguous
    with open(tmp_path / "r.f64", "ab") as f:
        f.write(b"\0" * 100)                    # a row cut by a kill
    assert read_journal(tmp_path / "r.f64").t.size == n
