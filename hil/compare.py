"""Run a scenario in several modes and tabulate the KPIs (compare.md, compare.json)."""
from __future__ import annotations

import json
from pathlib import Path

from . import figures
from .recording import FILES
from .runner import Setup, run_one

COLUMNS = [("yaw_rate_rms_error_dps", "yaw-rate RMS err (deg/s)", "{:.2f}"),
           ("yaw_rate_max_error_dps", "max err (deg/s)", "{:.1f}"),
           ("peak_sideslip_deg", "peak sideslip (deg)", "{:.2f}"),
           ("speed_loss_kmh", "speed loss (km/h)", "{:.1f}"),
           ("peak_afs_deg", "peak AFS (deg)", "{:.2f}"),
           ("rms_afs_deg", "RMS AFS (deg)", "{:.2f}"),
           ("peak_esp_request_bar", "peak ESP p (bar)", "{:.0f}"),
           ("brake_energy_kj", "brake energy (kJ)", "{:.1f}")]


STANDARD_CELLS = {
    "fmvss126": [("ratio COS+1.00", lambda f: f"{f['yaw_ratio_cos_1_00']:.2f}"),
                 ("ratio COS+1.75", lambda f: f"{f['yaw_ratio_cos_1_75']:.2f}"),
                 ("lat. disp. (m)", lambda f: f"{f['lateral_displacement_m']:.2f}"),
                 ("FMVSS 126", lambda f: "pass" if f["pass"] else "FAIL")],
    "iso3888_2": [("cones hit", lambda i: str(i["cones_hit"])),
                  ("path dev. RMS (m)", lambda i: f"{i['path_deviation_rms_m']:.2f}"),
                  ("ISO 3888-2", lambda i: "pass" if i["pass"] else "FAIL")],
    "iso7401": [("response time (s)", lambda i: f"{i['yaw_rate_response_time_s']:.3f}"),
                ("overshoot (%)", lambda i: f"{100 * i['yaw_rate_overshoot']:.1f}")],
}


def standard_cells(rep: dict) -> list[tuple[str, str]]:
    """(header, cell) of the scenario's standard; "n/a" where the run could not measure it."""
    for key, cells in STANDARD_CELLS.items():
        if key in rep:
            m = rep[key]
            return [(head, "n/a" if m is None else cell(m)) for head, cell in cells]
    return []


def kpi_cell(value, fmt: str) -> str:
    return "n/a" if value is None else fmt.format(value)


def markdown(reports: list[dict], title: str) -> str:
    extra = [h for h, _ in standard_cells(reports[0])] if reports else []
    head = ["mode"] + [c[1] for c in COLUMNS] + extra
    lines = [f"### {title}", "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in reports:
        cells = [r["mode"]] + [kpi_cell(r["kpi"][k], fmt) for k, _, fmt in COLUMNS] + [v for _, v in standard_cells(r)]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def figure_links(paths: list[Path], out: Path, logged: bool) -> str:
    lines = ["", *(f"![{p.stem}]({p.relative_to(out).as_posix()})" for p in paths), ""]
    if logged:
        lines += [f"Recordings: `python -m hil view {out}` (every mode), or `python -m hil view {out}/MODE`.", ""]
    return "\n".join(lines)


def compare(setups: list[Setup], out: Path, a_deg: float | None = None, log=FILES) -> list[dict]:
    """`log` (recording.Logging, None for none) records each mode's run into its directory or a live viewer."""
    out.mkdir(parents=True, exist_ok=True)
    results = [run_one(s, out / s.mode, a_deg, log) for s in setups]
    reports = [r.report for r in results]
    s0 = setups[0]
    title = f"{s0.scenario.name} on {s0.vehicle.name}"
    pngs = figures.write([(s.mode, r.truth, r.ecu) for s, r in zip(setups, results)], title, out)
    logged = log is not None and not log.live
    (out / "compare.md").write_text(markdown(reports, title) + figure_links(pngs, out, logged))
    (out / "compare.json").write_text(json.dumps(reports, indent=2) + "\n")
    return reports
