"""Foundation benchmark: handprint batch time, workspace build time, peak memory, per hand.

    .venv/bin/python benchmarks/bench_foundation.py [--hands shadow,allegro] [--out benchmarks/results/foundation.json]

Workspaces are built from scratch in a temporary COTO_HOME (the cache is not used).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import torch

HANDPRINT_BATCH = 1024
REPEATS = 21


def measure(name: str) -> dict:
    from cotograsp_sdk.hand import load_hand

    t0 = time.perf_counter()
    hand = load_hand(name)
    hp = hand.handprint
    setup_s = time.perf_counter() - t0
    q = hand.model.random_q(HANDPRINT_BATCH, torch.Generator().manual_seed(0))
    times_grad, times_nograd = [], []
    for _ in range(REPEATS):
        t = time.perf_counter()
        hp.at(hand.model, q)
        times_grad.append((time.perf_counter() - t) * 1e3)
    with torch.no_grad():
        for _ in range(REPEATS):
            t = time.perf_counter()
            hp.at(hand.model, q)
            times_nograd.append((time.perf_counter() - t) * 1e3)
    ws = hand.workspace()
    return {
        "hand": name,
        "handprint_points": hp.num_points,
        "handprint_build_s": round(setup_s, 3),
        "handprint_batch": HANDPRINT_BATCH,
        "handprint_batch_median_ms": round(statistics.median(times_grad), 2),
        "handprint_batch_median_ms_no_grad": round(statistics.median(times_nograd), 2),
        "workspace_points": ws.params.num_points,
        "workspace_configs": ws.params.num_configs,
        "workspace_build_s": round(ws.build_seconds, 1),
        "collision_free_fraction": round(ws.collision_free_fraction, 3),
    }


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--hands", default="shadow,allegro")
    ap.add_argument("--out", default="benchmarks/results/foundation.json")
    ap.add_argument("--_one", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args._one:  # child process: one hand, so peak memory is per hand
        res = measure(args._one)
        res["peak_rss_mb"] = round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1)
        print(json.dumps(res))
        return
    results = []
    for name in args.hands.split(","):
        with tempfile.TemporaryDirectory() as home:
            env = {**os.environ, "COTO_HOME": home}
            out = subprocess.run([sys.executable, __file__, "--_one", name], env=env, capture_output=True, text=True, check=True)
            results.append(json.loads(out.stdout.strip().splitlines()[-1]))
            print(results[-1])
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    report = {
        "benchmark": "foundation",
        "machine": {"cpu_count": os.cpu_count(), "platform": platform.platform(), "torch": torch.__version__,
                    "torch_threads": torch.get_num_threads()},
        "commit": commit,
        "targets": {"handprint_batch_median_ms": 25, "workspace_build_s": 120},
        "results": results,
    }
    from cotograsp_sdk.io import atomic_write_json

    atomic_write_json(Path(args.out), report)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
