"""Open-loop simulation: the driver and the plant stepped together in one compiled loop.

`run_chunk` is the shared compiled kernel: the in-process closed loop calls it for one ECU period at a time
with the actuator requests held, the open-loop run calls it once for the whole manoeuvre. A run ends early when
the body rolls over (common.definitions): at the first recorded sample beyond the limit, which the recording keeps.
"""
from __future__ import annotations

import numpy as np

from common.definitions import ROLLOVER_ROLL_RAD
from common.jit import njit

from . import layout as L
from .driver import driver_step, new_driver_state
from .integrator import step
from .model import N_WS
from .pack import pack_vehicle
from .params import Vehicle, load_vehicle
from .plant import DEFAULT_RECORD_S, DEFAULT_STEP_S, STEP_RANGE_S, Recording, initial_state, new_delay_ring
from .scenario import Prepared, Scenario, load_scenario, prepare


@njit(cache=True)
def run_chunk(x, xn, ring, ds, u, p, road, d, path, h, k0, n, every, rec_x, rec_y, rec_u, ws, y):
    """Steps k0 .. k0+n-1 (time k*h). The driver writes u's driver inputs; the actuator requests in u are held.
    Every `every` steps the state at the step's start, its signals and the inputs are recorded at row k/every.
    Returns the steps taken: fewer than n when a recorded state had rolled over (that step is the last)."""
    nrec = rec_x.shape[0]
    for k in range(k0, k0 + n):
        driver_step(ds, x, k * h, h, d, path, u)
        step(x, ring, u, p, road, h, xn, y, ws)
        over = False
        if k % every == 0:
            r = k // every
            if r < nrec:
                for j in range(L.N_STATE):
                    rec_x[r, j] = x[j]
                for j in range(L.N_OUT):
                    rec_y[r, j] = y[j]
                for j in range(L.N_INPUT):
                    rec_u[r, j] = u[j]
            over = abs(x[L.ROLL]) > ROLLOVER_ROLL_RAD
        for j in range(L.N_STATE):
            x[j] = xn[j]
        if over:
            return k - k0 + 1
    return n


class Run:
    """Everything a closed or open loop needs, allocated once."""

    def __init__(self, scenario: Scenario, vehicle: Vehicle, step_s: float = DEFAULT_STEP_S,
                 record_s: float = DEFAULT_RECORD_S):
        lo, hi = STEP_RANGE_S
        if not lo <= step_s <= hi:
            raise ValueError(f"step_s: the plant's fixed step must be between {lo * 1e6:g} us and {hi * 1e3:g} ms,"
                             f" got {step_s}")
        self.scenario, self.vehicle = scenario, vehicle
        self.prep: Prepared = prepare(scenario, vehicle)
        self.p = pack_vehicle(vehicle)
        self.h = step_s
        self.every = max(1, int(round(record_s / step_s)))
        if abs(self.every * step_s - record_s) > 1e-9:
            raise ValueError(f"record interval {record_s} s is not a multiple of the step {step_s} s")
        self.n_steps = int(round(scenario.duration_s / step_s))
        nrec = (self.n_steps + self.every - 1) // self.every
        self.x = initial_state(self.prep.derived, self.prep.speed_mps)
        self.xn = np.empty_like(self.x)
        self.ring = new_delay_ring()
        self.ds = new_driver_state()
        self.u = np.zeros(L.N_INPUT)
        self.ws = np.zeros(N_WS)
        self.y = np.zeros(L.N_OUT)
        self.rec = Recording(np.arange(nrec) * self.every * step_s, np.zeros((nrec, L.N_STATE)),
                             np.zeros((nrec, L.N_OUT)), np.zeros((nrec, L.N_INPUT)), self.every * step_s)
        self.k = 0
        self.rolled_over_s: float | None = None        # when the body rolled over (the run then ends)

    def advance(self, n: int) -> None:
        n = min(n, self.n_steps - self.k)
        if n <= 0:
            return
        pr = self.prep
        done = run_chunk(self.x, self.xn, self.ring, self.ds, self.u, self.p, pr.road, pr.driver, pr.path, self.h,
                         self.k, n, self.every, self.rec.x, self.rec.y, self.rec.u, self.ws, self.y)
        self.k += done
        if done < n:
            rows = (self.k + self.every - 1) // self.every
            self.rolled_over_s = float(self.rec.t[rows - 1])
            self.n_steps = self.k
            self.rec = self.rec.head(rows)

    @property
    def done(self) -> bool:
        return self.k >= self.n_steps

    @property
    def t(self) -> float:
        return self.k * self.h


def simulate(scenario: Scenario, vehicle: Vehicle, step_s: float = DEFAULT_STEP_S,
             record_s: float = DEFAULT_RECORD_S) -> Run:
    run = Run(scenario, vehicle, step_s, record_s)
    run.advance(run.n_steps)
    if not np.all(np.isfinite(run.rec.x)):
        bad = int(np.argmax(~np.all(np.isfinite(run.rec.x), axis=1)))
        raise FloatingPointError(f"simulation of '{scenario.name}' on '{vehicle.name}' diverged at"
                                 f" t = {run.rec.t[bad]:.3f} s; try a smaller step")
    return run


def warm_up() -> None:
    """Compile (or load from cache) the kernels so that timing excludes compilation: the model's, the sensor
    reading's and the frame packer's."""
    from .frames import PlantFrames
    from .sensors import SensorCluster
    run = Run(load_scenario("straight"), load_vehicle("sedan"))
    run.advance(5)
    PlantFrames().sensor_frames(SensorCluster.for_run(run).read(run.x.copy(), run.u.copy(), 0.01, run.t), run.t)
