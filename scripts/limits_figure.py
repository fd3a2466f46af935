"""docs/limits-accel.png: what an acceleration limit does to BAORNN's tracking on the circle.

    .venv/bin/python scripts/limits_figure.py [--out docs/limits-accel.png] [--duration 30]

Runs the default circle (seed 0, the first ``--duration`` seconds) without velocity limits,
with them (the default), and with them and ``--accel-limit`` A for A in :data:`ACCELS`,
then draws the tracking error and the largest joint speed over its URDF limit against time
(first 8 s) and prints each run's numbers (the table in docs/limits.md).
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np

from baornn_cli.analysis.metrics import report_table
from baornn_cli.analysis.motion import velocity_limits
from baornn_cli.analysis.plots.velocity import joint_speeds, peak_envelope
from baornn_cli.inputs.config import load_run_config
from baornn_cli.runlog.reader import read_run
from baornn_cli.sim.loop import prepare
from baornn_cli.sim.runner import record_run

ROOT = Path(__file__).resolve().parents[1]
ACCELS = (200.0, 50.0, 20.0)
"""The acceleration limits compared [rad/s²]."""
SHOWN_S = 8.0


def runs(duration: float) -> dict[str, dict[str, object]]:
    """Run name -> run-file keys."""
    base = {"traj": "circle", "lambda": 0.005, "seed": 0, "duration": duration}
    out: dict[str, dict[str, object]] = {
        "no limits": {**base, "velocity_limits": False},
        "velocity limits": base,
    }
    for a in ACCELS:
        out[f"+ A = {a:g} rad/s²"] = {**base, "accel_limits": a}
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "limits-accel.png")
    ap.add_argument("--duration", type=float, default=30.0)
    args = ap.parse_args()
    from matplotlib.figure import Figure

    with tempfile.TemporaryDirectory() as tmp:
        logs = {}
        for k, (name, values) in enumerate(runs(args.duration).items()):
            path = Path(tmp) / f"run{k}.mcap"
            record_run(prepare(load_run_config(None, values)), path, command_line=["limits"])
            logs[name] = read_run(path)
    fig = Figure(figsize=(7.16, 4.2), dpi=150, layout="constrained")
    err_ax, speed_ax = fig.add_subplot(2, 1, 1), fig.add_subplot(2, 1, 2, sharex=None)
    for name, log in logs.items():
        t = log.steps["t"].to_numpy()
        keep = t <= SHOWN_S
        err_ax.semilogy(t[keep], np.maximum(log.steps["error"].to_numpy()[keep], 1e-7) * 1e3,
                        lw=0.6, label=name)  # fmt: skip
        ts, speed = joint_speeds(log)
        limit = velocity_limits(log.meta)
        assert limit is not None
        te, worst = peak_envelope(ts[ts <= SHOWN_S], (speed / limit)[ts <= SHOWN_S], bins=300)
        speed_ax.plot(te, worst.max(axis=1), lw=0.9, label=name)
    err_ax.set(ylabel="tracking error [mm]", xlim=(0, SHOWN_S))
    err_ax.axhline(3.0, color="0.5", ls=":", lw=0.8)
    speed_ax.axhline(1.0, color="0.3", ls="--", lw=1.0, label="velocity limit")
    speed_ax.set(
        xlabel="t [s]", ylabel="max joint |q̇| [× limit]", xlim=(0, SHOWN_S), ylim=(0, None)
    )
    for ax in (err_ax, speed_ax):
        ax.grid(True, alpha=0.3)
    err_ax.legend(fontsize=7, ncols=3, loc="upper right")
    fig.suptitle("Default circle, seed 0: joint velocity and acceleration limits", fontsize=9)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out)
    table = report_table(list(logs.values()), list(logs))
    print("| run | converged at [s] | RMS after [mm] | min distance [mm] | peak speed / limit "
          "| peak accel. 1 step / 10 ms [rad/s²] | accepted |")  # fmt: skip
    print("|---|---|---|---|---|---|---|")
    for r in table.iter_rows(named=True):
        print(
            f"| {r['run']} | {r['t_converge_s']:.2f} | {r['settled_error_rms_m'] * 1e3:.3f} | "
            f"{r['min_distance_m'] * 1e3:.1f} | {r['qdot_max_ratio']:.2f} | "
            f"{r['qddot_max_rad_s2']:.0f} / {r['qddot_10ms_max_rad_s2']:.0f} | "
            f"{100 * r['accepted_fraction']:.0f} % |"
        )
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
