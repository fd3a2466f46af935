"""Recorder/reader micro-benchmark: µs per write_step (frames due or not), bytes per step,
read_run time. Usage: .venv/bin/python scripts/bench_recording.py [--steps 50000]"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from baornn_cli.runlog.reader import read_run, repair
from baornn_cli.runlog.writer import Recorder, StaticScene


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=50_000)
    ap.add_argument("--frames", type=int, default=9)
    args = ap.parse_args()
    n, F = args.steps, args.frames
    rng = np.random.default_rng(0)
    names = tuple(f"link_{i}" for i in range(F))
    mesh_v, mesh_f = rng.random((2000, 3)) * 0.1, rng.integers(0, 2000, (4000, 3))
    static = StaticScene(
        names,
        [(nm, mesh_v, mesh_f) for nm in names[1:]],
        [("box", mesh_v + 0.5, mesh_f)],
        rng.random((1000, 3)),
    )
    Q, X, LD = rng.normal(size=(n, 7)), rng.normal(size=(n, 3)), rng.random((n, 8))
    transforms = np.tile([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0], (F, 1))  # identity poses
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bench.mcap"
        rec = Recorder(path, {"ts": 0.001}, static)
        plain, framed = [], []
        perf = time.perf_counter_ns
        for k in range(n):
            t = k * 0.001
            due = rec.frame_due(t)
            closest = (X[k], X[k] + 0.1) if due else None
            t0 = perf()
            rec.write_step(
                k,
                t,
                Q[k],
                X[k],
                X[k],
                0.1,
                float(LD[k].min()),
                LD[k],
                0.2,
                True,
                0.01,
                0.02,
                50.0,
                transforms=transforms if due else None,
                closest=closest,
            )
            (framed if due else plain).append(perf() - t0)
        rec.close("complete")
        size = path.stat().st_size
        p, f = np.array(plain) / 1e3, np.array(framed) / 1e3
        print(f"steps {n}, frames {len(f)} ({F} tf frames)")
        print(
            f"write_step, no frame due: median {np.median(p):.2f} µs, p99 "
            f"{np.percentile(p, 99):.2f} µs"
        )
        print(
            f"write_step, frame due:    median {np.median(f):.2f} µs, p99 "
            f"{np.percentile(f, 99):.2f} µs"
        )
        print(f"amortised per step: {(p.sum() + f.sum()) / n:.2f} µs")
        print(f"file {size / 1e6:.2f} MB, {size / n:.1f} bytes per step (incl. scene)")
        t0 = time.perf_counter()
        log = read_run(path)
        print(f"read_run: {time.perf_counter() - t0:.3f} s for {log.steps.height} steps")
        data = path.read_bytes()
        cut = Path(tmp) / "cut.mcap"
        cut.write_bytes(data[: len(data) // 2])
        t0 = time.perf_counter()
        got = repair(cut, Path(tmp) / "fixed.mcap")
        print(f"repair of half the file: {time.perf_counter() - t0:.3f} s, {got} steps")


if __name__ == "__main__":
    main()
