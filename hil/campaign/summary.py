"""What a campaign found: summary.json and summary.md, figures, and junit.xml.

- Per manoeuvre family and road friction: for yaw-rate RMS error, peak sideslip and speed loss, each mode's mean
  and which mode has the lowest; the spins and rollovers per mode.
- Win rates: for each KPI, the share of cases in which one mode's value is below another's (cases where both ran).
- The worst cases per mode (largest peak sideslip and yaw-rate error), each with the command that reproduces it.
- Against no control: per mode, the cases in which it spun or rolled over where `none` did not, its peak sideslip
  exceeded none's by more than 1 deg, or its yaw-rate RMS error exceeded 1.1x none's (a controller must never make
  the car worse than no control); and each mode's worst ratio to the reference mode (parallel) per KPI.
- False sensor alarms: per mode, the runs in which the ECU found a sensor implausible though none was faulty.
- FMVSS 126 and ISO 3888-2 verdicts per vehicle and mode.
- Figures: each mode's KPI against the reference mode's (parallel), one point per case.
- junit.xml: one test case per run; a FAIL verdict, a spin or a rollover is a failure, an error an error.
"""
from __future__ import annotations

import json
import math
import shlex
from collections import defaultdict
from pathlib import Path
from xml.etree import ElementTree as ET

from typedtoml import toml_literal

from ..fmt import num
from .criteria import RMS_FACTOR, SIDESLIP_MARGIN_DEG, lost_stability, more_sideslip, more_yaw_error
from .results import finite

KPIS = (("yaw_rate_rms_error_dps", "yaw-rate RMS error (deg/s)"), ("peak_sideslip_deg", "peak sideslip (deg)"),
        ("speed_loss_kmh", "speed loss (km/h)"))
WORST = 3
BASE, REFERENCE = "none", "parallel"
VERDICTS = (("fmvss126_swd", "FMVSS 126"), ("iso3888_2", "ISO 3888-2"))


def command(row: dict, tuning: str = "default") -> str:
    """The one line that reproduces a run."""
    argv = ["python", "-m", "hil", "run", "--bus", "inproc", "--scenario", row["scenario"], "--vehicle",
            row["vehicle"], "--mode", row["mode"]]
    if tuning != "default":
        argv += ["--tuning", tuning]
    if row.get("fmvss_a_deg") is not None:
        argv += ["--fmvss-a", repr(row["fmvss_a_deg"])]
    for k, v in json.loads(row["sets"]).items():
        argv += ["--set", f"{k}={toml_literal(v)}"]
    return shlex.join(argv + ["--out", f"runs/repro/{row['id']}"])


def ok(row: dict) -> bool:
    return not row.get("error")


def group_key(row: dict) -> str:
    f, low = row.get("friction"), row.get("friction_low")
    if not finite(f):
        return row["family"]
    return f"{row['family']} @ mu {f:g}" + (f"/{low:g}" if finite(low) and low != f else "")


def by_case(rows: list[dict]) -> dict[str, dict[str, dict]]:
    out: dict[str, dict[str, dict]] = defaultdict(dict)
    for r in rows:
        out[r["case_id"]][r["mode"]] = r
    return out


def groups(rows: list[dict], modes: list[str]) -> list[dict]:
    table: dict[str, list[dict]] = defaultdict(list)
    for r in rows:
        table[group_key(r)].append(r)
    out = []
    for name, members in table.items():
        g = {"group": name, "cases": len({r["case_id"] for r in members}), "kpi": {}, "spun": {}, "rolled_over": {},
             "errors": {}}
        for m in modes:
            mine = [r for r in members if r["mode"] == m]
            g["spun"][m] = sum(bool(r.get("spun")) for r in mine)
            g["rolled_over"][m] = sum(bool(r.get("rolled_over")) for r in mine)
            g["errors"][m] = sum(not ok(r) for r in mine)
        for key, _ in KPIS:
            means = {}
            for m in modes:
                vals = [r[key] for r in members if r["mode"] == m and ok(r) and finite(r.get(key))]
                means[m] = sum(vals) / len(vals) if vals else None
            ranked = [m for m in modes if means[m] is not None]
            g["kpi"][key] = {"mean": means, "best": min(ranked, key=lambda m: means[m]) if ranked else None}
        out.append(g)
    return out


