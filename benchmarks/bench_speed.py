"""Speed benchmark: seconds per grasp by stage as --num grows, and `coto dataset` throughput.

    .venv/bin/python benchmarks/bench_speed.py [--hand allegro] [--nums 1,4,16,64] [--repeats 3] [--devices cpu,cuda] [--out benchmarks/results/speed.json]

Per case (a fixed dev object and topology: a precision, a power and a palm grasp) and per
`--num`: wall seconds of `GraspSynthesizer.run` in one process with all cores (the median of
`--repeats` runs with the same seed, so of the same grasps), grasps found /
requested, and the seconds of each stage (Stats.timings_s) per found grasp, so speed is never
bought with fewer grasps; with `--devices cpu,cuda`, each case on each device in the same
process (the network and the optimiser on the device: synthesis/options.py `device`). The object's geometry is built (and cached) before the clock starts:
first-use preprocessing is benchmarks/bench_objects.py's figure. Then `coto dataset` on three
primitive objects x two topologies with 1 and 2 workers: tasks and grasps per second, from a
fresh output folder. Writes JSON and a plot of s/grasp against --num (docs/speed_scaling.png).
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import tempfile
import time
from pathlib import Path

#: (object in the dev set, topology, group): chosen because each finds grasps on Allegro in the
#: dev bench, so the figures are about speed, not about searches that fail.
CASES = (("mug", "M3", "precision"), ("duck", "M21", "power"), ("random_001", "M9", "palm"))
DEFAULT_NUMS = "1,4,16"


def synthesis_rows(hand_name: str, nums: list[int], repeats: int, device: str = "cpu") -> list[dict]:
    import torch

    from cotograsp_sdk.hand import load_hand
    from cotograsp_sdk.objects.geometry import ObjectGeometry
    from cotograsp_sdk.objects.sets import object_set
    from cotograsp_sdk.synthesis.options import SynthesisOptions
    from cotograsp_sdk.synthesis.pipeline import GraspSynthesizer, NoGraspFound

    torch.set_num_threads(os.cpu_count() or 1)
    hand = load_hand(hand_name)
    synth = GraspSynthesizer(hand, options=SynthesisOptions(device=device))
    refs = {r.name: r for r in object_set("dev")}
    rows = []
    for name, topology, group in CASES:
        obj = refs[name].load()
        geo = ObjectGeometry(obj)
        geo.physics_depth_grid  # preprocessing done before the clock (bench_objects.py times it)
        synth.run(obj, topology, num=1, seed=99, geometry=geo)  # warm: per-topology sub-workspaces, torch kernels
        for num in nums:
            runs = []  # (wall seconds, found, stats): the same seed each time, so the same grasps
            for _ in range(repeats):
                t = time.perf_counter()
                try:
                    res = synth.run(obj, topology, num=num, seed=0, geometry=geo)
                    found, stats = len(res.grasps), res.stats
                except NoGraspFound as err:
                    found, stats = 0, err.stats
                runs.append((time.perf_counter() - t, found, stats))
            wall, found, stats = sorted(runs, key=lambda r: r[0])[len(runs) // 2]  # the median run
            row = {"hand": hand_name, "device": device, "object": name, "topology": topology, "group": group, "num": num, "found": found,
                   "wall_s": round(wall, 3), "wall_s_runs": [round(r[0], 3) for r in runs],
                   "s_per_found_grasp": round(wall / max(found, 1), 3), "poses": stats.poses,
                   "stage_s_per_found_grasp": {k: round(v / max(found, 1), 3) for k, v in stats.timings_s.items()}}
            rows.append(row)
            print(row, flush=True)
    return rows


def dataset_rows(hand_name: str) -> list[dict]:
    import trimesh

    from cotograsp_sdk.dataset.run import run_dataset

    objects = Path(tempfile.mkdtemp(prefix="coto-speed-objs-"))
    trimesh.creation.icosphere(subdivisions=3, radius=0.03).export(objects / "ball.stl")
    trimesh.creation.box(extents=(0.05, 0.04, 0.06)).export(objects / "block.stl")
    trimesh.creation.cylinder(radius=0.025, height=0.08).export(objects / "can.stl")
    rows = []
    for workers in (1, 2):
        out = Path(tempfile.mkdtemp(prefix=f"coto-speed-ds{workers}-"))
        t = time.perf_counter()
        s = run_dataset(hand_name, str(objects), "M3,M21", 2, out, backend="local", workers=workers, progress=False)
        wall = time.perf_counter() - t
        rows.append({"workers": workers, "tasks": s["tasks"], "grasps": s["grasps"], "wall_s": round(wall, 2),
                     "tasks_per_s": round(s["tasks"] / wall, 4), "grasps_per_s": round(s["grasps"] / wall, 4)})
        print(rows[-1], flush=True)
    return rows


def plot(rows: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    devices = sorted({r["device"] for r in rows})
    for name, topology, group in CASES:
        for device in devices:
            mine = [r for r in rows if r["object"] == name and r["topology"] == topology and r["device"] == device]
            label = f"{topology} {name} ({group})" + (f", {device}" if len(devices) > 1 else "")
            ax.plot([r["num"] for r in mine], [r["s_per_found_grasp"] for r in mine], "o-" if device == "cpu" else "s--",
                    label=label)
    ax.set_xscale("log", base=2)
    ax.set_xlabel("--num (grasps requested)")
    ax.set_ylabel("seconds per found grasp")
    ax.axhline(0.25, color="grey", ls="--", lw=0.8, label="target, amortised (0.25 s)")
    ax.set_title(f"{rows[0]['hand']}: synthesis time per grasp, {os.cpu_count()} CPU cores"
                 + (f" and {', '.join(d for d in devices if d != 'cpu')}" if len(devices) > 1 else ""))
    ax.legend(fontsize=8)
    fig.tight_layout()
    from cotograsp_sdk.io import atomic_write

    atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=110, format="png"))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--hand", default="allegro")
    ap.add_argument("--nums", default=DEFAULT_NUMS)
    ap.add_argument("--repeats", type=int, default=3, help="runs per case and --num; the median is reported "
                    "(this machine's speed drifts by a third between runs)")
    ap.add_argument("--devices", default="cpu", help="comma-separated: cpu, cuda, cuda:N (each case on each)")
    ap.add_argument("--no-dataset", action="store_true")
    ap.add_argument("--out", default="benchmarks/results/speed.json")
    ap.add_argument("--plot", default="docs/speed_scaling.png")
    args = ap.parse_args()
    import torch

    from cotograsp_sdk.io import atomic_write_json

    from cotograsp_sdk.device import torch_device

    nums = [int(n) for n in args.nums.split(",")]
    devices = [d.strip() for d in args.devices.split(",")]
    for d in devices:
        torch_device(d, "--devices")  # every name valid and its GPU present before the first run
    rows = [r for d in devices for r in synthesis_rows(args.hand, nums, args.repeats, d)]
    gpus = [torch.cuda.get_device_name(i) for i in range(torch.cuda.device_count())] if torch.cuda.is_available() else []
    report = {
        "benchmark": "speed",
        "machine": {"cpu_count": os.cpu_count(), "platform": platform.platform(), "torch": torch.__version__,
                    "gpus": gpus},
        "commit": subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip(),
        "synthesis": rows,
        "dataset": [] if args.no_dataset else dataset_rows(args.hand),
    }
    atomic_write_json(Path(args.out), report)
    if args.plot:
        plot(rows, Path(args.plot))
    print(f"wrote {args.out}" + (f" and {args.plot}" if args.plot else ""))


if __name__ == "__main__":
    main()
