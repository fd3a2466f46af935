"""Control-loop benchmark: BAORNN step time on eight worlds along the paper's circle.

    .venv/bin/python scripts/bench.py [--steps N] [--fcl-steps N] [--repeats R] [--json]

Every run is the first N control steps of ``baornn run --traj circle --lambda 0.005``
(default 50,001: the whole 50 s path; about 3 s of convergence, where nearly every step is
accepted, then steady tracking), defaults otherwise, on eight worlds:

- ``default``: the shipped iiwa14 and default scene;
- ``two-obstacles``: the iiwa14 and ``tests/data/two_obstacles.yaml`` (a box and a sphere);
- ``11-link arm``: ``tests/data/mypkg/urdf/snake11.urdf`` and ``tests/data/snake_scene.yaml``;
- ``moving ball``: the iiwa14 and ``meshes/scenes/moving_ball.yaml`` (a ball crossing the
  circle's plane: obstacle poses set every step);
- ``self-collision``: the default world with ``self_collision: true`` (21 self pairs);
- ``two iiwas``: two iiwa 14s on ``experiments/beyond/two-iiwa.yaml``'s bases (facing each
  other, 1.1 m apart), each on the paper's circle in its own base frame, the rock (16
  link–rock and 63 arm–arm pairs, 14 joints);
  its mean is also given relative to the default world's (as ``many links``').
- ``many links``: PAL's TIAGo (``tests/data/robots/tiago``: 61 collision links, torso, arm
  and a five-finger hand held by the palm rule) on a 4 cm circle around its palm with a 3 cm
  ball beside it (``tests/data/tiago_circle.yaml``, ``tiago_scene.yaml``), from a bent-arm
  start pose;
- ``oriented``: the default world with the tool held down (``circle-down``: the circle with a
  constant orientation): the cost of the orientation term, side by side with ``default``.

Every world's mean is also given relative to the default world's: ``vs default`` is the
median over repeats of the two means' ratio (each repeat runs every world in turn), ``cpu vs``
the same for process CPU time, and ``late vs`` the ratio over the second half of the steps,
where both runs track (an oriented run converges later, and accepted steps cost more).

Variants, run interleaved in one process (one run of each per repeat and world):

- ``coal``: :func:`simulate` with a :class:`NullSink`, coal engine (controller, the
  loop's link distances after each accepted step, no recording);
- ``coal+rec``: :func:`simulate` into a real :class:`Recorder` writing a temporary MCAP
  (what ``baornn run`` does: steps, /tf and the live scene at 50 Hz), coal engine;
- ``fcl+rec``: the same with ``engine: fcl`` (certified python-fcl); it runs only the first
  ``--fcl-steps`` steps (default 10,001), so more of its steps are convergence steps: its
  ratio is to the straightforward loop's mean over the same first steps;
- ``coal+limits``, ``coal+rec+limits``: ``coal`` and ``coal+rec`` with the joint velocity
  limits on (the default of ``baornn run``; the four variants above run with
  ``velocity_limits: false``, the paper's setting, which the straightforward loop follows).
  The cost of the limits is each one's mean over its variant without them (``limits on/off``);
- ``straightforward``: Algorithm 1 written plainly below on the coal engine: every step
  ``g_k`` from scratch, two antennae, the candidate (four ``objective.state`` calls), no
  cache, no link distances, no recording (``engine.forget()`` before ``g_k``'s: the engine's
  reuse of a query at the ``q`` it just queried is a cache too). It follows
  :func:`simulate`'s trajectory to rounding (coal's distances depend on the order of queries
  at ~1e-16 m, so not bitwise; the largest difference of the final configurations to
  ``coal``'s is printed).

Per-step time = wall time from one step to the next: the loop, controller and recorder (a
:class:`TimingSink` stamps each step; the straightforward loop stamps each iteration).
Reported per variant: mean, median and p99 per run, the median of each over the repeats,
steps/s = 1e6 / mean, and the mean relative to the straightforward loop's in the same world;
also the process CPU time per step (``cpu µs``: time the process was not running, preempted by
other work on a shared machine, left out; the recorder's compression thread counted in) and,
with the default world run, each world's mean and CPU time per step relative to the default
world's in the same repeat (median over repeats).
The breakdown ("where the time goes", default world, coal) is measured apart with ``timeit``
(best of 5).
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import tempfile
import time
import timeit
from collections.abc import Callable
from functools import partial
from pathlib import Path

import numpy as np

from baornn_cli.control.registry import make_controller
from baornn_cli.inputs.config import load_run_config
from baornn_cli.sim.loop import Experiment, NullSink, StepSink, prepare, simulate
from baornn_cli.sim.runner import open_recorder

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data"
WORLDS: dict[str, dict[str, object]] = {
    "default": {},
    "two-obstacles": {"scene": str(DATA / "two_obstacles.yaml")},
    "11-link arm": {
        "urdf": str(DATA / "mypkg" / "urdf" / "snake11.urdf"),
        "scene": str(DATA / "snake_scene.yaml"),
    },
    "moving ball": {"scene": str(ROOT / "meshes" / "scenes" / "moving_ball.yaml")},
    "self-collision": {"self_collision": True},
    "two iiwas": {
        "robots": [
            {"name": "left"},
            {"name": "right", "base": {"position": [0, 1.1, 0], "rpy": [0, 0, math.pi]}},
        ]
    },
    "many links": {
        "urdf": str(DATA / "robots" / "tiago" / "urdf" / "tiago.urdf"),
        "scene": str(DATA / "tiago_scene.yaml"),
        "traj": str(DATA / "tiago_circle.yaml"),
        "q0": [0.15, 1.0, 0.3, -1.0, 1.6, 0.5, 0.5, 0.0],
    },
    "oriented": {"traj": "circle-down"},
}
VARIANTS = ("coal", "coal+rec", "fcl+rec", "coal+limits", "coal+rec+limits", "straightforward")
LIMITS_PAIRS = {"coal": "coal+limits", "coal+rec": "coal+rec+limits"}
"""Each variant without velocity limits -> the same with them (the cost of the limits)."""


class TimingSink:
    """A sink that stamps the wall time of every step [ns] and forwards to another sink.

    The loop calls ``frame_due`` once per step, so the stamp is taken there; ``write_step``
    is the inner sink's own bound method (no forwarding call, which would cost about
    a microsecond of keyword re-packing per step and be charged to the recorder).
    """

    def __init__(self, inner: StepSink) -> None:
        self.inner = inner
        self.write_step = inner.write_step
        self.write_orientation = inner.write_orientation
        self._inner_due = inner.frame_due
        self.stamps: list[int] = []
        self._stamp, self._clock = self.stamps.append, time.perf_counter_ns

    def frame_due(self, t: float) -> bool:
        self._stamp(self._clock())
        return self._inner_due(t)

    def step_us(self) -> np.ndarray:
        """Per-step wall times [µs], shape (steps - 1,): from one step's stamp to the next."""
        return np.diff(np.array(self.stamps, dtype=np.int64)) * 1e-3