def win_rates(rows: list[dict], modes: list[str]) -> dict:
    """win[kpi][a][b]: the share of cases, of those where a and b both ran, in which a's value is below b's."""
    cases = by_case(rows)
    out = {}
    for key, _ in KPIS:
        table = {}
        for a in modes:
            table[a] = {}
            for b in modes:
                if a == b:
                    continue
                pairs = [(c[a][key], c[b][key]) for c in cases.values() if a in c and b in c and ok(c[a])
                         and ok(c[b]) and finite(c[a].get(key)) and finite(c[b].get(key))]
                table[a][b] = (sum(x < y for x, y in pairs) / len(pairs)) if pairs else None
        out[key] = table
    return out


def against_none(rows: list[dict], modes: list[str]) -> dict:
    """Per controlled mode, the case ids where it is worse than no control: spun or rolled where none did not,
    peak sideslip above none's + 1 deg, yaw-rate RMS error above 1.1x none's (hil.campaign.criteria)."""
    out = {}
    cases = by_case(rows)
    for m in modes:
        if m == BASE:
            continue
        bad = {"lost": [], "sideslip": [], "yaw_rms": []}
        for cid, c in cases.items():
            if m not in c or BASE not in c or not ok(c[m]) or not ok(c[BASE]):
                continue
            r, n = c[m], c[BASE]
            for key, test in (("lost", lost_stability), ("sideslip", more_sideslip), ("yaw_rms", more_yaw_error)):
                if test(r, n):
                    bad[key].append(r["id"])
        out[m] = bad
    return out


def false_alarms(rows: list[dict], modes: list[str]) -> dict:
    """Per mode, the runs in which the ECU found a sensor implausible though the scenario injected no sensor fault
    (hil.kpi.sensor_flags): from then on it controlled with ABS only or not at all."""
    return {m: [r["id"] for r in rows if r["mode"] == m and r.get("false_alarm") is True] for m in modes}


def worst_ratio(rows: list[dict], modes: list[str]) -> dict:
    """ratio[kpi][mode]: the largest mode / reference value over the cases (and that case's id)."""
    out = {}
    cases = by_case(rows)
    for key, _ in KPIS[:2]:
        out[key] = {}
        for m in modes:
            if m == REFERENCE:
                continue
            pairs = [(c[m][key] / c[REFERENCE][key], c[m]["id"]) for c in cases.values()
                     if m in c and REFERENCE in c and ok(c[m]) and ok(c[REFERENCE]) and finite(c[m].get(key))
                     and finite(c[REFERENCE].get(key)) and c[REFERENCE][key] > 0]
            out[key][m] = max(pairs) if pairs else None
    return out


def worst(rows: list[dict], modes: list[str], tuning: str) -> dict:
    out = {}
    for m in modes:
        mine = [r for r in rows if r["mode"] == m and ok(r)]
        out[m] = {}
        for key in ("peak_sideslip_deg", "yaw_rate_rms_error_dps"):
            top = sorted((r for r in mine if finite(r.get(key))), key=lambda r: -r[key])[:WORST]
            out[m][key] = [{"id": r["id"], "value": r[key], "family": r["family"], "vehicle": r["vehicle"],
                            "variant": r["variant"], "friction": r.get("friction"), "command": command(r, tuning)}
                           for r in top]
    return out


def verdicts(rows: list[dict], modes: list[str]) -> dict:
    out = {}
    for scenario, name in VERDICTS:
        table = {}
        for r in rows:
            if r["scenario"] != scenario:
                continue
            cell = table.setdefault(r["vehicle"], {}).setdefault(r["mode"], {"pass": 0, "fail": 0, "n/e": 0})
            v = r.get("verdict") if ok(r) else "FAIL"
            cell["pass" if v == "pass" else "fail" if v == "FAIL" else "n/e"] += 1
        if table:
            out[name] = table
    return out


def build(rows: list[dict], modes: list[str], spec, total: int, interrupted: bool) -> dict:
    return {"campaign": spec.name, "spec": str(spec.path), "runs": len(rows), "of": total,
            "complete": len(rows) == total and not interrupted, "errors": sum(not ok(r) for r in rows),
            "modes": modes, "groups": groups(rows, modes), "win_rates": win_rates(rows, modes),
            "worst": worst(rows, modes, spec.tuning), "verdicts": verdicts(rows, modes),
            "against_none": against_none(rows, modes) if BASE in modes else {},
            "false_alarms": false_alarms(rows, modes),
            "worst_ratio": worst_ratio(rows, modes) if REFERENCE in modes else {}}


