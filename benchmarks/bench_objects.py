"""Objects benchmark: preprocessing time per object, SDF query throughput, SDF accuracy.

    .venv/bin/python benchmarks/bench_objects.py [--limit 25] [--out benchmarks/results/objects.json]

Preprocessing is timed on the first `--limit` dev objects in an empty cache: load + dense
samples + 64^3 SDF grid, then the convex parts (VHACD) and their depth grid, then the reuse of
both from the on-disk cache by a fresh ObjectGeometry; accuracy compares the grid SDF with trimesh's exact signed distance
on 10k random points around each of 10 dev objects.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np
import torch
import igl
import trimesh


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--limit", type=int, default=25)
    ap.add_argument("--out", default="benchmarks/results/objects.json")
    args = ap.parse_args()
    os.environ["COTO_HOME"] = tempfile.mkdtemp(prefix="coto-bench-")
    from cotograsp_sdk.io import atomic_write_json
    from cotograsp_sdk.objects.geometry import ObjectGeometry
    from cotograsp_sdk.objects.sets import object_set

    refs = object_set("dev")[: args.limit]
    prep, parts, reuse, geos = [], [], [], []
    for ref in refs:  # COTO_HOME is a fresh folder: the first use of each object misses the cache
        t = time.perf_counter()
        geo = ObjectGeometry(ref.load())
        prep.append(time.perf_counter() - t)
        t = time.perf_counter()
        geo.physics_depth_grid  # the convex parts (VHACD) and their depth grid: synthesis needs them too
        parts.append(time.perf_counter() - t)
        geos.append((ref, geo))
        t = time.perf_counter()  # reuse: a fresh ObjectGeometry of the same object, from the cache
        ObjectGeometry(ref.load()).physics_depth_grid
        reuse.append(time.perf_counter() - t)
        print(f"{ref.name}: samples + SDF {prep[-1]:.2f} s, convex parts {parts[-1]:.2f} s, reuse {reuse[-1]:.2f} s", flush=True)
    rng = np.random.default_rng(0)
    q = torch.tensor(rng.uniform(-0.08, 0.08, (100_000, 3)), dtype=torch.float32)
    geo0 = geos[0][1]
    geo0.signed_distance(q)
    t = time.perf_counter()
    for _ in range(10):
        geo0.signed_distance(q)
    per_call = (time.perf_counter() - t) / 10
    qg = q.clone().requires_grad_(True)
    t = time.perf_counter()
    geo0.signed_distance(qg).sum().backward()
    grad_call = time.perf_counter() - t
    accuracy = []
    for ref, geo in geos[:10]:
        mesh = geo.obj.mesh
        lo, hi = mesh.bounds
        pts = rng.uniform(lo - 0.01, hi + 0.01, (10_000, 3))
        # Reference: trimesh's exact closest-point distance, signed by libigl's exact winding
        # number (trimesh's own signed_distance signs by ray parity, wrong inside overlapping pieces).
        _, dist, _ = trimesh.proximity.closest_point(mesh, pts)
        w = igl.winding_number(np.asarray(mesh.vertices, float), np.asarray(mesh.faces, np.int64), pts)
        exact = np.where(w > 0.5, -dist, dist)
        grid = geo.signed_distance(torch.tensor(pts, dtype=torch.float32)).numpy()
        err = np.abs(grid - exact) * 1e3
        parity = np.abs(grid + trimesh.proximity.signed_distance(mesh, pts)) * 1e3  # trimesh: positive inside
        accuracy.append({"object": ref.name, "watertight": bool(mesh.is_watertight), "max_mm": round(float(err.max()), 3),
                         "p99_mm": round(float(np.percentile(err, 99)), 3), "mean_mm": round(float(err.mean()), 4),
                         "vs_trimesh_parity_p99_mm": round(float(np.percentile(parity, 99)), 3)})
        print(accuracy[-1])
    report = {
        "benchmark": "objects",
        "machine": {"cpu_count": os.cpu_count(), "platform": platform.platform(), "torch": torch.__version__},
        "commit": subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip(),
        "preprocess_objects": len(prep),
        "preprocess_median_s": round(statistics.median(prep), 3),
        "preprocess_max_s": round(max(prep), 3),
        "convex_parts_median_s": round(statistics.median(parts), 3),
        "first_use_median_s": round(statistics.median([a + b for a, b in zip(prep, parts)]), 3),
        "first_use_max_s": round(max(a + b for a, b in zip(prep, parts)), 3),
        "reuse_median_s": round(statistics.median(reuse), 3),
        "sdf_query_100k_ms": round(per_call * 1e3, 2),
        "sdf_query_points_per_s": int(100_000 / per_call),
        "sdf_query_with_gradient_100k_ms": round(grad_call * 1e3, 2),
        "sdf_accuracy_vs_exact": accuracy,
        "sdf_accuracy_mean_of_means_mm": round(float(np.mean([a["mean_mm"] for a in accuracy])), 4),
        "sdf_accuracy_max_mm": round(float(max(a["max_mm"] for a in accuracy)), 3),
    }
    atomic_write_json(Path(args.out), report)
    print({k: v for k, v in report.items() if k != "sdf_accuracy_vs_exact"})


if __name__ == "__main__":
    main()
