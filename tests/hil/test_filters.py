"""The zero-phase low-pass the KPIs filter with (FMVSS 126: yaw rate and lateral acceleration at 6 Hz).

The first tests check what any zero-phase low-pass at that cut-off must do, whatever its order: unit DC gain, no
lag (a ramp and a sine's peaks come through where they were, the impulse response is symmetric), the pass band
kept, the cut-off attenuated, five times the cut-off nearly gone. The last ones check the standard's design, a
12-pole phaseless Butterworth (6th order forward and backward), against the Butterworth magnitude it is built
from."""
import math

import numpy as np
import pytest

from hil.filters import fmvss126_filter, lowpass_zero_phase

FC = 6.0                      # Hz, FMVSS 126
STEPS = [0.001, 0.01]         # the plant's step and the 100 Hz of the recorded signals


def sine_response(f_hz: float, dt: float, seconds: float = 20.0) -> tuple[float, float]:
    """Gain and phase (rad) of the filter for a sine at f_hz, fitted on the middle half of a long record, away
    from the start-up at both ends."""
    t = np.arange(0.0, seconds, dt)
    y = lowpass_zero_phase(np.sin(2 * math.pi * f_hz * t), FC, dt)
    mid = slice(len(t) // 4, 3 * len(t) // 4)
    basis = np.column_stack([np.sin(2 * math.pi * f_hz * t[mid]), np.cos(2 * math.pi * f_hz * t[mid])])
    (s, c), *_ = np.linalg.lstsq(basis, y[mid], rcond=None)
    return math.hypot(s, c), math.atan2(c, s)


# --- any zero-phase low-pass at 6 Hz --------------------------------------------------------------------------

@pytest.mark.parametrize("dt", STEPS)
def test_dc_gain_is_one(dt):
    x = np.full(3000, 3.7)
    assert np.allclose(lowpass_zero_phase(x, FC, dt), 3.7, rtol=0, atol=1e-9)


@pytest.mark.parametrize("dt", STEPS)
def test_a_ramp_comes_through_without_lag(dt):
    """A causal low-pass delays a ramp; a zero-phase one (symmetric kernel of unit sum) leaves it in place."""
    t = np.arange(0.0, 10.0, dt)
    x = 2.0 + 0.8 * t
    y = lowpass_zero_phase(x, FC, dt)
    mid = slice(len(t) // 4, 3 * len(t) // 4)
    assert np.max(np.abs(y[mid] - x[mid])) < 1e-6


@pytest.mark.parametrize("dt", STEPS)
def test_impulse_response_is_symmetric(dt):
    n, k0 = 4001, 2000
    x = np.zeros(n)
    x[k0] = 1.0
    h = lowpass_zero_phase(x, FC, dt)
    assert int(np.argmax(h)) == k0
    left, right = h[k0 - 1::-1][:1000], h[k0 + 1:][:1000]
    assert np.max(np.abs(left - right)) < 1e-9 * h[k0]
    assert h.sum() == pytest.approx(1.0, abs=1e-7)      # unit DC gain, to the precision of a 12-pole IIR


@pytest.mark.parametrize("dt", STEPS)
def test_a_sine_keeps_its_phase_and_its_peaks_stay_in_place(dt):
    f = FC / 4
    gain, phase = sine_response(f, dt)
    assert abs(phase) < 1e-6
    t = np.arange(0.0, 8.0, dt)
    x = np.sin(2 * math.pi * f * t + 0.3)
    y = lowpass_zero_phase(x, FC, dt)
    inner = (t > 2.0) & (t < 6.0)
    peaks_x = np.flatnonzero(inner[1:-1] & (x[1:-1] > x[:-2]) & (x[1:-1] >= x[2:])) + 1
    peaks_y = np.flatnonzero(inner[1:-1] & (y[1:-1] > y[:-2]) & (y[1:-1] >= y[2:])) + 1
    assert len(peaks_x) == 6 and np.array_equal(peaks_x, peaks_y)


@pytest.mark.parametrize("dt", STEPS)
def test_pass_band_is_kept(dt):
    for f in (0.1, 0.5, FC / 10):
        gain, phase = sine_response(f, dt)
        assert gain == pytest.approx(1.0, abs=0.002) and abs(phase) < 1e-6, f


@pytest.mark.parametrize("dt", STEPS)
def test_the_cut_off_is_attenuated_as_a_butterworth_cut_off(dt):
    """At its cut-off a zero-phase Butterworth passes 1/sqrt(2) (designed for the pair) down to 1/2 (each pass
    at its -3 dB point); whatever the order."""
    gain, phase = sine_response(FC, dt)
    assert 0.5 - 1e-3 <= gain <= 1 / math.sqrt(2) + 1e-3 and abs(phase) < 1e-6


@pytest.mark.parametrize("dt", STEPS)
def test_five_times_the_cut_off_is_nearly_gone(dt):
    gain, _ = sine_response(5 * FC, dt)
    assert gain < 0.01                       # -40 dB; a 12-pole design is far below


def test_linear_and_time_invariant_in_the_interior():
    dt = 0.001
    t = np.arange(0.0, 10.0, dt)
    a, b = np.sin(2 * math.pi * 1.3 * t), np.cos(2 * math.pi * 9.0 * t) * t
    mixed = lowpass_zero_phase(2.0 * a - 0.5 * b, FC, dt)
    assert np.allclose(mixed, 2.0 * lowpass_zero_phase(a, FC, dt) - 0.5 * lowpass_zero_phase(b, FC, dt),
                       atol=1e-9)


# --- the standard's design: 12-pole phaseless Butterworth (6th order each way) ----------------------------------

def butterworth_gain(f_hz: float, dt: float, order: int) -> float:
    """|H| of a digital Butterworth low-pass from the bilinear transform with the cut-off pre-warped:
    |H|^2 = 1 / (1 + (tan(pi f dt) / tan(pi fc dt))^(2 order))."""
    ratio = math.tan(math.pi * f_hz * dt) / math.tan(math.pi * FC * dt)
    return 1.0 / math.sqrt(1.0 + ratio ** (2 * order))


@pytest.mark.parametrize("dt", STEPS)
@pytest.mark.parametrize("multiple", [0.25, 0.5, 1.0, 1.5, 2.0])
def test_forward_backward_gain_is_the_square_of_a_sixth_order_butterworth(dt, multiple):
    """Forward and backward: the gain squared, the phase cancelled. At the cut-off 0.5 (-6 dB in amplitude);
    twice the cut-off 1/(1 + 2^12) ~ 2.4e-4."""
    f = multiple * FC
    gain, _ = sine_response(f, dt)
    assert gain == pytest.approx(butterworth_gain(f, dt, order=6) ** 2, rel=1e-3, abs=1e-7)
    if multiple == 1.0:
        assert gain == pytest.approx(0.5, rel=1e-3)


def test_the_fmvss126_filter_is_the_standards():
    """12 poles at 6 Hz: the filter the standard names, on the recorded 100 Hz signals."""
    t = np.arange(0.0, 20.0, 0.01)
    x = np.sin(2 * math.pi * 2.0 * t) + np.sin(2 * math.pi * 15.0 * t)
    y = fmvss126_filter(x, 0.01)
    mid = slice(500, 1500)
    assert np.max(np.abs(y[mid] - np.sin(2 * math.pi * 2.0 * t[mid]))) < 2e-3
