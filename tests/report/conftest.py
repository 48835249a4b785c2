"""Fixture run folders for the report tests, made from real files.

``make_run_folder`` writes what the bipedlab commands write: metrics and
experiment JSON, a parameter JSON, a time-series JSON, matplotlib PNGs, a
CSV and a Markdown table, an H.264 mp4 (imageio-ffmpeg), an npz and an
SQLite sweep.
"""

from __future__ import annotations

import json
import sqlite3
from pathlib import Path

import numpy as np
import pytest


def _png(path: Path, title: str, phase: float) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = np.linspace(0.0, 2.0, 200)
    fig, ax = plt.subplots(figsize=(5, 3), dpi=80)
    ax.plot(t, np.sin(2 * np.pi * t + phase), label="knee")
    ax.plot(t, 0.5 * np.cos(2 * np.pi * t + phase), label="hip")
    ax.set(title=title, xlabel="t [s]", ylabel="torque [N m]")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def _mp4(path: Path, frames: int = 12) -> None:
    import imageio.v2 as imageio

    with imageio.get_writer(path, fps=10, codec="libx264", macro_block_size=16, ffmpeg_log_level="error") as writer:
        for i in range(frames):
            img = np.zeros((64, 96, 3), dtype=np.uint8)
            img[:, :, 2] = 120
            img[20:44, 4 + 6 * i : 20 + 6 * i, :] = (240, 200, 40)
            writer.append_data(img)


def _sqlite(path: Path) -> None:
    con = sqlite3.connect(path)
    con.execute("CREATE TABLE results (id INTEGER, mass_kg REAL, speed_m_s REAL, motor TEXT, drive_mass_kg REAL, feasible INTEGER)")
    rows, i = [], 0
    for mass in (1.0, 1.5, 2.0):
        for speed in (0.1, 0.2, 0.3, 0.4):
            for motor, scale in (("RE-max 17", 1.0), ("RE 25", 1.6)):
                i += 1
                feasible = int(mass * speed * scale < 0.7)
                rows.append((i, mass, speed, motor, 0.02 * scale * (1 + mass * speed), feasible))
    con.executemany("INSERT INTO results VALUES (?, ?, ?, ?, ?, ?)", rows)
    con.execute("CREATE TABLE meta (key TEXT, value TEXT)")
    con.execute("INSERT INTO meta VALUES ('robot', 'theta')")
    con.commit()
    con.close()


def make_run_folder(path: Path, *, video: bool = True, experiment: bool = True, sweep: bool = True) -> Path:
    """Write a complete fixture run folder at ``path`` and return it."""
    path.mkdir(parents=True, exist_ok=True)
    metrics = {"experiment": "ch3-drive-sizing", "robot": "theta", "peak_torque_nm": 1.234567, "switch_time_s": 0.0421,
               "mean_speed_m_s": 0.2, "feasible": True, "n_steps": 12, "selected_motor": "RE-max 17"}
    (path / "metrics.json").write_text(json.dumps(metrics))
    if experiment:
        (path / "experiment.json").write_text(json.dumps({
            "experiment": "ch3-drive-sizing", "summary": "Size the knee drive for a 0.2 m/s gait (thesis fig. 3.7).",
            "config": {"speed_m_s": 0.2, "robot": "theta", "seed": 0},
            "comparison": [
                {"quantity": "peak knee torque [N m]", "thesis": 1.2, "measured": 1.23, "agrees": True},
                {"quantity": "switch time [ms]", "thesis": 30, "measured": 42.1, "agrees": False},
                {"quantity": "selected motor", "thesis": "RE-max 17", "measured": "RE-max 17", "agrees": None},
            ],
            "notes": "The switch is slower than in the thesis: the clutch model has more backlash.",
            "files": ["torque.png"],
        }))
    (path / "params.json").write_text(json.dumps({"robot": "theta", "gait": {"period_s": 0.8, "step_length_m": 0.06}}))
    t = np.linspace(0.0, 1.0, 50)
    (path / "trajectory.json").write_text(json.dumps({"t": t.tolist(), "com_x_m": (0.2 * t).tolist(), "dt_s": 0.02}))
    _png(path / "torque.png", "joint torques", 0.0)
    _png(path / "speed.png", "joint speeds", 1.0)
    (path / "requirements.csv").write_text("joint,peak_torque_nm,peak_speed_rad_s\nknee,1.23,6.1\nhip,0.8,4.2\n")
    (path / "selection.md").write_text("# Drive ranking\n\n| rank | motor | mass [kg] |\n| --- | --- | ---: |\n| 1 | RE-max 17 | 0.026 |\n| 2 | RE 25 | 0.130 |\n")
    n = 300
    ts = np.linspace(0.0, 3.0, n)
    q = np.stack([np.sin(ts * (k + 1)) for k in range(6)], axis=1)
    np.savez(path / "gait.npz", t=ts, q=q, tau=np.cos(q), q_names=np.array([f"joint{k}" for k in range(6)]), energy_j=np.float64(3.5))
    if video:
        _mp4(path / "walk.mp4")
    if sweep:
        _sqlite(path / "sweep.sqlite")
    return path


@pytest.fixture(scope="session")
def full_run(tmp_path_factory) -> Path:
    """A complete run folder (all parts); do not modify it in tests."""
    return make_run_folder(tmp_path_factory.mktemp("full") / "run")


@pytest.fixture
def make_run():
    """The fixture-folder factory: ``make_run(path, video=..., experiment=..., sweep=...)``."""
    return make_run_folder
