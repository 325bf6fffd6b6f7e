"""The ECU's entities in the run's recording: what a row (rows.FIELDS) becomes, in display units.

    ecu/estimate/*    the estimator (speed, sideslip and its rate, slips, model trust)
    ecu/reference/*   the desired yaw rate, the sideslip bounds, the driver's road-wheel angle
    ecu/error/*       yaw-rate error
    ecu/active/*      which actuator is active (AFS, ESP)
    ecu/decision/*    the upper layer: over/understeer, front-axle authority, AFS target
    ecu/moment/*      yaw moments: total demand, given to the AFS, left to the brakes
    ecu/commands/*    the AFS angle and the four pressure requests sent
    ecu/faults/*      input faults and degraded mode
"""
from __future__ import annotations

import math

import numpy as np

from common.layout import columns_of
from common.wheels import WHEELS
from rrlog import series as S
from rrlog.series import Series

from .rows import FIELDS
from .signals import Commands, CycleLog, Faults

WHEEL_COLORS = {"fl": (31, 119, 180), "fr": (255, 127, 14), "rl": (44, 160, 44), "rr": (214, 39, 40)}
ESTIMATE, DESIRED, BOUND, COMMAND = (31, 119, 180), (44, 160, 44), (150, 150, 150), (214, 39, 40)
COLORS = {"speed_est": ESTIMATE, "beta_est": ESTIMATE, "ref_yaw_rate": DESIRED, "beta_bound": BOUND,
          "afs_active": COMMAND, "esp_active": ESTIMATE, "oversteer": (148, 103, 189), "understeer": (140, 86, 75),
          "moment_afs": COMMAND, "yaw_moment": ESTIMATE, "afs_cmd": COMMAND,
          **{f"slip_est_{i}": WHEEL_COLORS[w] for i, w in enumerate(WHEELS)}}


def color(field, wheel):
    return WHEEL_COLORS[WHEELS[wheel]] if wheel is not None else COLORS.get(field.name)


def _faults():
    """The fault flags under their ecu.csv names (fault_timeout, ...)."""
    return [Series(s.entity, f"fault_{s.source}", s.label) for s in S.from_fields(columns_of(Faults))]


SERIES = [*S.from_fields(columns_of(CycleLog), color), *S.from_fields(columns_of(Commands), color), *_faults(),
          Series("ecu/reference/sideslip_bound/lower", "beta_bound_rad", "sideslip bound (deg)", -math.degrees(1.0),
                 BOUND),
          Series("ecu/faults/degraded", "degraded", "degraded (0/1)")]


class Ecu:
    def static(self):
        return S.styles(SERIES)

    def columns(self, t: np.ndarray, values: np.ndarray):
        return S.columns(SERIES, {name: values[:, i] for i, name in enumerate(FIELDS)})
