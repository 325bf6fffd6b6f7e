"""Zero-phase low-pass filtering as the test standards prescribe it.

FMVSS 126 S7.9.3 (data processing): the raw yaw rate and lateral acceleration are filtered with a 12-pole phaseless
Butterworth filter with a 6 Hz cut-off: a 6th-order Butterworth run forward and then backward (12 poles in all,
no phase), SciPy's `sosfiltfilt` on second-order sections.
"""
from __future__ import annotations

import numpy as np

FMVSS126_ORDER = 6            # each pass; forward and backward: the standard's 12 poles
FMVSS126_CUTOFF_HZ = 6.0


def lowpass_zero_phase(x: np.ndarray, cutoff_hz: float, dt: float, order: int = FMVSS126_ORDER) -> np.ndarray:
    """Forward-backward Butterworth low-pass of `order` per pass (2 x order poles, zero phase)."""
    from scipy.signal import butter, sosfiltfilt    # here: SciPy loads only where a standard's data is processed
    sos = butter(order, cutoff_hz, btype="low", fs=1.0 / dt, output="sos")
    return sosfiltfilt(sos, np.asarray(x, dtype=float))


def fmvss126_filter(x: np.ndarray, dt: float) -> np.ndarray:
    """FMVSS 126's 12-pole phaseless Butterworth at 6 Hz."""
    return lowpass_zero_phase(x, FMVSS126_CUTOFF_HZ, dt)
