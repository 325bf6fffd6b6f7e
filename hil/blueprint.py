"""The default layout of a run's recording in the viewer, built once and sent with the harness's share.

Left, in tabs: the paper's figures (steering angle and speed; yaw rate against desired and sideslip; control
signals and roll angle), the controller's decisions, tyre forces and loads per wheel, and timing with bus health.
Right: the 3-D view of the car and its path, and the events of all three processes.
"""
from __future__ import annotations

from pathlib import Path

import rerun.blueprint as rrb

from common.wheels import WHEELS
from rrlog import APP_ID
from rrlog.sink import SIM_TIME



def _plot(name: str, *contents: str) -> rrb.TimeSeriesView:
    return rrb.TimeSeriesView(name=name, origin="/", contents=list(contents))


def paper_figures() -> rrb.Container:
    return rrb.Vertical(
        rrb.Horizontal(_plot("steering angle", "/plant/driver/handwheel"),
                       _plot("speed", "/plant/vehicle/speed", "/ecu/estimate/speed")),
        rrb.Horizontal(_plot("yaw rate", "/plant/vehicle/yaw_rate", "/ecu/reference/yaw_rate"),
                       _plot("sideslip", "/plant/vehicle/sideslip", "/ecu/estimate/sideslip",
                             "/ecu/reference/sideslip_bound/**")),
        rrb.Horizontal(_plot("AFS angle", "/ecu/commands/afs", "/plant/steering/afs_angle"),
                       _plot("brake pressure requests", "/ecu/commands/pressure/**"),
                       _plot("roll angle", "/plant/vehicle/roll")),
        name="paper figures")


def decisions() -> rrb.Container:
    return rrb.Vertical(
        _plot("activation", "/ecu/active/**", "/ecu/decision/oversteer", "/ecu/decision/understeer"),
        _plot("yaw moments", "/ecu/moment/**"),
        _plot("yaw-rate error", "/ecu/error/**"),
        _plot("front-axle authority", "/ecu/decision/afs_authority", "/ecu/estimate/model_trust"),
        name="controller")


def tyres() -> rrb.Container:
    return rrb.Grid(*(_plot(f"{w}: tyre forces and load", f"/plant/wheels/{w}/fx", f"/plant/wheels/{w}/fy",
                            f"/plant/wheels/{w}/fz") for w in WHEELS),
                    _plot("longitudinal slip", *(f"/plant/wheels/{w}/slip_x" for w in WHEELS)),
                    _plot("brake pressure", *(f"/plant/wheels/{w}/brake_pressure" for w in WHEELS)),
                    grid_columns=2, name="tyres")


def timing() -> rrb.Container:
    return rrb.Vertical(_plot("lateness", "/plant/timing/lateness", "/ecu/timing/lateness"),
                        _plot("compute time", "/plant/timing/compute", "/ecu/timing/compute"),
                        _plot("bus health (totals)", "/plant/health/total/**", "/ecu/health/total/**"),
                        name="timing")


def build() -> rrb.Blueprint:
    world = rrb.Spatial3DView(name="3-D", origin="/world",
                              eye_controls=rrb.EyeControls3D(tracking_entity="/world/car"))
    events = rrb.TextLogView(name="events", origin="/", contents=["/hil/events", "/plant/events", "/ecu/events"])
    return rrb.Blueprint(
        rrb.Horizontal(rrb.Tabs(paper_figures(), decisions(), tyres(), timing()),
                       rrb.Vertical(world, events, row_shares=[3, 1]),
                       column_shares=[3, 2]),
        rrb.TimePanel(timeline=SIM_TIME),
        collapse_panels=False)


def save(path: Path) -> Path:
    build().save(APP_ID, str(path))
    return path