def _f(v, fmt="{:.2f}") -> str:
    return num(v, fmt)


def ratio_cell(worst: tuple[float, str] | None) -> str:
    """A worst ratio and its case (None: no case had both modes)."""
    return "-" if worst is None else f"{_f(worst[0])} ({worst[1]})"


def ids_cell(ids: list[str]) -> str:
    """A count of runs and the first three of them."""
    return f"{len(ids)}" + (f" ({', '.join(ids[:3])}" + (", ..." if len(ids) > 3 else "") + ")" if ids else "")


def markdown(s: dict) -> str:
    modes = s["modes"]
    lines = [f"# Campaign `{s['campaign']}`", "",
             f"{s['runs']} of {s['of']} runs" + ("" if s["complete"] else " (incomplete)")
             + f", {s['errors']} with errors. KPIs from the plant's truth against the road's true friction.", ""]
    for key, label in KPIS:
        lines += [f"## {label}: mean per mode (best in bold)", "",
                  "| family @ friction | cases | " + " | ".join(modes) + " |",
                  "|---|---|" + "---|" * len(modes)]
        for g in s["groups"]:
            k = g["kpi"][key]
            cells = [f"**{_f(k['mean'][m])}**" if m == k["best"] else _f(k["mean"][m]) for m in modes]
            lines.append(f"| {g['group']} | {g['cases']} | " + " | ".join(cells) + " |")
        lines.append("")
    lines += ["## Spins / rollovers / errors per mode", "", "| family @ friction | " + " | ".join(modes) + " |",
              "|---|" + "---|" * len(modes)]
    for g in s["groups"]:
        lines.append(f"| {g['group']} | " + " | ".join(f"{g['spun'][m]} / {g['rolled_over'][m]} / {g['errors'][m]}"
                                                         for m in modes) + " |")
    lines.append("")
    for key, label in KPIS:
        w = s["win_rates"][key]
        lines += [f"## Win rates, {label} (row beats column: its value is lower)", "",
                  "| | " + " | ".join(modes) + " |", "|---|" + "---|" * len(modes)]
        for a in modes:
            lines.append(f"| {a} | " + " | ".join("" if a == b else _f(w[a][b] and 100 * w[a][b], "{:.0f} %")
                                                   for b in modes) + " |")
        lines.append("")
    if s.get("against_none"):
        lines += [f"## Against no control (cases where the mode is worse than `{BASE}`)", "",
                  f"| mode | spun or rolled, {BASE} did not | peak sideslip > {BASE} + {SIDESLIP_MARGIN_DEG:g} deg |"
                  f" yaw-rate RMS error > {RMS_FACTOR:g}x {BASE} |", "|---|---|---|---|"]
        for m, bad in s["against_none"].items():
            lines.append(f"| {m} | " + " | ".join(ids_cell(bad[k]) for k in ("lost", "sideslip", "yaw_rms")) + " |")
        lines.append("")
    if s.get("false_alarms"):
        lines += ["## False sensor alarms (a sensor found implausible where the scenario injected no fault)", "",
                  "| mode | runs |", "|---|---|"]
        for m, ids in s["false_alarms"].items():
            lines.append(f"| {m} | {ids_cell(ids)} |")
        lines.append("")
    if s.get("worst_ratio"):
        lines += [f"## Worst ratio to `{REFERENCE}` (the largest mode / {REFERENCE} over the cases)", "",
                  "| mode | " + " | ".join(label for _, label in KPIS[:2]) + " |", "|---|---|---|"]
        for m in s["worst_ratio"][KPIS[0][0]]:
            lines.append(f"| {m} | " + " | ".join(
                ratio_cell(s["worst_ratio"][k][m]) for k, _ in KPIS[:2]) + " |")
        lines.append("")
    for name, table in s["verdicts"].items():
        lines += [f"## {name} verdicts (pass / fail / not evaluated)", "", "| vehicle | " + " | ".join(modes) + " |",
                  "|---|" + "---|" * len(modes)]
        for veh, per in table.items():
            lines.append(f"| {veh} | " + " | ".join(
                "-" if m not in per else f"{per[m]['pass']} / {per[m]['fail']} / {per[m]['n/e']}" for m in modes)
                + " |")
        lines.append("")
    lines += ["## Worst cases per mode", ""]
    for m, per in s["worst"].items():
        for key, items in per.items():
            for it in items:
                lines.append(f"- {m}, {key} {_f(it['value'])}: {it['family']} {it['vehicle']} ({it['variant']}),"
                             f" friction {_f(it['friction'], '{:g}')}  \n  `{it['command']}`")
    return "\n".join(lines) + "\n"


