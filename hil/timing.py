"""timing.json: cycle lateness and compute time of both processes, end-to-end latency, per-message periods and
losses, bus load, and the baselines measured in the same run (a bare ping-pong round trip on the same transport,
a bare absolute-deadline loop at each period) with each figure's ratio to its baseline.
"""
from __future__ import annotations

import numpy as np

from dbc.busload import dbc_bitrate, dbc_bus_load, observed_bus_load
from dbc.codec import load_database

from .baselines import name as baselines_name
from .fmt import num

FIGURES = ("p50_s", "p99_s", "max_s")


def per_message(observer) -> dict:
    db = load_database()
    health = observer.parser.health()
    out = {}
    for m in db.messages:
        t = np.asarray(observer.arrivals.get(m.frame_id, []))
        cycle = m.cycle_time / 1000.0
        entry = {"cycle_time_s": cycle, "frames": int(t.size), "mean_period_s": None, "p99_deviation_s": None,
                 "frames_lost": health.get(f"{m.name}.frames_lost", 0)}
        if t.size > 1:
            periods = np.diff(t)
            entry["mean_period_s"] = float(periods.mean())
            entry["p99_deviation_s"] = float(np.percentile(np.abs(periods - cycle), 99))
        out[m.name] = entry
    return out


def bus_load(observer, lockstep: bool) -> dict:
    """Worst case from the DBC, and from the frames seen; a lock-step run's frames count over the plant time they
    covered, since it runs faster than real time (what the traffic would load a real bus with)."""
    db = load_database()
    bitrate = dbc_bitrate(db)
    span = observer.sim_duration_s if lockstep else observer.duration_s
    observed = observed_bus_load(observer.frames, span, bitrate)
    return {"bitrate": bitrate, "dbc_worst_case": dbc_bus_load(db, bitrate)["total"],
            "observed": observed["load"], "observed_frames": observed["frames"],
            "observed_over": "plant time" if lockstep else "wall time", "observed_duration_s": span}


def ratios(figure: dict | None, baseline: dict | None) -> dict | None:
    if not figure or not baseline or not figure.get("count", 1):
        return None
    return {k: (figure[k] / baseline[k] if figure.get(k) is not None and baseline.get(k) else None)
            for k in FIGURES}


def build(plant: dict | None, ecu: dict | None, observer, baselines: dict, lockstep: bool) -> dict:
    """Figures from the processes' status files and the observer; None where a process left none."""
    pt = (plant or {}).get("timing", {})
    et = (ecu or {}).get("timing", {})
    ecu_period = et.get("period_s", 0.01)
    figures = {
        "ecu_lateness": (et.get("lateness_s"), baselines_name(ecu_period)),
        "ecu_compute": (et.get("compute_s"), None),
        "plant_step_lateness": (pt.get("lateness_s"), baselines_name(pt.get("period_s", 0.001))),
        "plant_sensor_step": (pt.get("sensor_step_s"), None),
        "plant_lockstep_wait": (pt.get("wait_s"), "pingpong"),
        "end_to_end": ((plant or {}).get("end_to_end_s"), "pingpong"),
    }
    out = {"figures": {}, "counters": {
        "ecu": {**{k: et.get(k) for k in ("policy", "cycles", "overruns", "skipped")},
                **{k: (ecu or {}).get(k) for k in ("core_steps", "held_cycles", "catch_up_cycles")}},
        "plant": {k: pt.get(k) for k in ("policy", "cycles", "overruns", "slips", "slipped_s",
                                          "missed_periods")},
        "plant_lag_s": (plant or {}).get("lag_s"), "unanswered_sensor_frames": (plant or {}).get("unanswered")}}
    for name, (fig, base) in figures.items():
        if fig is None:
            continue
        out["figures"][name] = {**fig, "baseline": base, "ratio": ratios(fig, baselines.get(base))}
    out["messages"] = per_message(observer)
    out["bus_load"] = bus_load(observer, lockstep)
    out["baselines"] = baselines
    return out


def _ms(v) -> str:
    return num(None if v is None else v * 1e3, "{:.3f}")


def _x(v) -> str:
    return num(v, "{:.2f}x", none="")


def table(timing: dict) -> str:
    rows = [("figure (ms)", "p50", "p99", "max", "count", "baseline", "base p50", "base p99", "ratio p50",
             "ratio p99")]
    for name, f in timing["figures"].items():
        base = timing["baselines"].get(f["baseline"]) if f["baseline"] else None
        r = f["ratio"] or {}
        rows.append((name, _ms(f["p50_s"]), _ms(f["p99_s"]), _ms(f["max_s"]), str(f["count"]),
                     f["baseline"] or "", _ms(base and base["p50_s"]), _ms(base and base["p99_s"]),
                     _x(r.get("p50_s")), _x(r.get("p99_s"))))
    lines = _grid(rows)
    c = timing["counters"]
    e, p = c["ecu"], c["plant"]
    if p.get("policy") == "lockstep":
        lines.append(f"lock-step: {p.get('cycles')} periods, {p.get('missed_periods')} without the ECU's answer"
                     f" in time")
    else:
        lines.append(f"ECU ({e.get('policy')}): {e.get('overruns')} overruns, {e.get('skipped')} deadlines"
                     f" skipped, {e.get('held_cycles')} cycles without a new sample, {e.get('catch_up_cycles')}"
                     f" with several; plant ({p.get('policy')}): {p.get('overruns')} overruns, {p.get('slips')}"
                     f" slips ({_ms(p.get('slipped_s'))} ms), {_ms(c['plant_lag_s'])} ms behind at the end")
    lines.append("")
    msg = [("message", "cycle", "frames", "mean period", "p99 |dev|", "lost")]
    for name, m in timing["messages"].items():
        msg.append((name, _ms(m["cycle_time_s"]), str(m["frames"]), _ms(m["mean_period_s"]),
                    _ms(m["p99_deviation_s"]), str(m["frames_lost"])))
    lines += _grid(msg)
    b = timing["bus_load"]
    lines.append(f"bus load at {b['bitrate'] // 1000} kbit/s: DBC worst case {b['dbc_worst_case'] * 100:.2f} %,"
                 f" observed {b['observed'] * 100:.2f} % ({b['observed_frames']} frames over"
                 f" {b['observed_duration_s']:.2f} s of {b['observed_over']})")
    return "\n".join(lines)


def _grid(rows: list[tuple]) -> list[str]:
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return lines
