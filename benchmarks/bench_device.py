"""Device benchmark: the network and the optimiser, the two stages `--device` moves, timed on
each device on the same inputs, without PyBullet (so it runs where no pybullet wheel exists).

    .venv/bin/python benchmarks/bench_device.py [--hand allegro] [--devices cpu,cuda] [--out benchmarks/results/device.json]

Per case (bench_speed.py's CASES: a precision, a power and a palm grasp): the pipeline's own
candidates (pose sampler, network, label and force-closure checks, on the CPU) for `--num` 1
and 16 (6 and 96 candidates, 12 and 192 optimiser rows with the two starts), then on each
device: the network's 20 draws of one pose (encode, decode, labels back on the CPU), and one
optimisation of the rows as synthesis runs it (synthesis/energy.py), each the median of
`--repeats` after a warm-up. The optimised joints on each device are compared with the CPU's:
float rounding differs between devices, so they agree closely but not to the bit.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import subprocess
import time
from pathlib import Path

import numpy as np
import torch

from bench_speed import CASES

#: Grasps asked for per case: the optimiser's batch is 6 candidates per grasp, 2 starts each.
NUMS = (1, 16)


def _timed(fn, repeats: int, device: torch.device) -> tuple[float, object]:
    """Median wall seconds of fn() over `repeats` runs after one warm-up, and its last result."""
    out = fn()
    times = []
    for _ in range(repeats):
        if device.type == "cuda":
            torch.cuda.synchronize(device)
        t = time.perf_counter()
        out = fn()
        if device.type == "cuda":
            torch.cuda.synchronize(device)
        times.append(time.perf_counter() - t)
    return statistics.median(times), out


def case_rows(hand_name: str, devices: list[torch.device], repeats: int) -> list[dict]:
    from cotograsp_sdk.hand import load_hand
    from cotograsp_sdk.network.inference import ContactPredictor
    from cotograsp_sdk.objects.geometry import ObjectGeometry
    from cotograsp_sdk.objects.sets import object_set
    from cotograsp_sdk.synthesis.energy import ContactTargets, GraspEnergy
    from cotograsp_sdk.synthesis.pipeline import CANDIDATES_PER_GRASP, HULL_SAMPLES, OBJECT_CLOUD_POINTS, GraspSynthesizer
    from cotograsp_sdk.synthesis.pose_sampling import PoseSampler
    from cotograsp_sdk.synthesis.stats import Stats
    from cotograsp_sdk.zones import NUM_CLASSES

    hand = load_hand(hand_name)
    synth = GraspSynthesizer(hand)  # the CPU pipeline: its candidates are every device's input
    predictors = {d: ContactPredictor(hand, None, d) for d in devices}
    refs = {r.name: r for r in object_set("dev")}
    rows = []
    for name, topology, group in CASES:
        obj = refs[name].load()
        geo = ObjectGeometry(obj)
        topo = hand.topology(topology)
        cloud_p, cloud_n = geo.surface_samples(OBJECT_CLOUD_POINTS, seed=0)
        hp, hf = geo.hull.sample(HULL_SAMPLES, return_index=True, seed=0)
        sampler = PoseSampler(hand, 0)
        gen, rng = torch.Generator().manual_seed(0), np.random.default_rng(0)
        for num in NUMS:
            want = num * CANDIDATES_PER_GRASP
            accepted, _ = synth._candidates(want, want * 20, topo, sampler, geo, obj, cloud_p, cloud_n, hp,
                                            geo.hull.face_normals[hf], gen, rng, Stats())
            B = len(accepted)
            T_po = torch.tensor(np.stack([a["T_palm_objectcentred"] for a in accepted]), dtype=torch.float32)
            R, tr = T_po[0, :3, :3], T_po[0, :3, 3]
            pts, nrm = cloud_p @ R.T + tr, cloud_n @ R.T  # the first candidate's pose, palm frame
            targets = ContactTargets.from_lists([a["targets"] for a in accepted])
            active = torch.zeros(B, NUM_CLASSES, dtype=torch.bool)
            active[:, sorted(topo.zones)] = True
            rows_of = torch.arange(B).repeat(len(synth.options.starts))
            q0 = torch.stack([hand.model.pose(s) for s in synth.options.starts for _ in range(B)])
            row = {"hand": hand_name, "object": name, "topology": topology, "group": group, "num": num,
                   "candidates": B, "optimiser_rows": len(rows_of), "devices": {}}
            q_cpu = None
            for d in devices:
                pred = predictors[d]

                def network():
                    draws = pred.draws(pts, nrm, topo.id, synth.options.resample_budget, torch.Generator().manual_seed(0))
                    return [draws.labels(s) for s in range(len(draws))]

                energy = GraspEnergy(hand.on(d), geo.on(d), whole_surface=True, touch=True, sliced_spen=True)
                inputs = (q0.to(d), T_po[rows_of].to(d), targets.select(rows_of).to(d), active[rows_of].to(d))

                def optimise():
                    return energy.optimise(*inputs)

                net_s, labels = _timed(network, repeats, d)
                opt_s, (q, _, _, iters) = _timed(optimise, repeats, d)
                q = q.cpu()
                if q_cpu is None:
                    q_cpu, labels_cpu = q, labels
                entry = {"network_s_per_pose": round(net_s, 4), "optimisation_s": round(opt_s, 4),
                         "optimisation_s_per_grasp": round(opt_s / num, 4), "iterations": iters,
                         "joints_max_abs_diff_rad_vs_first": round(float((q - q_cpu).abs().max()), 6),
                         "draw_labels_equal_to_first": sum(bool(torch.equal(a, b)) for a, b in zip(labels, labels_cpu))}
                row["devices"][str(d)] = entry
            rows.append(row)
            print(row, flush=True)
    return rows


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--hand", default="allegro")
    ap.add_argument("--devices", default="cpu,cuda", help="comma-separated; the first is the reference")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--out", default="benchmarks/results/device.json")
    args = ap.parse_args()
    from cotograsp_sdk.device import torch_device
    from cotograsp_sdk.io import atomic_write_json

    devices = [torch_device(d.strip(), "--devices") for d in args.devices.split(",")]
    torch.set_num_threads(os.cpu_count() or 1)
    rows = case_rows(args.hand, devices, args.repeats)
    gpus = [torch.cuda.get_device_name(i) for i in range(torch.cuda.device_count())] if torch.cuda.is_available() else []
    atomic_write_json(Path(args.out), {
        "benchmark": "device",
        "machine": {"cpu_count": os.cpu_count(), "platform": platform.platform(), "torch": torch.__version__,
                    "gpus": gpus},
        "commit": subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip(),
        "cases": rows,
    })
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
