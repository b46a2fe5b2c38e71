"""`coto grasp`: synthesise grasps of an object with a requested contact topology."""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
import torch

from cotograsp_sdk.errors import CotoError
from cotograsp_sdk.grasp_file import write_grasp_file
from cotograsp_sdk.io import ensure_writable
from cotograsp_sdk.hand import load_hand
from cotograsp_sdk.objects.loading import load_object
from cotograsp_sdk.objects.sets import object_set
from cotograsp_sdk.physics.protocol import PROTOCOLS
from cotograsp_sdk.synthesis.pipeline import GraspSynthesizer, Options, grasp_record_header


#: --num above this shows a progress bar (a handful of grasps finish before one would help).
PROGRESS_BAR_FROM = 4


def register(sub) -> None:
    p = sub.add_parser("grasp", help="synthesise grasps with a requested contact topology")
    p.add_argument("--hand", required=True)
    p.add_argument("--topology", required=True, help="M3, m3 or a Feix number like F24")
    p.add_argument("--object", help="mesh, object URDF or point cloud (default: the bundled mug)")
    p.add_argument("--scale", type=float, help="multiply the object's coordinates by this")
    p.add_argument("--size", type=float, help="rescale the object so its largest extent is this (m)")
    p.add_argument("--num", type=int, default=1, help="grasps to synthesise")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default="grasps.json", help="grasp JSON (an .npz with the arrays is written beside it)")
    p.add_argument("--render", help="PNG of the first grasp from a few viewpoints")
    p.add_argument("--sim", action="store_true", help="run the PyBullet physics check on each grasp (--protocol)")
    p.add_argument("--protocol", default="cotograsp", choices=sorted(PROTOCOLS), help="physics-check preset for --sim")
    p.add_argument("--no-label-check", action="store_true", help="ablation: skip the label-consistency check")
    p.add_argument("--no-force-closure", action="store_true", help="ablation: skip the force-closure check")
    p.add_argument("--no-final-check", action="store_true",
                   help="keep optimised grasps even when they do not read as the requested topology or penetrate > 5 mm")
    p.add_argument("--no-pose-refinement", action="store_true", help="optimise the joints only, not the object pose")
    p.add_argument("--pose-budget", type=int, default=10, help="poses tried per requested grasp")
    p.add_argument("--weights", help="network checkpoint (default: the hand's shipped one)")
    p.add_argument("--resample-budget", type=int, default=20, help="network samples per pose (paper: 20)")
    p.set_defaults(func=cmd_grasp)


def cmd_grasp(args) -> int:
    if args.num < 1:
        raise CotoError(f"--num must be at least 1, got {args.num}")
    out = Path(args.out)
    if out.exists() and out.is_dir():
        raise CotoError(f"--out {out} is a folder; give a file name like grasps.json")
    ensure_writable(out)
    if args.render:
        ensure_writable(args.render)
    hand = load_hand(args.hand)
    if args.object:
        obj = load_object(args.object, scale=args.scale, target_size_m=args.size)
    else:
        obj = object_set("default")[0].load()
    synth = GraspSynthesizer(hand, args.weights, options=Options(label_check=not args.no_label_check,
                                                   force_closure=not args.no_force_closure,
                                                   resample_budget=args.resample_budget,
                                                   pose_budget=args.pose_budget,
                                                   final_check=not args.no_final_check,
                                                   refine_pose=not args.no_pose_refinement))
    synth.predictor.topologies.get(args.topology)  # unknown/unsupported topology fails before any work
    t0 = time.perf_counter()
    bar = None
    if args.num > PROGRESS_BAR_FROM:
        from tqdm import tqdm

        bar = tqdm(total=args.num, desc="grasps", unit="grasp", file=sys.stderr)
    try:
        result = synth.run(obj, args.topology, num=args.num, seed=args.seed,
                           progress=(lambda found, num: bar.update(found - bar.n)) if bar else None)
    finally:
        if bar is not None:
            bar.close()
    wall = time.perf_counter() - t0
    header = grasp_record_header(hand, obj, synth, args.seed, args.num, args.topology, result, wall)
    if args.sim:  # in this process: the hand and object are already loaded
        from cotograsp_sdk.objects.geometry import ObjectGeometry
        from cotograsp_sdk.physics.protocol import protocol
        from cotograsp_sdk.physics.simulate import HandSimulator, simulate_record

        sim, geo = HandSimulator(hand), ObjectGeometry(obj)
        for g in result["grasps"]:
            g.setdefault("simulation", {})[args.protocol] = simulate_record(sim, obj, geo, g, protocol(args.protocol))
        sim.close()
    write_grasp_file(out, {**header, "grasps": result["grasps"]})
    _write_npz(out.with_suffix(".npz"), hand, result["grasps"])
    for i, g in enumerate(result["grasps"]):
        r = g["recognition"]
        print(f"grasp {i}: recognised {r['label']} (score {r['score']:.2f}, zones {r['observed_zones']}), "
              f"E_dist {g['energy']['dist']:.2e}, max penetration {g['max_penetration_mm']:.1f} mm, resamples {g['resamples']}"
              + (f", physics: {'held' if g['simulation'][args.protocol]['success'] else 'failed'} "
                 f"({g['simulation'][args.protocol]['reason']})" if args.sim else ""))
    t = header["timings_s"]
    print(f"{len(result['grasps'])}/{args.num} grasps of {obj.path.name} with {result['topology']} on {hand.name} in "
          f"{wall:.2f} s ({t['per_grasp_excluding_preprocessing']:.3f} s per grasp after {t['object_preprocessing']:.2f} s "
          f"object preprocessing) -> {out}")
    if len(result["grasps"]) < args.num:
        print(f"warning: only {len(result['grasps'])} of {args.num} grasps found within the budget", file=sys.stderr)
    if args.render:
        _render(args.render, hand, obj, result["grasps"][0])
        print(f"wrote {args.render}")
    return 0


def _write_npz(path: Path, hand, grasps: list[dict]) -> None:
    from cotograsp_sdk.io import atomic_write

    arrays = {
        "joints": np.array([[g["joints"][j] for j in hand.spec.joints] for g in grasps]),
        "squeezed_joints": np.array([[g["squeezed_joints"][j] for j in hand.spec.joints] for g in grasps]),
        "T_palm_object": np.array([g["T_palm_object"] for g in grasps]),
        "T_palm_object_approach": np.array([g["T_palm_object_approach"] for g in grasps]),
        "joint_names": np.array(hand.spec.joints),
    }

    def write(tmp: str) -> None:
        with open(tmp, "wb") as f:
            np.savez(f, **arrays)

    atomic_write(path, write)


def _render(path: str, hand, obj, g: dict) -> None:
    from cotograsp_sdk.viz import render_grasp

    q = torch.tensor([[g["joints"][j] for j in hand.spec.joints]], dtype=torch.float32)
    with torch.no_grad():
        H = hand.handprint.at(hand.model, q)[0, :, :3].numpy()
    pts, _ = obj.surface_samples(3000)
    T = np.asarray(g["T_palm_object"]) @ obj.T_original_centred
    P = pts @ T[:3, :3].T + T[:3, 3]
    r = g["recognition"]
    render_grasp(path, f"{hand.name} {g['requested_topology']} on {obj.path.name}: recognised {r['label']} "
                 f"(score {r['score']:.2f}), zones in contact {r['observed_zones']}", H, hand.handprint.zone.numpy(), P)
