"""The paper's three figures as static PNGs with every mode overlaid, for compare.md:

    fig8_steering_speed.png   handwheel angle and speed
    fig9_yaw_sideslip.png     yaw rate against the desired yaw rate, and sideslip
    fig10_control_roll.png    control signals (AFS angle, largest brake-pressure request) and roll angle
"""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from common.units import DISPLAY  # noqa: E402

DEG, KMH, BAR = DISPLAY["rad"][0], DISPLAY["m/s"][0], DISPLAY["Pa"][0]      # SI to display units
FIGURES = ("fig8_steering_speed.png", "fig9_yaw_sideslip.png", "fig10_control_roll.png")


def _ecu(rows: list[dict], key: str) -> tuple[np.ndarray, np.ndarray]:
    return np.array([r["time_s"] for r in rows]), np.array([r[key] for r in rows], dtype=float)


def _max_pressure(rows: list[dict]) -> tuple[np.ndarray, np.ndarray]:
    keys = [k for k in rows[0] if k.startswith("pressure_cmd_")] if rows else []
    return np.array([r["time_s"] for r in rows]), np.array([max(r[k] for k in keys) for r in rows])


def _figure(n: int, title: str):
    fig, axes = plt.subplots(n, 1, sharex=True, figsize=(8, 2.6 * n), constrained_layout=True)
    fig.suptitle(title)
    return fig, axes


def _finish(fig, axes, path: Path) -> None:
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    axes[-1].set_xlabel("time (s)")
    fig.savefig(path, dpi=110)
    plt.close(fig)


def steering_speed(runs: list, title: str, path: Path) -> None:
    fig, (a, b) = _figure(2, f"{title}: steering angle and speed")
    for mode, cols, _ in runs:
        t = cols["time_s"]
        a.plot(t, cols["handwheel_rad"] * DEG, label=mode)
        b.plot(t, cols["speed_mps"] * KMH, label=mode)
    a.set_ylabel("handwheel (deg)")
    b.set_ylabel("speed (km/h)")
    _finish(fig, (a, b), path)


def yaw_sideslip(runs: list, title: str, path: Path) -> None:
    fig, (a, b) = _figure(2, f"{title}: yaw rate and sideslip")
    for mode, cols, rows in runs:
        line, = a.plot(cols["time_s"], cols["yaw_rate_radps"] * DEG, label=mode)
        if rows:
            a.plot(*_scaled(_ecu(rows, "ref_yaw_rate_radps"), DEG), "--", color=line.get_color(), lw=0.8,
                   label=f"{mode}, desired")
        b.plot(cols["time_s"], cols["sideslip_rad"] * DEG, label=mode)
    a.set_ylabel("yaw rate (deg/s)")
    b.set_ylabel("sideslip (deg)")
    _finish(fig, (a, b), path)


def control_roll(runs: list, title: str, path: Path) -> None:
    fig, (a, b, c) = _figure(3, f"{title}: control signals and roll angle")
    for mode, cols, rows in runs:
        if rows:
            a.plot(*_scaled(_ecu(rows, "afs_cmd_rad"), DEG), label=mode)
            b.plot(*_scaled(_max_pressure(rows), BAR), label=mode)
        c.plot(cols["time_s"], cols["roll_rad"] * DEG, label=mode)
    a.set_ylabel("AFS angle (deg)")
    b.set_ylabel("largest pressure request (bar)")
    c.set_ylabel("roll (deg)")
    _finish(fig, (a, b, c), path)


def _scaled(tv: tuple[np.ndarray, np.ndarray], k: float) -> tuple[np.ndarray, np.ndarray]:
    return tv[0], tv[1] * k


def write(runs: list[tuple[str, dict, list[dict]]], title: str, out: Path) -> list[Path]:
    """runs: (mode, truth columns, ECU rows) per mode. Returns the PNGs written into out."""
    paths = [out / name for name in FIGURES]
    for draw, path in zip((steering_speed, yaw_sideslip, control_roll), paths):
        draw(runs, title, path)
    return paths
