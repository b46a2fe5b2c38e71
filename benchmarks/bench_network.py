"""Network benchmark, per hand: speed, memory, checkpoint size, and the open question:
does the network trained on the hand's own surface put the right zones on real objects?

    .venv/bin/python benchmarks/bench_network.py [--hands allegro,shadow] [--objects 20] [--out ...]

Object probe (a proxy until pose sampling exists): each of the first `--objects` dev
objects is centred at the hand's pose-sampling workspace centre (from its YAML) with a
random rotation; for every topology of the hand, 4 draws of z; we report the share of
predictions that pass the label-consistency check (predicted zone set vs the template's,
at most one difference) and how many zones are predicted, next to the same numbers on
held-out hand configurations (the training domain).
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
import time
from pathlib import Path

import numpy as np
import torch

SAMPLES_PER_TOPOLOGY = 4


def _random_rotation(rng: np.random.Generator) -> np.ndarray:
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def measure_speed(hand_name: str, mode: str) -> dict:
    from cotograsp_sdk.hand import load_hand
    from cotograsp_sdk.network.inference import ContactPredictor
    from cotograsp_sdk.network.model import elbo_loss
    from cotograsp_sdk.network.data import HandDataset

    hand = load_hand(hand_name)
    pred = ContactPredictor(hand)
    cfg = pred.cfg
    out = {}
    if mode == "inference":
        pts = torch.randn(4000, 3) * 0.03 + torch.tensor(hand.spec.pose_sampling.workspace_centre_m)
        nrm = torch.nn.functional.normalize(torch.randn(4000, 3), dim=-1)
        for batch in (1, 16):
            pred.predict(pts, nrm, ["M3"], num_samples=batch)
            ts = []
            for _ in range(5):
                t = time.perf_counter()
                pred.predict(pts, nrm, ["M3"], num_samples=batch)
                ts.append(time.perf_counter() - t)
            out[f"forward_ms_per_sample_batch{batch}"] = round(statistics.median(ts) / batch * 1e3, 2)
    else:
        model = pred.model
        model.train()
        data = HandDataset(hand, pred.workspace, cfg, 256, 8)
        opt = torch.optim.AdamW(model.parameters(), lr=1e-6)
        steps, t = 5, time.perf_counter()
        for s in range(steps):
            points, slots, labels = data.train_batch(s)
            logits, mu, lv = model(points, slots, pred.workspace, labels)
            loss, _ = elbo_loss(logits, labels, mu, lv, cfg)
            opt.zero_grad()
            loss.backward()
            opt.step()
        out["train_samples_per_s"] = round(steps * cfg.batch_size / (time.perf_counter() - t), 2)
    out[f"peak_rss_mb_{mode}"] = round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1)
    return out


def probe(hand_name: str, num_objects: int) -> dict:
    from cotograsp_sdk.hand import load_hand
    from cotograsp_sdk.network.data import HandDataset
    from cotograsp_sdk.network.evaluate import evaluate, label_consistent, zone_set
    from cotograsp_sdk.network.inference import ContactPredictor
    from cotograsp_sdk.objects.sets import object_set

    hand = load_hand(hand_name)
    pred = ContactPredictor(hand)
    topo = [t.id for t in pred.topologies.valid]
    rng = np.random.default_rng(0)
    gen = torch.Generator().manual_seed(0)
    centre = np.asarray(hand.spec.pose_sampling.workspace_centre_m)
    passed = total = 0
    zones_predicted, per_topology = [], {t: [0, 0] for t in topo}
    for ref in object_set("dev")[:num_objects]:
        obj = ref.load()
        pts, nrm = obj.surface_samples(4000, seed=0)
        R = _random_rotation(rng)
        p = torch.tensor(pts @ R.T + centre, dtype=torch.float32)
        n = torch.tensor(nrm @ R.T, dtype=torch.float32)
        out = pred.predict(p, n, topo, SAMPLES_PER_TOPOLOGY, gen)
        for ti, tid in enumerate(topo):
            template = set(pred.topologies.get(tid).zones)
            for s in range(SAMPLES_PER_TOPOLOGY):
                zs = zone_set(out.labels[ti, s])
                ok = label_consistent(zs, template)
                passed += ok
                total += 1
                per_topology[tid][0] += ok
                per_topology[tid][1] += 1
                zones_predicted.append(len(zs))
    data = HandDataset(hand, pred.workspace, pred.cfg, 16, 256)
    hand_metrics = evaluate(pred.model, data)
    return {
        "objects": num_objects, "topologies": len(topo), "samples_per_topology": SAMPLES_PER_TOPOLOGY,
        "object_label_consistency": round(passed / total, 4),
        "object_label_consistency_per_topology": {k: round(v[0] / v[1], 3) for k, v in per_topology.items()},
        "object_mean_zones_predicted": round(float(np.mean(zones_predicted)), 2),
        "object_no_contact_fraction": round(float(np.mean([z == 0 for z in zones_predicted])), 4),
        "hand_validation": hand_metrics,
    }


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--hands", default="allegro,shadow")
    ap.add_argument("--objects", type=int, default=20)
    ap.add_argument("--out", default="benchmarks/results/network.json")
    ap.add_argument("--_speed", nargs=2, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args._speed:
        print(json.dumps(measure_speed(*args._speed)))
        return
    from cotograsp_sdk.hand import load_hand
    from cotograsp_sdk.io import atomic_write_json

    results = []
    for name in args.hands.split(","):
        row = {"hand": name}
        for mode in ("inference", "training"):
            res = subprocess.run([sys.executable, __file__, "--_speed", name, mode], capture_output=True, text=True, check=True)
            row.update(json.loads(res.stdout.strip().splitlines()[-1]))
        ckpt = load_hand(name).embodiment.checkpoint_path
        meta = json.loads(ckpt.with_name("model.json").read_text())
        row.update({"checkpoint": os.path.relpath(ckpt, Path(__file__).resolve().parents[1]), "checkpoint_mb": round(ckpt.stat().st_size / 2**20, 2), "train_steps": meta["steps"],
                    "trained_validation": meta["validation"], "probe": probe(name, args.objects)})
        print(json.dumps(row))
        results.append(row)
    atomic_write_json(Path(args.out), {
        "benchmark": "network", "machine": {"cpu_count": os.cpu_count(), "platform": platform.platform(), "torch": torch.__version__},
        "commit": subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip(),
        "results": results})


if __name__ == "__main__":
    main()
