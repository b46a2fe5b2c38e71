"""Network benchmark, per hand: speed, memory, checkpoint size, and the open question:
does the network trained on the hand's own surface put the right zones on real objects?

    .venv/bin/python benchmarks/bench_network.py [--hands allegro,shadow] [--objects 20] [--out ...]

Object probe (`probe`): each of the first `--objects` dev objects placed by the pipeline's
own pose sampler for every topology of the hand; label consistency (predicted zone set vs
the template's, at most one difference) and the force-closure pass of the label-passed
contact sets, per topology and group, next to the held-out hand configurations (the
training domain). `--weights` probes another checkpoint of the hand (e.g. a training run's).
`--weights universal` probes the universal network (network/universal.py) on each hand.
`--probe-only` skips the speed measurements.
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


POSES_PER_TOPOLOGY = 2
#: Held-out hand configurations of the probe's hand-domain figures: ~50 per topology.
HAND_VALIDATION_CONFIGS = 1024


def probe(hand_name: str, num_objects: int, weights: str | None = None, poses: int = POSES_PER_TOPOLOGY) -> dict:
    """The object probe, as the pipeline sees objects: each dev object placed by the
    pipeline's own pose sampler for each topology (palm topologies on the hull, the others
    in the topology's sub-workspace), `poses` poses x SAMPLES_PER_TOPOLOGY draws of z.
    Per topology and group: label-consistency pass rate, and the force-closure pass of the
    label-passed contact sets (zone barycentres projected on the object, as the pipeline
    does), next to the same test on the no-network template contacts of the same poses."""
    from cotograsp_sdk.errors import CotoError
    from cotograsp_sdk.hand import load_hand
    from cotograsp_sdk.network.data import HandDataset
    from cotograsp_sdk.network.evaluate import evaluate, label_consistent, zone_set
    from cotograsp_sdk.objects.geometry import ObjectGeometry
    from cotograsp_sdk.objects.sets import object_set
    from cotograsp_sdk.synthesis.pipeline import HULL_SAMPLES, OBJECT_CLOUD_POINTS, GraspSynthesizer
    from cotograsp_sdk.synthesis.pose_sampling import PoseSampler
    from cotograsp_sdk.zones import PALM_ZONE_IDS

    from cotograsp_sdk.synthesis.options import SynthesisOptions

    hand = load_hand(hand_name)
    # FC is measured on the zones' barycentres (as in every probe row so far): the network's own
    # contacts, before the pipeline's stable-target choice improves them.
    synth = GraspSynthesizer(hand, weights, options=SynthesisOptions(stable_targets=False))
    rng = np.random.default_rng(0)
    pred = synth.predictor
    topologies = list(pred.topologies.valid)
    sampler = PoseSampler(hand, 0)
    gen = torch.Generator().manual_seed(0)
    rows = {t.id: {"group": t.template.group, "palm": bool(t.zones & PALM_ZONE_IDS), "predictions": 0, "label_passed": 0,
                   "fc_checked": 0, "fc_passed": 0, "template_fc_checked": 0, "template_fc_passed": 0, "no_pose": 0,
                   "zones_predicted": []} for t in topologies}
    for oi, ref in enumerate(object_set("dev")[:num_objects]):
        obj = ref.load()
        geo = ObjectGeometry(obj)
        cloud_p, cloud_n = geo.surface_samples(OBJECT_CLOUD_POINTS, seed=0)
        hp, hf = geo.hull.sample(HULL_SAMPLES, return_index=True, seed=oi)
        hull_n = geo.hull.face_normals[hf]
        sampler.reseed(oi)
        for topo in topologies:
            r = rows[topo.id]
            for _ in range(poses):
                try:
                    T_po = sampler.sample(frozenset(topo.zones), hp, hull_n, cloud_p.numpy())
                except CotoError:
                    r["no_pose"] += 1
                    continue
                R = torch.tensor(T_po[:3, :3], dtype=torch.float32)
                t = torch.tensor(T_po[:3, 3], dtype=torch.float32)
                out = pred.predict(cloud_p @ R.T + t, cloud_n @ R.T, [topo.id], SAMPLES_PER_TOPOLOGY, gen)
                for s in range(SAMPLES_PER_TOPOLOGY):
                    zs = zone_set(out.labels[0, s])
                    r["predictions"] += 1
                    r["zones_predicted"].append(len(zs))
                    if label_consistent(zs, set(topo.zones)):
                        r["label_passed"] += 1
                        targets, normals = synth._zone_targets(out.contacts(0, s), T_po, geo, rng)
                        r["fc_checked"] += 1
                        r["fc_passed"] += bool(targets) and synth._force_closure(targets, normals, obj)
                contacts = synth._template_contacts(set(topo.zones), T_po, geo)
                targets, normals = synth._zone_targets(contacts, T_po, geo, rng)
                r["template_fc_checked"] += 1
                r["template_fc_passed"] += bool(targets) and synth._force_closure(targets, normals, obj)

    def summary(selected: list[dict]) -> dict:
        tot = lambda k: sum(r[k] for r in selected)  # noqa: E731
        rate = lambda a, b: round(tot(a) / tot(b), 4) if tot(b) else None  # noqa: E731
        return {"predictions": tot("predictions"), "label_consistency": rate("label_passed", "predictions"),
                "fc_of_label_passed": rate("fc_passed", "fc_checked"),
                "template_fc": rate("template_fc_passed", "template_fc_checked"), "no_pose": tot("no_pose")}

    per_topology = {k: {**summary([r]), "group": r["group"], "palm": r["palm"],
                        "mean_zones_predicted": round(float(np.mean(r["zones_predicted"])), 2) if r["zones_predicted"] else None}
                    for k, r in rows.items()}
    groups = {g: summary([r for r in rows.values() if r["group"] == g]) for g in sorted({r["group"] for r in rows.values()})}
    groups["palm"] = summary([r for r in rows.values() if r["palm"]])
    groups["palm-free"] = summary([r for r in rows.values() if not r["palm"]])
    data = HandDataset(hand, pred.workspace, pred.cfg, 16, HAND_VALIDATION_CONFIGS)
    hand_metrics = evaluate(pred.model, data, frame=pred.frame)
    per_slot = hand_metrics.pop("label_consistency_per_slot", {})
    slot_of = {t.id: t.template.number - 1 for t in topologies}
    hand_groups = {}
    for name, members in [(g, [t for t in topologies if t.template.group == g]) for g in groups if g not in ("palm", "palm-free")] + \
            [("palm", [t for t in topologies if t.zones & PALM_ZONE_IDS]), ("palm-free", [t for t in topologies if not t.zones & PALM_ZONE_IDS])]:
        rates = [per_slot[slot_of[t.id]] for t in members if slot_of[t.id] in per_slot]
        hand_groups[name] = round(float(np.mean(rates)), 4) if rates else None
    hand_metrics["label_consistency_per_topology"] = {t.id: round(per_slot[slot_of[t.id]], 3) for t in topologies
                                                      if slot_of[t.id] in per_slot}
    hand_metrics["label_consistency_per_group"] = hand_groups
    return {
        "weights": os.path.relpath(pred.weights_path, Path(__file__).resolve().parents[1]),
        "objects": num_objects, "topologies": len(topologies), "poses_per_topology": poses,
        "samples_per_pose": SAMPLES_PER_TOPOLOGY, "placement": "pipeline pose sampler",
        "all": summary(list(rows.values())), "groups": groups, "per_topology": per_topology,
        "hand_validation": hand_metrics,
    }


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--hands", default="allegro,shadow")
    ap.add_argument("--objects", type=int, default=25, help="first N dev objects (the dev set has 25)")
    ap.add_argument("--poses", type=int, default=POSES_PER_TOPOLOGY, help="pose-sampler poses per object and topology")
    ap.add_argument("--weights", help="probe this checkpoint instead of the shipped one (one hand only), or "
                    "'universal': the universal network, on every --hands")
    ap.add_argument("--probe-only", action="store_true", help="skip the speed measurements")
    ap.add_argument("--out", default="benchmarks/results/network/network.json")
    ap.add_argument("--_speed", nargs=2, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args._speed:
        print(json.dumps(measure_speed(*args._speed)))
        return
    from cotograsp_sdk.hand import load_hand
    from cotograsp_sdk.io import atomic_write_json

    hands = args.hands.split(",")
    if args.weights and args.weights != "universal" and len(hands) != 1:
        ap.error("--weights needs exactly one --hands (or is 'universal')")
    from cotograsp_sdk.network.inference import checkpoint_for
    results = []
    for name in hands:
        row = {"hand": name}
        if not args.probe_only:
            for mode in ("inference", "training"):
                res = subprocess.run([sys.executable, __file__, "--_speed", name, mode], capture_output=True, text=True, check=True)
                row.update(json.loads(res.stdout.strip().splitlines()[-1]))
        ckpt = checkpoint_for(load_hand(name), args.weights)
        meta = json.loads(ckpt.with_name("model.json").read_text())
        row.update({"checkpoint": os.path.relpath(ckpt.resolve(), Path(__file__).resolve().parents[1]),
                    "checkpoint_mb": round(ckpt.stat().st_size / 2**20, 2), "train_steps": meta["steps"],
                    "samples_seen": meta.get("samples_seen", meta["steps"] * meta["config"]["batch_size"]),
                    "trained_validation": meta["validation"], "probe": probe(name, args.objects, args.weights, args.poses)})
        print(json.dumps(row))
        results.append(row)
    atomic_write_json(Path(args.out), {
        "benchmark": "network", "machine": {"cpu_count": os.cpu_count(), "platform": platform.platform(), "torch": torch.__version__},
        "commit": subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip(),
        "results": results})


if __name__ == "__main__":
    main()