def experiment(world: str, engine: str, steps: int, limits: bool = False) -> Experiment:
    """The first ``steps`` steps of the circle with Lambda 0.005 in ``world`` on ``engine``.

    ``limits``: with the joint velocity limits (``baornn run``'s default); else without.
    """
    overrides = {"traj": "circle", "lambda": 0.005, "engine": engine, **WORLDS[world]}
    overrides["velocity_limits"] = limits
    return prepare(load_run_config(None, {**overrides, "duration": (steps - 1) * 0.001}))


def run_simulate(exp: Experiment, out: Path | None) -> tuple[np.ndarray, np.ndarray]:
    """Per-step times [µs] and final q of :func:`simulate`, recorded into ``out`` unless None."""
    rec = None if out is None else open_recorder(exp, out, ["bench"], overwrite=True)
    sink = TimingSink(NullSink() if rec is None else rec)
    try:
        q_final = simulate(exp, sink).q_final
    finally:
        if rec is not None:
            rec.close("complete")
    return sink.step_us(), q_final


def run_straightforward(exp: Experiment) -> tuple[np.ndarray, np.ndarray]:
    """Per-step times [µs] and final q of BAORNN (Algorithm 1) written plainly."""
    objective = exp.objective()
    c1, c2 = exp.config.params.c1, exp.config.params.c2
    lo, hi = exp.robot.lower, exp.robot.upper
    rng = np.random.default_rng(exp.config.seed)
    x_refs = exp.trajectory.sample(exp.times)
    engine = objective.engine

    def g(q: np.ndarray, x_ref: np.ndarray, g_k: float) -> tuple[float, np.ndarray]:
        """``g`` at ``q`` clipped to the limits (and that q); ``g_k`` if infeasible."""
        q = np.clip(q, lo, hi)
        s = objective.state(q)
        return (objective.value(s, x_ref) if s.feasible else g_k), q

    q = exp.q0.copy()
    stamps = np.zeros(len(x_refs) + 1, dtype=np.int64)
    stamps[0] = time.perf_counter_ns()
    for k, x_ref in enumerate(x_refs):
        if engine.moving:
            engine.set_time(float(exp.times[k]))
        engine.forget()  # g_k by a query too (after an accepted step the engine would reuse one)
        g_k = objective.value(objective.state(q), x_ref)
        lam = c1 * math.sqrt(g_k) if math.isfinite(g_k) else 0.0
        b = rng.standard_normal(len(q))
        b /= np.linalg.norm(b)
        g_left, _ = g(q + lam * b, x_ref, g_k)
        g_right, _ = g(q - lam * b, x_ref, g_k)
        direction = float(np.sign(g_left - g_right))
        if lam > 0.0 and direction in (1.0, -1.0):
            g_c, candidate = g(q - c2 * lam * direction * b, x_ref, g_k)
            if g_c < g_k:
                q = candidate
        stamps[k + 1] = time.perf_counter_ns()
    return np.diff(stamps) * 1e-3, q


