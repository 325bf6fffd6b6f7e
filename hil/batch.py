"""The batch commands' runs (compare, the FMVSS 126 procedure, the ISO 3888-2 speed search) on the campaign's
engine: every core by default, a progress line or bar, and a run that fails stops the batch with its error."""
from __future__ import annotations

from pathlib import Path

from .campaign.engine import default_workers, make_engine
from .campaign.progress import Progress
from .campaign.task import warm
from .runner import Setup, run_one


def run_setup(task: dict) -> dict:
    """{'setup', 'out', 'a_deg', 'log', 'keep'} -> {'report'[, 'truth', 'ecu']} or {'error'}; never raises."""
    try:
        r = run_one(task["setup"], task.get("out"), task.get("a_deg"), task.get("log"))
    except Exception as error:
        return {"error": f"{type(error).__name__}: {error}"}
    out = {"report": r.report}
    if task.get("keep"):
        out.update(truth=r.truth, ecu=r.ecu)
    return out


def crashed(task: dict, why: str) -> dict:
    return {"error": f"worker died: {why}"}


def run_batch(setups: list[Setup], outs: list[Path | None] | None = None, a_deg: float | None = None, log=None,
              keep: bool = False, workers: int | None = None, what: str = "runs") -> list[dict]:
    """Each setup's result, in order; the first error raises (ValueError, naming the run)."""
    outs = outs or [None] * len(setups)
    tasks = [{"setup": s, "out": o, "a_deg": a_deg, "log": log, "keep": keep} for s, o in zip(setups, outs)]
    engine = make_engine("local", max(1, min(workers or default_workers(), len(tasks))), initializer=warm)
    results: list[dict | None] = [None] * len(tasks)
    progress = Progress(len(tasks), what)
    try:
        for i, res in engine.run(run_setup, tasks, crashed):
            if "error" in res:
                s = setups[i]
                raise ValueError(f"{s.scenario.name} on {s.vehicle.name}, mode {s.mode}: {res['error']}")
            results[i] = res
            progress.update()
    finally:
        progress.close()
        engine.close()
    return results
