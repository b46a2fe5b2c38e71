"""Dataset benchmark: grasps per second with the local pool and with Ray on the same work,
the overhead per task, and what a 1,000-object run would take here.

    .venv/bin/python benchmarks/bench_dataset.py [--objects 3] [--topologies M3,M4] [--out ...]
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import tempfile
import time
from pathlib import Path


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--hand", default="allegro")
    ap.add_argument("--objects", type=int, default=3)
    ap.add_argument("--topologies", default="M3,M4")
    ap.add_argument("--per", type=int, default=2)
    ap.add_argument("--out", default="benchmarks/results/dataset.json")
    args = ap.parse_args()
    from cotograsp_sdk.dataset.run import run_dataset
    from cotograsp_sdk.io import atomic_write_json

    rows = {}
    for backend in ("local", "ray"):
        with tempfile.TemporaryDirectory() as d:
            t = time.perf_counter()
            s = run_dataset(args.hand, "dev", args.topologies, args.per, Path(d), protocol="cotograsp", backend=backend,
                            workers=2, limit=args.objects, progress=False)
            wall = time.perf_counter() - t
            import json

            m = json.loads((Path(d) / "manifest.json").read_text())
            task_s = sum(st["wall_s"] for st in m["units"].values() if st["status"] == "done")
            rows[backend] = {"tasks": s["tasks"], "grasps": s["grasps"], "held": s["held"], "wall_s": round(wall, 2),
                             "grasps_per_s": round(s["grasps"] / wall, 4),
                             "sum_task_s": round(task_s, 2),
                             # wall time not spent inside tasks (start-up, model loading, scheduling), per task
                             "overhead_per_task_s": round((wall * 2 - task_s) / max(1, s["tasks"]), 3)}
            print(backend, rows[backend])
    n_topo = len(args.topologies.split(","))
    per_task = rows["local"]["wall_s"] / rows["local"]["tasks"]
    report = {
        "benchmark": "dataset", "hand": args.hand, "objects": args.objects, "topologies": args.topologies, "per": args.per,
        "protocol": "cotograsp", "workers": 2, "results": rows,
        "extrapolation_1000_objects_all_topologies_h": round(per_task * 1000 * 20 / 3600, 1),
        "extrapolation_1000_objects_these_topologies_h": round(per_task * 1000 * n_topo / 3600, 1),
        "machine": {"cpu_count": os.cpu_count(), "platform": platform.platform()},
        "commit": subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip(),
    }
    atomic_write_json(Path(args.out), report)
    print(report)


if __name__ == "__main__":
    main()
