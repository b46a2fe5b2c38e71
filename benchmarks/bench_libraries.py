"""Libraries that replaced hand-written code, each measured before and after (issue: one grasp
record / metrics / run engine, item 6). Writes benchmarks/results/libraries.json.

    .venv/bin/python benchmarks/bench_libraries.py [--objects 10]

- farthest-point sampling: the torch loop the SDK had vs `fpsample.fps_sampling` (same indices);
- the SDF grid's inside test: ray parity (watertight meshes) / nearest normal (others) vs the
  generalised winding number (libigl), error against an exact reference (trimesh's exact
  closest-point distance, signed by libigl's exact winding number) and against trimesh's own
  signed_distance (ray parity, ambiguous on meshes of overlapping convex pieces);
- convex decomposition: PyBullet's VHACD through a client and a stdout redirect vs VHACD
  in process (vhacdx, through trimesh) vs CoACD: time, parts, and how far the parts stray
  from the mesh (volume inside the parts but outside the mesh, and the reverse);
- rotations: the hand-written quaternion / axis-angle code vs scipy's Rotation (same matrices).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import platform
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np
import torch
import trimesh

os.environ.setdefault("COTO_HOME", tempfile.mkdtemp(prefix="coto-bench-libs-"))


def fps_torch_loop(points: torch.Tensor, k: int, start: int = 0) -> torch.Tensor:
    """The FPS the SDK had before fpsample (kept here only to measure against)."""
    chosen = torch.empty(k, dtype=torch.long)
    dist = torch.full((points.shape[0],), float("inf"), dtype=points.dtype)
    idx = start
    for i in range(k):
        chosen[i] = idx
        dist = torch.minimum(dist, ((points - points[idx]) ** 2).sum(-1))
        idx = int(torch.argmax(dist))
    return chosen


def bench_fps() -> list[dict]:
    from cotograsp_sdk.ops.sampling import farthest_point_sampling

    rng = np.random.default_rng(0)
    rows = []
    for n, k in ((20_000, 2048), (100_000, 2048), (50_000, 1024)):
        P = torch.tensor(rng.random((n, 3)), dtype=torch.float32)
        t = time.perf_counter()
        a = fps_torch_loop(P, k)
        before = time.perf_counter() - t
        t = time.perf_counter()
        b = farthest_point_sampling(P, k)
        after = time.perf_counter() - t
        rows.append({"points": n, "k": k, "before_s": round(before, 4), "after_s": round(after, 4),
                     "speedup": round(before / after, 2), "same_indices": bool(torch.equal(a, b))})
        print("fps", rows[-1])
    return rows


def bench_sdf(refs) -> list[dict]:
    import igl

    from cotograsp_sdk.objects.geometry import ObjectGeometry

    rng = np.random.default_rng(0)
    rows = []
    for ref in refs:
        obj = ref.load()
        mesh = obj.mesh
        lo, hi = mesh.bounds
        pts = rng.uniform(lo - 0.01, hi + 0.01, (10_000, 3))
        _, dist, _ = trimesh.proximity.closest_point(mesh, pts)
        w = igl.winding_number(np.asarray(mesh.vertices, float), np.asarray(mesh.faces, np.int64), pts)
        exact = np.where(w > 0.5, -dist, dist)
        parity = -trimesh.proximity.signed_distance(mesh, pts)  # trimesh: positive inside
        row = {"object": ref.name, "watertight": bool(mesh.is_watertight), "faces": int(len(mesh.faces))}
        for label, sign in (("before", "parity"), ("after", "winding")):
            t = time.perf_counter()
            geo = ObjectGeometry(obj, use_cache=False, inside_test=sign)
            row[f"{label}_build_s"] = round(time.perf_counter() - t, 3)
            g = geo.signed_distance(torch.tensor(pts, dtype=torch.float32)).numpy()
            err, err_parity = np.abs(g - exact) * 1e3, np.abs(g - parity) * 1e3
            row[f"{label}_p99_mm"], row[f"{label}_max_mm"] = round(float(np.percentile(err, 99)), 3), round(float(err.max()), 3)
            row[f"{label}_vs_trimesh_p99_mm"] = round(float(np.percentile(err_parity, 99)), 3)
            row[f"{label}_vs_trimesh_max_mm"] = round(float(err_parity.max()), 3)
        rows.append(row)
        print("sdf", row)
    return rows


@contextlib.contextmanager
def _quiet():
    import sys

    sys.stdout.flush()
    saved, devnull = os.dup(1), os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    try:
        yield
    finally:
        os.dup2(saved, 1)
        os.close(devnull)
        os.close(saved)


def _pybullet_vhacd(mesh: trimesh.Trimesh) -> list[trimesh.Trimesh]:
    import pybullet as p

    folder = Path(tempfile.mkdtemp(prefix="coto-vhacd-"))
    mesh.export(folder / "in.obj")
    client = p.connect(p.DIRECT)
    with _quiet():
        p.vhacd(str(folder / "in.obj"), str(folder / "out.obj"), str(folder / "log.txt"), physicsClientId=client)
    p.disconnect(client)
    return trimesh.load(folder / "out.obj", force="mesh", process=False).split(only_watertight=False)


def _coacd(mesh: trimesh.Trimesh) -> list[trimesh.Trimesh]:
    import coacd

    coacd.set_log_level("error")
    parts = coacd.run_coacd(coacd.Mesh(mesh.vertices, mesh.faces))
    return [trimesh.Trimesh(v, f) for v, f in parts]


def _vhacdx(mesh: trimesh.Trimesh) -> list[trimesh.Trimesh]:
    return mesh.convex_decomposition()


#: Cells per axis of the volume comparison grid; CoACD (tens of seconds per mesh here) runs on
#: the first COACD_OBJECTS objects only.
GRID, COACD_OBJECTS = 48, 4


def bench_decomposition(refs) -> list[dict]:
    import igl
    from scipy.spatial import ConvexHull, QhullError

    rows = []
    for n, ref in enumerate(refs):
        mesh = ref.load().mesh
        lo, hi = mesh.bounds[0] - 0.005, mesh.bounds[1] + 0.005
        # Cell centres (not nodes), so no sample lies exactly on a box face.
        edges = [np.linspace(lo[i], hi[i], GRID + 1) for i in range(3)]
        g = np.stack(np.meshgrid(*[(e[:-1] + e[1:]) / 2 for e in edges], indexing="ij"), -1).reshape(-1, 3)
        cell = float(np.prod((hi - lo) / GRID))
        inside_mesh = igl.fast_winding_number(np.asarray(mesh.vertices, float), np.asarray(mesh.faces, np.int64), g) > 0.5
        row = {"object": ref.name, "mesh_volume_cm3": round(float(inside_mesh.sum() * cell * 1e6), 2)}
        methods = [("pybullet_vhacd", _pybullet_vhacd), ("vhacdx", _vhacdx)] + ([("coacd", _coacd)] if n < COACD_OBJECTS else [])
        for name, fn in methods:
            t = time.perf_counter()
            parts = fn(mesh)
            dt = time.perf_counter() - t
            inside_parts = np.zeros(len(g), bool)
            for part in parts:
                try:
                    eq = ConvexHull(part.vertices).equations
                except (QhullError, ValueError):  # a flat or tiny part holds no volume
                    continue
                inside_parts |= (g @ eq[:, :3].T + eq[:, 3] <= 0).all(1)
            row[name] = {"seconds": round(dt, 3), "parts": len(parts),
                         "outside_mesh_cm3": round(float((inside_parts & ~inside_mesh).sum() * cell * 1e6), 2),
                         "missed_mesh_cm3": round(float((inside_mesh & ~inside_parts).sum() * cell * 1e6), 2)}
        rows.append(row)
        print("decomposition", row)
    return rows


def bench_rotations() -> dict:
    from scipy.spatial.transform import Rotation

    from cotograsp_sdk.synthesis.pose_sampling import random_rotation

    def old_random_rotation(rng):
        q = rng.normal(size=4)
        w, x, y, z = q / np.linalg.norm(q)
        return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                         [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                         [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])

    n = 20_000
    r1, r2 = np.random.default_rng(1), np.random.default_rng(1)
    t = time.perf_counter()
    old = [old_random_rotation(r1) for _ in range(n)]
    before = time.perf_counter() - t
    t = time.perf_counter()
    new = [random_rotation(r2) for _ in range(n)]
    after = time.perf_counter() - t
    diff = max(float(np.abs(a - b).max()) for a, b in zip(old, new))
    assert Rotation.from_matrix(new[0]).magnitude() >= 0
    return {"random_rotation_calls": n, "before_us_per_call": round(before / n * 1e6, 2),
            "after_us_per_call": round(after / n * 1e6, 2), "max_abs_difference": diff}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--objects", type=int, default=10, help="first N dev objects")
    ap.add_argument("--out", default="benchmarks/results/libraries.json")
    ap.add_argument("--only", choices=["fps", "rotations", "sdf_inside_test", "convex_decomposition"],
                    help="rerun one part; the others are kept from --out")
    args = ap.parse_args()
    from cotograsp_sdk.io import atomic_write_json
    from cotograsp_sdk.objects.sets import object_set

    refs = object_set("dev")[: args.objects]
    parts = {"fps": bench_fps, "rotations": bench_rotations, "sdf_inside_test": lambda: bench_sdf(refs),
             "convex_decomposition": lambda: bench_decomposition(refs)}
    out = Path(args.out)
    report = json.loads(out.read_text()) if args.only and out.is_file() else {}
    report.update({"benchmark": "libraries",
                   "machine": {"cpu_count": os.cpu_count(), "platform": platform.platform(), "torch": torch.__version__},
                   "commit": subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()})
    for name, run in parts.items():
        if args.only in (None, name):
            report[name] = run()
    atomic_write_json(out, report)


if __name__ == "__main__":
    main()
