"""Control-loop benchmark (issue 7): BAORNN step time on the default iiwa14 scene and the circle.

    .venv/bin/python scripts/bench.py [--steps N] [--repeats R] [--json]

Variants, run interleaved (one of each per repeat, same process), each over the first N
control steps of ``baornn run --traj circle --lambda 0.005`` (default 50,001: the whole
50 s path; about 3 s of convergence, where nearly every step is accepted and so logs a new
state, then steady tracking, where about a quarter is):

- ``optimised`` / ``optimised+rec``: :func:`simulate` with a :class:`NullSink` / with the
  default recorder (a real :class:`Recorder` writing a temporary MCAP, as ``baornn run``).
- ``plain+rec``: the same algorithm with ``optimised=False`` (the reference of the identity
  test: every evaluation queries the minimum distance with capsule pruning, the log does a
  cold all-link query).
- ``straightforward``: the loop written plainly in this file: FK per joint building a 4x4
  numpy array per joint per evaluation, and the exact (certified) fcl distance of every link
  at every evaluation (``g_k`` re-evaluated from scratch, two antennae, the candidate); the
  log reuses the candidate's distances; no recording.

Per-step time = time between successive steps reaching the sink (everything: controller,
logging geometry, recorder). Reported: median, p99 and mean per run, then the median over
repeats. The distribution is bimodal: a rejected step (most of them) reads bounds prepared
when the arm last moved; an accepted step computes the new state's FK and all link
distances and prepares the next steps. So the median is a rejected step's time and the
mean (1 / throughput) includes the accepted steps: both are printed, with both ratios.
The breakdown comes from one extra instrumented run (timers wrapped around the components,
~0.3 µs per wrapped call, not included in the timed variants).
"""

from __future__ import annotations

import argparse
import json
import math
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from baornn_cli.config import load_run_config
from baornn_cli.controllers.baornn import Baornn
from baornn_cli.objective import Objective
from baornn_cli.recording import Recorder
from baornn_cli.runner import open_recorder
from baornn_cli.simulate import Experiment, NullSink, StepSink, prepare, simulate


class TimingSink:
    """Forwards to a sink and stamps the wall time of every step [ns]."""

    def __init__(self, inner: StepSink, n: int) -> None:
        self.inner = inner
        self.stamps = np.zeros(n + 1, dtype=np.int64)
        self.k = 0
        self.stamps[0] = time.perf_counter_ns()

    def frame_due(self, t: float) -> bool:
        return self.inner.frame_due(t)

    def write_step(self, **fields: Any) -> None:
        self.inner.write_step(**fields)
        self.k += 1
        self.stamps[self.k] = time.perf_counter_ns()

    def step_us(self) -> np.ndarray:
        """Per-step wall times [µs], shape (steps,)."""
        return np.diff(self.stamps[: self.k + 1]) * 1e-3


def _experiment(steps: int) -> Experiment:
    cfg = load_run_config(
        None, {"traj": "circle", "lambda": 0.005, "duration": (steps - 1) * 0.001}
    )
    return prepare(cfg)


def run_simulate(exp: Experiment, optimised: bool, record: bool, tmp: Path) -> np.ndarray:
    """Per-step times [µs] of :func:`simulate` on ``exp``."""
    n = len(exp.times)
    if not record:
        sink = TimingSink(NullSink(), n)
        simulate(exp, sink, optimised=optimised)
        return sink.step_us()
    out = tmp / "bench.mcap"
    rec = open_recorder(exp, out, ["bench"], overwrite=True)
    sink = TimingSink(rec, n)
    try:
        simulate(exp, sink, optimised=optimised)
    finally:
        rec.close("complete")
    return sink.step_us()