def stats(runs: list[np.ndarray], base: list[np.ndarray]) -> dict[str, float]:
    """Median over repeats of each run's statistics; ratio to ``base`` over the same steps."""
    n = len(runs[0])
    mean = float(np.median([us.mean() for us in runs]))
    base_mean = float(np.median([us[:n].mean() for us in base]))
    return {
        "steps": n,
        "mean_us": mean,
        "median_us": float(np.median([np.median(us) for us in runs])),
        "p99_us": float(np.median([np.percentile(us, 99) for us in runs])),
        "steps_per_s": 1e6 / mean,
        "ratio_to_straightforward": mean / base_mean,
    }


def best_us(fn: Callable[[], object], number: int) -> float:
    """Best of 5 ``timeit`` repeats of ``fn`` [µs per call]."""
    return min(timeit.repeat(fn, repeat=5, number=number)) / number * 1e6


def breakdown(tmp: Path) -> dict[str, float]:
    """µs per call of the parts of a recorded coal step, default world, at the start pose."""
    exp = experiment("default", "coal", 2)
    engine, objective = exp.engine, exp.objective()
    q, x_ref, xdot = exp.q0, exp.trajectory.sample(exp.times[:1])[0], np.zeros(3)
    controller = make_controller(exp, objective)
    follow = [q]  # the controller's own output: g_k cached, as in the loop

    def step() -> None:
        follow[0] = controller.step(follow[0], x_ref, xdot).q

    x_ee, d_min, link, _ = engine.evaluate(q)
    d_links = engine.link_distances(q)
    qs = itertools.cycle([q + 1e-9, q - 1e-9])  # a query at another q each call (no reuse)
    rec = open_recorder(exp, tmp / "breakdown.mcap", ["bench"], overwrite=True)
    frames = itertools.count()
    steps_per_frame = round(1.0 / (rec.frame_rate_hz * exp.config.ts))

    def write(frame: bool) -> None:
        k = next(frames) * steps_per_frame  # a frame is due at every call
        transforms = closest = None
        if frame:
            transforms, closest = engine.transforms(q), engine.closest_points(q, link)[:2]
        rec.write_step(
            k, k * exp.config.ts, q, x_ref, x_ee, 0.1, d_min, d_links, 0.1, True, 1e-3, 2e-3,
            10.0, transforms, closest,
        )  # fmt: skip

    try:
        out = {
            "engine.evaluate(q), new q": best_us(lambda: engine.evaluate(next(qs)), 5000),
            "engine.evaluate(q), q just evaluated": best_us(lambda: engine.evaluate(q), 5000),
            "engine.link_distances(q), new q": best_us(
                lambda: engine.link_distances(next(qs)), 5000
            ),
            "engine.link_distances(q), q just evaluated": best_us(
                lambda: engine.link_distances(q), 5000
            ),
            "objective.state(q), new q": best_us(lambda: objective.state(next(qs)), 5000),
            "controller.step (g_k cached: 3 states)": best_us(step, 2000),
            "recorder.write_step, no frame": best_us(lambda: write(False), 5000),
        }
        frame = best_us(lambda: write(True), 500) - out["recorder.write_step, no frame"]
    finally:
        rec.close("complete")
    out["frame: transforms + closest points + /tf, live scene"] = frame
    out[f"frames per step (1 in {steps_per_frame})"] = frame / steps_per_frame
    return out


