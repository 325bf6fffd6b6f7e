"""The manoeuvres a scenario can name (its `standard` key), each declared once: the key its metrics have in a
report, how they are measured from the plant's truth (hil.kpi), and the cells compare tables show of them.
A scenario names one of these; a standard without metrics of its own is judged by the general KPIs alone.

Adding a scenario type: its entry here (with its metrics in hil/kpi.py if it has any) and its TOML file in
plant_sim/scenarios/; a new steering profile also needs its code in plant_sim/layout.py (STEER_TYPES) and
plant_sim/driver.py.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from . import kpi
from .fmt import num


@dataclass(frozen=True)
class Standard:
    name: str                                      # the scenario's `standard` value
    description: str
    key: str | None = None                         # the report section of its metrics
    measure: Callable | None = None                # (cols, scenario, vehicle, amplitude_rad, a_deg) -> metrics
    cells: tuple[tuple[str, Callable], ...] = field(default=())     # compare-table columns: (header, metrics -> text)
    marks: Callable | None = None                  # (scenario, amplitude_rad) -> ((label, time_s), ...) for figures


def _verdict(m: dict) -> str:
    """pass, FAIL, or n/e: not evaluated (FMVSS 126 without A)."""
    return {True: "pass", False: "FAIL", None: "n/e"}[m["pass"]]


def swd_marks(sc, amplitude_rad: float) -> tuple[tuple[str, float], ...]:
    """The sine with dwell's beginning and completion of steer and the times its yaw-rate ratios are taken at."""
    bos, cos = kpi.swd_times(sc, amplitude_rad)
    return (("BOS", bos), ("COS", cos), *((f"COS+{dt:.2f}", cos + dt) for dt, _ in kpi.SWD_RATIO_POINTS))


def locked_percent(b: dict, none: str = "-") -> str:
    """A stop's share on four locked wheels (kpi.braking's `locked_share`), in %; `none` without the wheel speeds."""
    share = b.get("locked_share")
    return num(None if share is None else share * 100, "{:.0f}", none)


BRAKING_CELLS = (("stop dist. (m)", lambda b: num(b["stopping_distance_m"], "{:.1f}")),
                 ("ratio to ideal", lambda b: num(b["stopping_distance_ratio"])),
                 ("wheels locked (%)", locked_percent),
                 ("heading change (deg)", lambda b: num(b["heading_change_deg"], "{:.1f}")),
                 ("lat. dev. (m)", lambda b: num(b["lateral_deviation_m"])),
                 ("braking", _verdict))

STANDARDS = {s.name: s for s in (
    Standard("none", "no standard: general KPIs only"),
    Standard("straight", "straight driving"),
    Standard("paper_sine", "the paper's sinusoidal steering"),
    Standard("ramp_steer", "slow ramp steer (understeer gradient)"),
    Standard("split_mu_braking", "straight-line braking on split friction", "braking",
             lambda c, sc, veh, amp, a_deg: kpi.braking(c), BRAKING_CELLS),
    Standard("straight_braking", "straight-line braking", "braking",
             lambda c, sc, veh, amp, a_deg: kpi.braking(c, veh), BRAKING_CELLS),
    Standard("brake_in_turn", "braking in a steady turn"),
    Standard("mu_step", "cornering across a friction step"),
    Standard("fmvss126_sis", "FMVSS 126 slowly increasing steer: finds A", "fmvss126_sis",
             lambda c, sc, veh, amp, a_deg: {"A_deg": kpi.find_a(c)}),
    Standard("fmvss126_swd", "FMVSS 126 sine with dwell", "fmvss126",
             lambda c, sc, veh, amp, a_deg: kpi.fmvss126(c, sc, amp, a_deg),
             (("ratio COS+1.00", lambda f: num(f["yaw_ratio_cos_1_00"])),
              ("ratio COS+1.75", lambda f: num(f["yaw_ratio_cos_1_75"])),
              ("lat. disp. (m)", lambda f: num(f["lateral_displacement_m"])),
              ("FMVSS 126", _verdict)), swd_marks),
    Standard("iso3888_2", "ISO 3888-2 obstacle avoidance (double lane change)", "iso3888_2",
             lambda c, sc, veh, amp, a_deg: kpi.iso3888_2(c, sc, veh),
             (("cones hit", lambda i: str(i["cones_hit"])),
              ("path dev. RMS (m)", lambda i: num(i["path_deviation_rms_m"])),
              ("ISO 3888-2", _verdict))),
    Standard("iso7401_step", "ISO 7401 step steer", "iso7401",
             lambda c, sc, veh, amp, a_deg: kpi.iso7401(c, sc),
             (("response time (s)", lambda i: num(i["yaw_rate_response_time_s"], "{:.3f}")),
              ("overshoot (%)", lambda i: num(100 * i["yaw_rate_overshoot"], "{:.1f}")))),
)}


def standard(name: str) -> Standard:
    try:
        return STANDARDS[name]
    except KeyError:
        raise ValueError(f"unknown standard '{name}'; known: {', '.join(STANDARDS)}") from None


def marks(sc, amplitude_rad: float) -> tuple[tuple[str, float], ...]:
    """The scenario's standard's timing points (label, time in s) for figures; none where it defines none."""
    s = standard(sc.standard)
    return s.marks(sc, amplitude_rad) if s.marks else ()


def metrics(c: dict, sc, veh, amplitude_rad: float, a_deg: float | None) -> dict:
    """The scenario's standard's metrics under its key; None and the reason when the run cannot give them
    (cut short by a fault or a short duration), so the general KPIs still stand."""
    s = standard(sc.standard)
    if s.measure is None:
        return {}
    try:
        return {s.key: s.measure(c, sc, veh, amplitude_rad, a_deg)}
    except (ValueError, IndexError) as error:
        return {s.key: None, f"{s.key}_error": str(error)}


def fail_all(rep: dict, reason: str) -> None:
    """Every verdict of the report's standard fails, with the reason (a rollover, say): also one the run could
    not measure."""
    for s in STANDARDS.values():
        if s.key in rep and s.cells:
            rep[s.key] = {**(rep[s.key] or {}), "pass": False, "fail_reason": reason}


def verdict(rep: dict) -> bool | None:
    """The report's standard's verdict: True, False, or None (no verdict: not measured, or not evaluated)."""
    for s in STANDARDS.values():
        if s.key in rep and isinstance(rep[s.key], dict) and "pass" in rep[s.key]:
            return rep[s.key]["pass"]
    return None


def cells(rep: dict) -> list[tuple[str, str]]:
    """(header, cell) of the report's standard; "n/a" where the run could not measure it."""
    for s in STANDARDS.values():
        if s.key is not None and s.key in rep and s.cells:
            m = rep[s.key]
            return [(head, _cell(cell, m)) for head, cell in s.cells]
    return []


def _cell(cell, m: dict | None) -> str:
    try:
        return "n/a" if m is None else cell(m)
    except KeyError:                   # a run cut short keeps only its verdict and the reason
        return "n/a"

