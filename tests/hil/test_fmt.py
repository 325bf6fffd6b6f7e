"""Table numbers: what rounds to zero prints unsigned (0.00, never -0.00), at every table that shows a ratio."""
from __future__ import annotations

import math

import numpy as np

from hil.campaign.summary import ratio_cell
from hil.fmt import num
from hil.tables import braking_row
from hil.timing import _ms, _x


def test_a_rounded_away_minus_is_dropped_and_nothing_else():
    assert [num(v) for v in (-0.0, -0.0001, -0.004, -0.006, 0.004, None)] == ["0.00", "0.00", "0.00", "-0.01",
                                                                           "0.00", "-"]
    assert num(-0.0001, "{:+.2f}") == "+0.00" and num(-0.01, "{:+.2f}") == "-0.01"
    assert num(-0.3, "{:.0f} %") == "0 %" and num(-0.0001, "{:.2f}x") == "0.00x"
    assert num(-math.inf) == "-inf" and num(math.nan) == "nan" and num(np.float64(-1e-9)) == "0.00"
    assert num(-1e-300, "{:.1e}") == "-1.0e-300"


def test_the_tables_ratios_print_unsigned_zeros():
    assert _x(-0.00001) == "0.00x" and _x(None) == "" and _ms(-1e-7) == "0.000" and _ms(None) == "-"
    assert ratio_cell((-0.0001, "case-3")) == "0.00 (case-3)" and ratio_cell(None) == "-"
    stop = {"stopping_distance_m": 40.04, "stopping_distance_ratio": -0.0001, "locked_wheel_stopping_distance_m": None,
            "heading_change_deg": -0.01, "lateral_deviation_m": -0.001, "pass": True}
    assert braking_row("sedan", {"mode": "esp", "braking": stop}) == \
        "| sedan | esp | 40.0 | 0.00 |  |  |  |  | 0.0 | 0.00 | pass |"
    stop["locked_share"] = 0.004
    assert braking_row("sedan", {"mode": "esp", "braking": stop}, 40.04) == \
        "| sedan | esp | 40.0 | 0.00 | 0 | 40.0 | +0.0 % |  | 0.0 | 0.00 | pass |"