# ------------------------------------------------------------ the straightforward loop
class Straightforward:
    """BAORNN written plainly: no caches, no batching, every link queried every evaluation."""

    def __init__(self, exp: Experiment) -> None:
        ch = exp.robot.chain
        self.exp = exp
        self.origins = ch._ABC[:, 0].reshape(-1, 4, 4)  # T_o of each actuated joint
        self.axes = ch._axes
        self.const = ch._const
        self.pairs = ch._pairs
        self.n_frames = ch.n_frames
        self.frames = exp.robot.collision_frames
        self.ee = exp.robot.ee_frame
        self.p = exp.config.params

    def fk(self, q: np.ndarray) -> np.ndarray:
        """World pose of every frame: a 4x4 Rodrigues rotation per joint, one product each."""
        P = [np.eye(4)] * self.n_frames
        for i, parent, j in self.pairs:
            if j < 0:
                P[i] = P[parent] @ self.const[i]
                continue
            k = self.axes[j]
            K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
            rot = np.eye(4)
            rot[:3, :3] = np.eye(3) + math.sin(q[j]) * K + (1 - math.cos(q[j])) * (K @ K)
            P[i] = P[parent] @ (self.origins[j] @ rot)
        return np.array(P)

    def g(self, q: np.ndarray, x_ref: np.ndarray) -> tuple[float, bool, np.ndarray, np.ndarray]:
        """Objective, feasibility, per-link distances and x_ee of ``q``."""
        P = self.fk(q)
        d = self.exp.world.link_distances(P[self.frames])
        dmin = float(d.min())
        x = P[self.ee, :3, 3]
        pen = self.p.Lambda / dmin**self.p.beta if dmin > 0 else math.inf
        g = float(np.linalg.norm(x_ref - x)) + (pen if self.p.Lambda > 0 else 0.0)
        return g, (not self.p.dmin_constraint or dmin > self.p.dmin), d, x

    def run(self) -> np.ndarray:
        """Per-step times [µs] over the experiment."""
        exp = self.exp
        lo, hi = exp.robot.lower, exp.robot.upper
        rng = np.random.default_rng(exp.config.seed)
        x_refs = exp.trajectory.sample(exp.times)
        q = exp.q0.copy()
        times = np.zeros(len(exp.times))
        for k in range(len(exp.times)):
            t0 = time.perf_counter_ns()
            x_ref = x_refs[k]
            g_k, _, d, _ = self.g(q, x_ref)
            lam = self.p.c1 * math.sqrt(g_k)
            b = rng.standard_normal(len(q))
            b /= np.linalg.norm(b)
            g_l, f_l, _, _ = self.g(np.clip(q + lam * b, lo, hi), x_ref)
            g_r, f_r, _, _ = self.g(np.clip(q - lam * b, lo, hi), x_ref)
            g_l, g_r = (g_l if f_l else g_k), (g_r if f_r else g_k)
            direction = float(np.sign(g_l - g_r))
            if direction != 0.0:
                cand = np.clip(q - self.p.c2 * lam * direction * b, lo, hi)
                g_c, f_c, d_c, _ = self.g(cand, x_ref)
                if f_c and g_c < g_k:
                    q, d = cand, d_c  # the log's distances: the candidate's
            _ = (q.tolist(), d.tolist(), float(d.min()))  # what a log would take
            times[k] = (time.perf_counter_ns() - t0) * 1e-3
        return times


# ----------------------------------------------------------------------- breakdown
class _Timer:
    def __init__(self) -> None:
        self.ns: dict[str, int] = {}
        self.calls: dict[str, int] = {}
        self.pairs = 0

    def wrap(
        self, owner: Any, name: str, label: str, count: Callable[..., int] | None = None
    ) -> None:
        fn = getattr(owner, name)
        ns, calls = self.ns, self.calls
        ns.setdefault(label, 0)
        calls.setdefault(label, 0)

        def timed(*a: Any, **kw: Any) -> Any:
            t0 = time.perf_counter_ns()
            try:
                return fn(*a, **kw)
            finally:
                ns[label] += time.perf_counter_ns() - t0
                calls[label] += 1
                if count is not None:
                    self.pairs += count(*a, **kw)

        setattr(owner, name, timed)


def breakdown(steps: int, tmp: Path) -> dict[str, float]:
    """µs per step of each component of the optimised, recorded loop (one instrumented run).

    Timers wrap class methods for the run (restored afterwards); nested items overlap
    (the objective's calls include their FK and distance queries).
    """
    exp = _experiment(steps)
    tm = _Timer()
    chain_cls, world_cls = type(exp.robot.chain), type(exp.world)
    pairs = lambda self, R, t, links: len(links)  # noqa: E731 - exact pairs per call
    wrapped: list[tuple[Any, str, str, Callable[..., int] | None]] = [
        (chain_cls, "fk_batch", "FK: chain.fk_batch (exact antennae, large steps)", None),
        (chain_cls, "fk", "FK: chain.fk (accepted states)", None),
        (world_cls, "_exact_pairs", "distance: exact fcl + certificate", pairs),
        (Baornn, "_make_plan", "plans: coming steps bounded (incl. local models)", None),
        (Objective, "local_model", "local model of a new state", None),
        (Objective, "exact_state", "accepted state: FK + all-link distances", None),
        (Objective, "near_states", "exact antennae where the bounds overlap", None),
        (Objective, "nearby", "steps beyond the local model (FK, witness bounds)", None),
        (Recorder, "write_step", "recorder.write_step (all)", None),
        (Recorder, "_write_frame", "recorder frames (/tf, scene; 50 Hz)", None),
    ]
    saved = [(cls, name, cls.__dict__[name]) for cls, name, _, _ in wrapped]
    for cls, name, label, count in wrapped:
        tm.wrap(cls, name, label, count)
    rec = open_recorder(exp, tmp / "b.mcap", ["bench"], overwrite=True)
    sink = TimingSink(rec, len(exp.times))
    t0 = time.perf_counter_ns()
    try:
        res = simulate(exp, sink)
    finally:
        for cls, name, fn in saved:
            setattr(cls, name, fn)
    total = time.perf_counter_ns() - t0
    rec.close("complete")
    n = res.steps
    out = {k: v / n * 1e-3 for k, v in tm.ns.items()}
    out["controller.step (median compute_us)"] = res.stats.compute_quantile(0.5)
    out["total per step (instrumented)"] = total / n * 1e-3
    out["exact distance pairs per step"] = tm.pairs / n
    out["exact distance calls per step"] = tm.calls["distance: exact fcl + certificate"] / n
    return out


