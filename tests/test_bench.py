"""``make bench`` keeps running: a tiny run of scripts/bench.py covers every world and variant.

Timings are not checked (shared machines); only that each variant ran, produced finite
statistics, and that the straightforward loop follows the package's loop to rounding.
"""

import json
import math
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_bench_runs_every_world_and_variant() -> None:
    cmd = [sys.executable, str(ROOT / "scripts" / "bench.py"), "--steps", "201"]
    cmd += ["--fcl-steps", "41", "--repeats", "1", "--json"]
    out = subprocess.run(cmd, capture_output=True, text=True, check=True, cwd=ROOT)
    result = json.loads(out.stdout)
    worlds = result["worlds"]
    assert set(worlds) == {
        "default",
        "two-obstacles",
        "11-link arm",
        "moving ball",
        "self-collision",
        "two iiwas",
        "many links",
        "oriented",
    }
    for world, variants in worlds.items():
        assert set(variants) == {
            "coal", "coal+rec", "fcl+rec", "coal+limits", "coal+rec+limits", "straightforward"
        }, world  # fmt: skip
        for name in ("coal+limits", "coal+rec+limits"):
            assert math.isfinite(variants[name]["ratio_limits_on_off"]), world
        for name, s in variants.items():
            assert s["steps"] == (40 if name == "fcl+rec" else 200 + (name == "straightforward"))
            assert all(math.isfinite(s[k]) and s[k] > 0 for k in ("mean_us", "median_us", "p99_us"))
        assert result["final_q_diff_straightforward_vs_coal_rad"][world] < 1e-9, world
        for s in variants.values():
            assert (
                math.isfinite(s["mean_vs_default"]) and s["late_vs_default"] > 0 and s["cpu_us"] > 0
            ), world
