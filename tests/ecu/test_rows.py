"""ecu.csv's rows: the loop's joined rows (RowWriter.write_values) are byte for byte csv.DictWriter's."""
import math
import random

import numpy as np
from ecu.calibration import load_tuning
from ecu.core import EcuCore
from ecu.rows import FIELDS, RowWriter, output_values
from hil.calibrate import write_for
from plant_sim.params import load_vehicle

from test_ecu_core import inputs

SPECIAL = [0.0, -0.0, 1e-300, -1e300, 5e-324, math.nan, math.inf, -math.inf, 0.1, 1 / 3, 22.220214111436043]


def both(tmp_path, rows):
    """The file from write (csv.DictWriter on ecu_row's dicts) and the one from write_values."""
    a, b = RowWriter(tmp_path / "dict.csv"), RowWriter(tmp_path / "joined.csv")
    for t, values in rows:
        a.write({"time_s": t, **dict(zip(FIELDS, values))})
        b.write_values(t, values)
    a.close()
    b.close()
    return (tmp_path / "dict.csv").read_bytes(), (tmp_path / "joined.csv").read_bytes()


def test_joined_rows_are_the_dict_writers_bytes_for_floats_bools_and_numpy_scalars(tmp_path):
    rng = random.Random(7)
    kinds = [lambda: rng.choice(SPECIAL), lambda: rng.uniform(-1e6, 1e6), lambda: rng.random() < 0.5,
             lambda: np.float64(rng.gauss(0, 1)), lambda: float(rng.randint(-5, 5))]
    rows = [(rng.uniform(0, 10), [rng.choice(kinds)() for _ in FIELDS]) for _ in range(500)]
    dict_bytes, joined = both(tmp_path, rows)
    assert joined == dict_bytes and joined.count(b"\r\n") == 501


def test_a_real_cores_rows_read_the_same_and_append_continues_without_a_header(tmp_path):
    vm = write_for(load_vehicle("sedan"), tmp_path / "ecu_vehicle.toml")
    core = EcuCore("integrated", vm, load_tuning())
    rows = [(k * core.dt, output_values(core.step(inputs(k * core.dt, 0.3 * math.sin(k / 10), 60.0,
                                                          counter=k % 16)))) for k in range(200)]
    dict_bytes, joined = both(tmp_path, rows)
    assert joined == dict_bytes
    more = RowWriter(tmp_path / "joined.csv", append=True)
    more.write_values(9.0, rows[0][1])
    more.close()
    text = (tmp_path / "joined.csv").read_bytes()
    assert text.count(b"time_s") == 1 and text.endswith(b"\r\n") and text.count(b"\r\n") == 202


def test_a_successor_made_before_its_predecessor_wrote_still_writes_no_second_header(tmp_path):
    """A standby ECU (a restart) makes its writer at the run's start, before the first ECU's first row."""
    path = tmp_path / "ecu.csv"
    later = RowWriter(path, append=True)
    assert not path.exists()                                   # nothing opened while it stands by
    first = RowWriter(path)
    values = [0.0] * len(FIELDS)
    first.write_values(0.0, values)
    first.close()
    later.write_values(1.0, values)
    later.close()
    text = path.read_bytes()
    assert text.count(b"time_s") == 1 and text.count(b"\r\n") == 3