def fk_throughput(exp: Experiment) -> dict[str, float]:
    """Configurations per second of ``robot.fk`` and ``robot.fk_batch`` for several N."""
    rng = np.random.default_rng(0)
    r = exp.robot
    out = {}
    q = r.home.copy()
    reps = 2000
    t0 = time.perf_counter()
    for _ in range(reps):
        r.fk(q)
    out["fk (N=1)"] = reps / (time.perf_counter() - t0)
    for n in (2, 4, 64, 1000):
        Q = np.clip(r.home + rng.normal(0, 0.3, (n, len(q))), r.lower, r.upper)
        reps = max(20, 4000 // n)
        t0 = time.perf_counter()
        for _ in range(reps):
            r.fk_batch(Q)
        out[f"fk_batch (N={n})"] = n * reps / (time.perf_counter() - t0)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=50_001, help="control steps per run")
    ap.add_argument("--repeats", type=int, default=3, help="interleaved repeats")
    ap.add_argument("--json", action="store_true", help="print JSON instead of a table")
    args = ap.parse_args()
    variants: dict[str, Callable[[Experiment, Path], np.ndarray]] = {
        "optimised": lambda e, d: run_simulate(e, True, False, d),
        "optimised+rec": lambda e, d: run_simulate(e, True, True, d),
        "plain+rec": lambda e, d: run_simulate(e, False, True, d),
        "straightforward": lambda e, d: Straightforward(e).run(),
    }
    stats: dict[str, list[tuple[float, float, float]]] = {k: [] for k in variants}
    with tempfile.TemporaryDirectory() as tmpdir:
        tmp = Path(tmpdir)
        exp = _experiment(args.steps)
        for _ in range(args.repeats):
            for name, fn in variants.items():
                us = fn(exp, tmp)
                stats[name].append(
                    (float(np.median(us)), float(np.percentile(us, 99)), float(us.mean()))
                )
        parts = breakdown(args.steps, tmp)
        fk = fk_throughput(exp)
    summary = {}
    for name, v in stats.items():
        median, p99, mean = (float(np.median(col)) for col in zip(*v, strict=True))
        summary[name] = {
            "median_us": median,
            "p99_us": p99,
            "mean_us": mean,
            "steps_per_s": 1e6 / median,
            "throughput_steps_per_s": 1e6 / mean,
        }
    base = summary["straightforward"]
    ratio = {
        k: {
            "median": base["median_us"] / summary[k]["median_us"],
            "mean": base["mean_us"] / summary[k]["mean_us"],
        }
        for k in summary
    }
    result = {
        "steps": args.steps,
        "repeats": args.repeats,
        "variants": summary,
        "speedup_vs_straightforward": ratio,
        "breakdown_us_per_step": parts,
        "fk_configs_per_s": fk,
    }
    if args.json:
        print(json.dumps(result, indent=2))
        return
    print(f"BAORNN on the circle, Lambda 0.005: {args.steps} steps x {args.repeats} repeats")
    print(
        f"{'variant':<17}{'median µs':>10}{'p99 µs':>9}{'mean µs':>9}{'steps/s':>9}"
        f"{'speed-up':>10}{'(mean)':>8}"
    )
    for name, s in summary.items():
        sp, sp_mean = ratio[name]["median"], ratio[name]["mean"]
        print(
            f"{name:<17}{s['median_us']:>10.1f}{s['p99_us']:>9.1f}{s['mean_us']:>9.1f}"
            f"{s['steps_per_s']:>9.0f}{sp:>9.1f}x{sp_mean:>7.1f}x"
        )
    print("(steps/s = 1e6 / median; speed-up of the median, then of the mean)")
    print("\nbreakdown of optimised+rec (instrumented run, µs per step; nested items overlap)")
    for label, us in parts.items():
        print(f"  {label:<58}{us:>8.2f}")
    print("\nFK throughput (configurations/s)")
    for label, rate in fk.items():
        print(f"  {label:<20}{rate:>12.0f}")


if __name__ == "__main__":
    main()