def measure(
    steps: int, fcl_steps: int, repeats: int, tmp: Path, worlds: list[str]
) -> tuple[dict[str, dict[str, dict[str, float]]], dict[str, float]]:
    """Interleaved runs of every variant and world: statistics and final-q differences [rad]."""
    times: dict[str, dict[str, list[np.ndarray]]] = {w: {v: [] for v in VARIANTS} for w in worlds}
    cpu: dict[str, dict[str, list[float]]] = {w: {v: [] for v in VARIANTS} for w in worlds}
    dq: dict[str, float] = {}
    exps = {
        w: (
            experiment(w, "coal", steps),
            experiment(w, "fcl", fcl_steps),
            experiment(w, "coal", steps, limits=True),
        )
        for w in worlds
    }
    for _ in range(repeats):
        for world, (coal, fcl, limited) in exps.items():
            calls: dict[str, Callable[[], tuple[np.ndarray, np.ndarray]]] = {
                "coal": partial(run_simulate, coal, None),
                "coal+limits": partial(run_simulate, limited, None),
                "coal+rec": partial(run_simulate, coal, tmp / "coal.mcap"),
                "coal+rec+limits": partial(run_simulate, limited, tmp / "limits.mcap"),
                "fcl+rec": partial(run_simulate, fcl, tmp / "fcl.mcap"),
                "straightforward": partial(run_straightforward, coal),
            }
            runs = {}
            for name, call in calls.items():
                c0 = time.process_time()
                runs[name] = call()
                cpu[world][name].append((time.process_time() - c0) * 1e6 / len(runs[name][0]))
                times[world][name].append(runs[name][0])
            dq[world] = float(np.abs(runs["coal"][1] - runs["straightforward"][1]).max())
    summary = {
        w: {v: stats(by_variant[v], by_variant["straightforward"]) for v in VARIANTS}
        for w, by_variant in times.items()
    }
    for w, by_variant in times.items():
        for v, runs in by_variant.items():
            summary[w][v]["cpu_us"] = float(np.median(cpu[w][v]))
            if "default" in times:
                base = times["default"][v]
                ratios = [a.mean() / b.mean() for a, b in zip(runs, base, strict=True)]
                summary[w][v]["mean_vs_default"] = float(np.median(ratios))
                # The second half: both runs tracking (an oriented run converges later, and
                # accepted steps cost more), so the ratio is the per-step cost alone.
                late = [
                    a[len(a) // 2 :].mean() / b[len(b) // 2 :].mean()
                    for a, b in zip(runs, base, strict=True)
                ]
                summary[w][v]["late_vs_default"] = float(np.median(late))
                cpu_ratios = np.array(cpu[w][v]) / np.array(cpu["default"][v])
                summary[w][v]["cpu_vs_default"] = float(np.median(cpu_ratios))
    for w, by_variant in times.items():  # limits on / off: median of the per-repeat ratios
        for off, on in LIMITS_PAIRS.items():
            ratios = [
                a.mean() / b.mean() for a, b in zip(by_variant[on], by_variant[off], strict=True)
            ]
            summary[w][on]["ratio_limits_on_off"] = float(np.median(ratios))
    return summary, dq


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=50_001, help="control steps per run")
    ap.add_argument(
        "--fcl-steps", type=int, default=10_001, help="control steps per fcl+rec run (<= steps)"
    )
    ap.add_argument("--repeats", type=int, default=3, help="interleaved repeats")
    ap.add_argument(
        "--world", action="append", choices=list(WORLDS), help="only this world (repeatable)"
    )
    ap.add_argument("--json", action="store_true", help="print JSON instead of a table")
    args = ap.parse_args()
    fcl_steps = min(args.fcl_steps, args.steps)
    with tempfile.TemporaryDirectory() as tmpdir:
        tmp = Path(tmpdir)
        worlds, dq = measure(args.steps, fcl_steps, args.repeats, tmp, args.world or list(WORLDS))
        parts = breakdown(tmp)
    if args.json:
        result = {
            "steps": args.steps,
            "fcl_steps": fcl_steps,
            "repeats": args.repeats,
            "worlds": worlds,
            "final_q_diff_straightforward_vs_coal_rad": dq,
            "breakdown_us": parts,
        }
        print(json.dumps(result, indent=2))
        return
    print(
        f"BAORNN on the circle, Lambda 0.005: {args.steps} steps x {args.repeats} interleaved "
        "repeats (median over repeats).\nPer-step time = wall time between successive steps "
        "reaching the sink (controller, loop,\nrecorder); ratio = mean / the straightforward "
        "loop's mean over the same steps;\nlimits on/off = mean with the velocity limits / "
        "the same variant without (median of the\nper-repeat ratios)."
    )
    if fcl_steps < args.steps:
        print(
            f"fcl+rec runs only the first {fcl_steps} steps, which hold more of the convergence "
            "(nearly\nevery step accepted): compare its ratio, not its mean."
        )
    for world, variants in worlds.items():
        print(f"\n{world} (final q, straightforward vs coal: max |dq| = {dq[world]:.1e} rad)")
        print(
            f"  {'variant':<16}{'steps':>7}{'mean µs':>10}{'median µs':>11}{'p99 µs':>9}"
            f"{'steps/s':>9}{'ratio':>8}{'cpu µs':>8}{'vs default':>12}{'cpu vs':>8}{'late vs':>9}"
            f"{'limits on/off':>15}"
        )
        for name, s in variants.items():
            cost = f"{s['ratio_limits_on_off']:>14.3f}x" if "ratio_limits_on_off" in s else ""
            print(
                f"  {name:<16}{s['steps']:>7.0f}{s['mean_us']:>10.1f}{s['median_us']:>11.1f}"
                f"{s['p99_us']:>9.1f}{s['steps_per_s']:>9.0f}{s['ratio_to_straightforward']:>7.2f}x"
                + f"{s['cpu_us']:>8.1f}"
                + (
                    f"{s['mean_vs_default']:>11.2f}x{s['cpu_vs_default']:>7.2f}x"
                    f"{s['late_vs_default']:>8.2f}x"
                    if "mean_vs_default" in s
                    else ""
                )
                + cost
            )
    print("\nwhere the time goes (default world, coal, at the start pose; timeit, µs per call)")
    for label, us in parts.items():
        print(f"  {label:<52}{us:>8.2f}")


if __name__ == "__main__":
    main()
