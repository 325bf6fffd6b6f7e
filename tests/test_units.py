"""Each unit's conversions are one multiplication or division (what compiled frame packing repeats), and compute
exactly what the math module's and common.units' own functions do."""
import math

import numpy as np
import pytest

from common.units import UNITS, bar_to_pa, kmh_to_mps, mps_to_kmh, pa_to_bar

REFERENCE = {"km/h": (kmh_to_mps, mps_to_kmh), "deg": (math.radians, math.degrees),
             "deg/s": (math.radians, math.degrees), "bar": (bar_to_pa, pa_to_bar)}
VALUES = np.concatenate([np.random.default_rng(1).uniform(-1e6, 1e6, 20000),
                         np.random.default_rng(2).uniform(-1, 1, 20000), [0.0, -0.0, 1e300, -5e-324]]).tolist()


@pytest.mark.parametrize("name", sorted(REFERENCE))
def test_conversions_are_the_reference_functions_bit_for_bit(name):
    u, (to_si, from_si) = UNITS[name], REFERENCE[name]
    for v in VALUES + [3, -7]:
        for mine, ref in ((u.to_si(v), to_si(v)), (u.from_si(v), from_si(v))):
            assert mine == ref and math.copysign(1, mine) == math.copysign(1, ref), (name, v)


def test_every_factor_is_its_function():
    for u in UNITS.values():
        for factor, fn in ((u.to_si_factor, u.to_si), (u.from_si_factor, u.from_si)):
            for v in VALUES[:200]:
                expect = v if factor.identity else (v / factor.k if factor.divide else v * factor.k)
                assert fn(v) == expect