def figures(rows: list[dict], modes: list[str], out: Path) -> list[Path]:
    """Each mode's KPI against the reference mode's (parallel where it ran), one point per case."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    ref = "parallel" if "parallel" in modes else modes[0]
    others = [m for m in modes if m != ref]
    cases = by_case(rows)
    paths = []
    if not others:
        return paths
    for key, label in KPIS[:2]:
        fig, axes = plt.subplots(1, len(others), figsize=(3.2 * len(others), 3.4), squeeze=False,
                                 constrained_layout=True)
        for ax, m in zip(axes[0], others):
            pts = [(c[ref][key], c[m][key]) for c in cases.values() if ref in c and m in c and ok(c[ref]) and ok(c[m])
                   and finite(c[ref].get(key)) and finite(c[m].get(key))]
            if pts:
                x, y = zip(*pts)
                ax.scatter(x, y, s=8, alpha=0.6)
                top = max(max(x), max(y)) * 1.05 or 1.0
                ax.plot([0, top], [0, top], color="0.5", lw=0.8)
                ax.set_xlim(0, top)
                ax.set_ylim(0, top)
            ax.set_title(m)
            ax.set_xlabel(f"{ref}")
            ax.set_ylabel(m)
            ax.grid(alpha=0.3)
        fig.suptitle(f"{label}: each mode against {ref}, one point per case (below the line: better)")
        path = out / f"fig_{key}_vs_{ref}.png"
        fig.savefig(path, dpi=100)
        plt.close(fig)
        paths.append(path)
    return paths


def junit(rows: list[dict], spec, path: Path, timing: dict[str, float]) -> None:
    suites = ET.Element("testsuites", name=f"campaign {spec.name}")
    by_family: dict[str, list[dict]] = defaultdict(list)
    for r in rows:
        by_family[r["family"]].append(r)
    for family, members in by_family.items():
        suite = ET.SubElement(suites, "testsuite", name=family, tests=str(len(members)))
        failures = errors = 0
        for r in members:
            settings = ", ".join(f"{k}={v}" for k, v in json.loads(r["sets"]).items())
            case = ET.SubElement(suite, "testcase", classname=f"{spec.name}.{family}.{r['mode']}",
                                 name=f"{r['scenario']} {r['vehicle']} {r['variant']} [{r['mode']}] {settings}",
                                 time=f"{timing.get(r['id'], 0.0):.3f}")
            if not ok(r):
                errors += 1
                ET.SubElement(case, "error", message=r["error"]).text = command(r, spec.tuning)
                continue
            why = [w for w, bad in (("verdict FAIL", r.get("verdict") == "FAIL"), ("spun", r.get("spun")),
                                    ("rolled over", r.get("rolled_over"))) if bad]
            if why:
                failures += 1
                ET.SubElement(case, "failure", message=", ".join(why)).text = command(r, spec.tuning)
        suite.set("failures", str(failures))
        suite.set("errors", str(errors))
    ET.ElementTree(suites).write(path, encoding="unicode", xml_declaration=True)


def write(out: Path, rows: list[dict], timing: list[dict], spec, total: int, interrupted: bool) -> dict:
    modes = [m for m in _mode_order(spec) if any(r["mode"] == m for r in rows)]
    s = build(rows, modes, spec, total, interrupted)
    (out / "summary.json").write_text(json.dumps(_clean(s), indent=2, allow_nan=False) + "\n")
    pngs = figures(rows, modes, out)
    md = markdown(s) + "".join(f"\n![{p.stem}]({p.name})\n" for p in pngs)
    (out / "summary.md").write_text(md)
    junit(rows, spec, out / "junit.xml", {t["id"]: t["wall_s"] for t in timing})
    return s


def _mode_order(spec) -> list[str]:
    seen: dict[str, None] = {}
    for m in spec.modes:
        seen.setdefault(m, None)
    for f in spec.families:
        for m in f.modes:
            seen.setdefault(m, None)
    return list(seen)


def _clean(v):
    """NaN and infinities as null: summary.json is strict JSON."""
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, dict):
        return {k: _clean(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_clean(x) for x in v]
    return v
