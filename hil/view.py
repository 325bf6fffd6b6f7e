"""`python -m hil view [DIR] [--web] [--live]`: the viewer bundled with rerun, on this machine only.

With DIR: every .rrd under it (a run's plant, ECU and harness shares merge into one recording; a compare
directory opens every mode) and any .rbl; if none carries the blueprint, the default one is added, and for one run
a blueprint fitted to its data. A directory of several runs (compare, FMVSS 126) also gets a recording in which every
run's curves overlay in the paper-figure plots (hil.overlay), made from the runs' CSV files. Without DIR:
a viewer that waits for runs started with `--live`, on port 9876 or the one `--live HOST:PORT` gives. `--web`
serves the web viewer instead of opening a window (HTTP on `--web-viewer-port`, default 9090, the data over gRPC
on `--port`, default 9876: distinct ports let several viewers run at once) and opens it in the default browser
unless `--no-open`. Every server binds 127.0.0.1. The blueprint and overlays it makes go to a temporary directory
that goes with the viewer (when it exits, or the command is stopped by SIGTERM); with `--dry-run` they stay for the
printed command, and it says where.
"""
from __future__ import annotations

import os
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

from rrlog.privacy import rerun_env
from rrlog.target import DEFAULT_LIVE, loopback_address

BIND = "127.0.0.1"
MAX_OVERLAYS = 40                   # overlay recordings opened at once (a campaign's cases: one each)


def recording_files(run_dir: Path, required: bool = True) -> list[Path]:
    rrds = sorted(run_dir.rglob("*.rrd"))
    if not rrds and required:
        raise ValueError(f"no .rrd files under {run_dir}")
    return rrds + sorted(run_dir.rglob("*.rbl")) if rrds else []


def overlays(run_dir: Path, scratch: Path) -> list[Path]:
    """The overlay recordings of the runs under run_dir (none for a single run), into `scratch`."""
    from .overlay import groups, write
    found = {} if (run_dir / "truth.csv").is_file() else groups(run_dir)
    if len(found) > MAX_OVERLAYS:
        first = next(iter(found))
        raise ValueError(f"{len(found)} groups of runs under {run_dir}: more than {MAX_OVERLAYS} recordings to open;"
                         f" open one directory of them, e.g. {first}")
    return write(run_dir, scratch, found) if found else []


def with_blueprint(files: list[Path], scratch: Path, run_dir: Path | None = None) -> list[Path]:
    """The files, and a blueprint (written into `scratch`): for one run's directory one fitted to its data (it
    replaces the default one hil.rrd carries), else the default one unless a file carries it."""
    from .blueprint import save
    fitted = run_dir is not None and (run_dir / "truth.csv").is_file()
    if not fitted and any(f.name == "hil.rrd" or f.suffix == ".rbl" for f in files):
        return files
    return files + [save(scratch / "blueprint.rbl", run_dir if fitted else None)]


def _web(port: int | None, web_port: int | None, open_browser: bool) -> list[str]:
    # rerun's --serve-web is --web-viewer without opening a browser
    cmd = ["--web-viewer" if open_browser else "--serve-web"]
    if port is not None:
        cmd += ["--port", str(port)]
    if web_port is not None:
        cmd += ["--web-viewer-port", str(web_port)]
    return cmd


def command(run_dir: Path | None, scratch: Path, web: bool = False, live: str = DEFAULT_LIVE,
            port: int | None = None, web_port: int | None = None, open_browser: bool = True) -> list[str]:
    """rerun's command line; `port` (gRPC) and `web_port` (HTTP) only with `web`, and only for a directory; the
    files it makes (blueprint, overlays) go to the directory `scratch`."""
    cmd = [sys.executable, "-m", "rerun_cli", "--bind", BIND]
    if run_dir is None:
        host, _, live_port = loopback_address(live).rpartition(":")
        return cmd + (["--web-viewer"] if web else []) + ["--port", live_port]
    if web:
        cmd += _web(port, web_port, open_browser)
    overlaid = overlays(run_dir, scratch)
    files = recording_files(run_dir, required=not overlaid)
    return cmd + [str(f) for f in overlaid + (with_blueprint(files, scratch, run_dir) if files else [])]


def view(run_dir: str | None, web: bool, live: str | None, dry_run: bool, port: int | None = None,
         web_port: int | None = None, open_browser: bool = True) -> int:
    # SIGTERM (how a served viewer is stopped) ends the viewer and removes the directory, as Ctrl-C does; one that
    # comes while the directory is being removed is ignored, so the removal completes
    previous = signal.signal(signal.SIGTERM, _terminated)
    scratch = Path(tempfile.mkdtemp(prefix="chassis-hil-view-"))
    keep = False
    try:
        cmd = command(None if run_dir is None else Path(run_dir), scratch, web, live or DEFAULT_LIVE, port, web_port,
                      open_browser)
        if dry_run:
            print(shlex.join(cmd))
            keep = any(scratch.iterdir())           # the printed command opens them
            if keep:
                print(f"(the files it opens from {scratch} stay there for it: remove them when done)",
                      file=sys.stderr)
            return 0
        if not web and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")) and \
                sys.platform == "linux":
            print("no display here: try --web (serves the viewer on 127.0.0.1)", file=sys.stderr)
        return subprocess.call(cmd, env=rerun_env())      # rerun's usage analytics off unless opted in
    finally:
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        if not keep:
            shutil.rmtree(scratch, ignore_errors=True)
        signal.signal(signal.SIGTERM, previous)


def _terminated(signum, frame):
    raise SystemExit(128 + signum)
