"""Wheel brakes: per wheel a hydraulic modulator, a transport delay, then rate-limited first-order hydraulics,
0..p_max. A wheel the ECU does not control follows the master cylinder (the driver's pedal, inlet valve open); a
wheel it controls goes to the ECU's target, below the master cylinder's pressure (inlet closed, outlet dumping: ABS)
or above it (the pump builds: ESP). The brake torque (gain times pressure) is what the integrator resolves against
the wheel's spin as dry friction."""
from __future__ import annotations

from common.jit import njit
from common.units import PA_PER_BAR, bar_to_pa
from common.wheels import WHEELS

from .. import layout as L

# without commands no wheel is controlled: every wheel follows the master cylinder, the pedal still brakes
SAFE_INPUTS = {**{f"brake_request_{w}": 0.0 for w in WHEELS}, **{f"brake_control_{w}": 0.0 for w in WHEELS}}


def request_limits(vehicle) -> dict[str, tuple[float, float]]:
    """What a command may ask (SI): a pressure up to the modulator's maximum; control on or off."""
    pmax = bar_to_pa(vehicle.spec.brakes.max_pressure_bar)
    return {**{f"brake_request_{w}": (0.0, pmax) for w in WHEELS}, **{f"brake_control_{w}": (0.0, 1.0) for w in WHEELS}}


def pack(p, vehicle) -> None:
    s = vehicle.spec
    br = s.brakes
    for i, axle in enumerate((s.front, s.front, s.rear, s.rear)):
        p[L.P_KBRAKE + i] = axle.brake_gain_nmpbar / PA_PER_BAR
    p[L.P_PMAX] = bar_to_pa(br.max_pressure_bar)
    p[L.P_BRAKE_TAU] = br.time_constant_s
    p[L.P_BRAKE_DELAY] = br.delay_s
    p[L.P_BUILD_RATE] = bar_to_pa(br.build_rate_barps)
    p[L.P_RELEASE_RATE] = bar_to_pa(br.release_rate_barps)


@njit(cache=True)
def capacity(x, p, i):
    """Brake torque wheel i's pressure can give now, N m."""
    return p[L.P_KBRAKE + i] * x[L.PB + i]


@njit(cache=True)
def advance(x, ring, u, p, h, xn):
    n = min(max(int(round(p[L.P_BRAKE_DELAY] / h)), 0), L.N_DELAY_MAX - 1)
    head = int(x[L.DELAY_HEAD])
    new_head = (head + 1) % L.N_DELAY_MAX
    pmax = p[L.P_PMAX]
    for i in range(4):
        req = u[L.U_PREQ + i] if u[L.U_PCTL + i] > 0.5 else u[L.U_PEDAL]
        ring[new_head, i] = min(max(req, 0.0), pmax)
    xn[L.DELAY_HEAD] = new_head
    tail = (new_head - n) % L.N_DELAY_MAX
    for i in range(4):
        target = ring[tail, i]
        rate = (target - x[L.PB + i]) / p[L.P_BRAKE_TAU]
        rate = min(max(rate, -p[L.P_RELEASE_RATE]), p[L.P_BUILD_RATE])
        xn[L.PB + i] = min(max(x[L.PB + i] + h * rate, 0.0), pmax)
