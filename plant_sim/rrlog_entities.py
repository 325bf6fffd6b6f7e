"""The plant's entities in the run's recording: what a truth row, a sensor reading and a timing row become.

Runs where the rerun work is done (the log writer, or the harness for a finished run); the loop side is
`rrlog_plant.py`. Scalars are logged in display units (deg, km/h, bar), named with their unit. The 3-D view
(`world/`): the car body as a box and its wheels, posed by the plant (position, yaw, pitch, roll; suspension
travel and steer per wheel), its path, and the cones of a lane change.
"""
from __future__ import annotations

import math

import numpy as np
import rerun as rr

from common.wheels import WHEELS
from rrlog import series as S

from . import layout as L
from .plant import Recording
from .signals import truth_columns

WHEEL_COLORS = {"fl": (31, 119, 180), "fr": (255, 127, 14), "rl": (44, 160, 44), "rr": (214, 39, 40)}
FORCE_COLORS = {"fx": (31, 119, 180), "fy": (214, 39, 40), "fz": (90, 90, 90)}
TRUTH_COLOR = (20, 20, 20)
FIELD_COLORS = {"yaw_rate": TRUTH_COLOR, "sideslip": TRUTH_COLOR, "speed": TRUTH_COLOR, "handwheel": TRUTH_COLOR,
                "roll": (148, 103, 189), "afs_angle": (214, 39, 40)}
PATH_HZ = 10.0                  # path rows per simulated second (each row holds the path so far)
PATH_POINT_S = 0.05             # one path point per this much simulated time


def color(field, wheel):
    if field.name in FORCE_COLORS:
        return FORCE_COLORS[field.name]
    if wheel is not None:
        return WHEEL_COLORS[WHEELS[wheel]]
    return FIELD_COLORS.get(field.name)


TRUTH_SERIES = S.from_fields(L.PLANT.recorded_columns(), color)
SENSOR_SERIES = S.from_fields(L.SENSORS.columns(), color)
SENSOR_COLUMNS = [f.column(wheel) for f, wheel in L.SENSORS.columns()]


def quaternion_zyx(yaw, pitch, roll) -> np.ndarray:
    """(n x 4, xyzw) for the ZYX Euler angles the plant uses."""
    cy, sy = np.cos(yaw / 2), np.sin(yaw / 2)
    cp, sp = np.cos(pitch / 2), np.sin(pitch / 2)
    cr, sr = np.cos(roll / 2), np.sin(roll / 2)
    return np.column_stack([sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
                            cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy])


class Truth:
    """Truth rows (t, then x, y, u) to the vehicle's scalars and the 3-D view."""

    def __init__(self, geometry: dict, cones: list | None = None):
        self.g = geometry
        self.cones = cones
        self.path_t: list[float] = []
        self.path_xy: list[tuple[float, float]] = []
        self.next_point = self.next_row = -math.inf

    def static(self):
        g = self.g
        out = S.styles(TRUTH_SERIES)
        out.append(("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP))
        out.append(("world/car/body", rr.Boxes3D(centers=[g["body_centre_m"]], half_sizes=[g["body_half_m"]],
                                                 colors=[(70, 110, 170)], fill_mode="solid")))
        axle = [math.sin(math.pi / 4), 0.0, 0.0, math.cos(math.pi / 4)]      # the cylinder's axis onto body y
        for w, r, width in zip(WHEELS, g["tyre_radius_m"], g["tyre_width_m"]):
            out.append((f"world/car/wheels/{w}", rr.Cylinders3D(lengths=[width], radii=[r], quaternions=[axle],
                                                                colors=[(30, 30, 30)], fill_mode="solid")))
        if self.cones:
            c = np.asarray(self.cones, dtype=float)
            out.append(("world/cones", rr.Cylinders3D(lengths=np.full(len(c), 0.5), radii=np.full(len(c), 0.1),
                                                      centers=np.column_stack([c, np.full(len(c), 0.25)]),
                                                      colors=[(255, 120, 0)], fill_mode="solid")))
        return out

    def columns(self, t: np.ndarray, values: np.ndarray):
        x = values[:, :L.N_STATE]
        y = values[:, L.N_STATE:L.N_STATE + L.N_OUT]
        u = values[:, L.N_STATE + L.N_OUT:]
        cols = truth_columns(Recording(t, x, y, u, float("nan")))
        out = S.columns(TRUTH_SERIES, cols)
        out.append(("world/car", rr.Transform3D.columns(
            translation=x[:, [L.X, L.Y, L.Z]], quaternion=quaternion_zyx(x[:, L.YAW], x[:, L.PITCH], x[:, L.ROLL])),
            None))
        centres = np.asarray(self.g["wheel_centres_m"], dtype=float)
        for i, w in enumerate(WHEELS):
            pos = np.tile(centres[i], (len(t), 1))
            pos[:, 2] += x[:, L.ZK + i]
            zero = np.zeros(len(t))
            out.append((f"world/car/wheels/{w}", rr.Transform3D.columns(
                translation=pos, quaternion=quaternion_zyx(y[:, L.Y_DELTA + i], zero, zero)), None))
        out.extend(self._path(t, x[:, L.X], x[:, L.Y]))
        return out

    def _path(self, t, xs, ys):
        """The path so far, PATH_HZ rows per simulated second (kept across blocks)."""
        rows, strips = [], []
        for i, ti in enumerate(t):
            if ti >= self.next_point:
                self.path_t.append(ti)
                self.path_xy.append((xs[i], ys[i]))
                self.next_point = ti + PATH_POINT_S
            if ti >= self.next_row:
                pts = np.array(self.path_xy + [(xs[i], ys[i])])
                strips.append(np.column_stack([pts, np.full(len(pts), 0.02)]))
                rows.append(i)
                self.next_row = ti + 1.0 / PATH_HZ
        if not rows:
            return []
        return [("world/path", rr.LineStrips3D.columns(strips=strips, colors=[(40, 40, 40)] * len(strips)),
                 np.asarray(rows))]


class Sensors:
    """Sensor readings as the plant sent them (layout.SENSORS per row)."""

    def static(self):
        return S.styles(SENSOR_SERIES)

    def columns(self, t: np.ndarray, values: np.ndarray):
        return S.columns(SENSOR_SERIES, {name: values[:, i] for i, name in enumerate(SENSOR_COLUMNS)})
