"""`coto grasp`: synthesise grasps of an object with a requested contact topology."""

from __future__ import annotations

import sys
import time
from pathlib import Path

from cotograsp_sdk.errors import CotoError
from cotograsp_sdk.objects.sets import OBJECT_FORMS
from cotograsp_sdk.render.styles import STYLES
from cotograsp_sdk.synthesis.options import SynthesisOptions
from cotograsp_cli.common import COMMAND_HELP, add_device_flag, add_json_flag, add_protocol_flag, option_default, option_help, print_json

#: --num above this shows a progress bar (a handful of grasps finish before one would help).
PROGRESS_BAR_FROM = 4
#: Switches of SynthesisOptions, on by default, and the CLI flag that turns each off.
SWITCHES = {"label_check": "--no-label-check", "force_closure": "--no-force-closure",
            "final_check": "--no-final-check", "refine_pose": "--no-pose-refinement",
            "stable_targets": "--no-stable-targets", "rank_by_balance": "--no-balance-ranking",
            "touch_energy": "--no-touch-energy", "whole_surface_penetration": "--handprint-penetration",
            "sliced_self_penetration": "--centroid-self-penetration", "closing_check": "--no-closing-check"}
#: Options of SynthesisOptions, off by default, that the CLI turns on.
ENABLERS = {"wrench_energy": "--wrench-energy", "rank_by_closure": "--closure-ranking",
            "rank_by_reach": "--reach-ranking", "rank_by_closing_balance": "--closing-balance-ranking",
            "opposition_poses": "--opposition-poses", "template_fallback": "--template-fallback"}


def register(sub) -> None:
    p = sub.add_parser("grasp", help=COMMAND_HELP["grasp"])
    p.add_argument("--hand", required=True)
    p.add_argument("--topology", required=True, help="M3, m3 or a Feix number like F24")
    p.add_argument("--object", help=f"{OBJECT_FORMS} (default: the bundled mug)")
    p.add_argument("--scale", type=float, help="multiply the object's coordinates by this")
    p.add_argument("--size", type=float, help="rescale the object so its largest extent is this (m)")
    p.add_argument("--num", type=int, default=1, help="grasps to synthesise (default: 1)")
    p.add_argument("--seed", type=int, default=0, help="random seed, >= 0 (default: 0)")
    p.add_argument("--out", default="grasps.json", help="grasp JSON (an .npz with the arrays is written beside it)")
    p.add_argument("--render", metavar="FILE", help="picture of the first grasp: shaded views with the zones in "
                   "contact (.png), or a turntable (.gif)")
    p.add_argument("--render-style", choices=STYLES, default="shaded",
                   help="shaded meshes, or the handprint's points (default: shaded)")
    add_protocol_flag(p, default=None, help_suffix="; given, each grasp is checked in PyBullet")
    for field, flag in SWITCHES.items():
        p.add_argument(flag, dest=field, action="store_false", default=option_default(SynthesisOptions, field),
                       help="switch off: " + option_help(SynthesisOptions, field))
    for field, flag in ENABLERS.items():
        p.add_argument(flag, dest=field, action="store_true", default=option_default(SynthesisOptions, field),
                       help="switch on: " + option_help(SynthesisOptions, field))
    p.add_argument("--no-network", dest="use_network", action="store_false", default=True,
                   help="no-network baseline: template zones projected onto the object (needs no checkpoint)")
    p.add_argument("--network", choices=("hand", "universal"), default=option_default(SynthesisOptions, "network"),
                   help=option_help(SynthesisOptions, "network"))
    for field in ("pose_budget", "resample_budget", "closing_min_contacts"):
        p.add_argument("--" + field.replace("_", "-"), type=int, default=option_default(SynthesisOptions, field),
                       help=option_help(SynthesisOptions, field))
    p.add_argument("--weights", help="network checkpoint (default: as --network says)")
    add_device_flag(p)
    add_json_flag(p)
    p.set_defaults(func=cmd_grasp)


def options_from(args) -> SynthesisOptions:
    from cotograsp_sdk.device import check_device
    from cotograsp_sdk.options import validated

    fields = {f: getattr(args, f) for f in (*SWITCHES, *ENABLERS, "use_network", "network", "pose_budget",
                                            "resample_budget", "closing_min_contacts", "device")}
    options = validated(SynthesisOptions, fields, flag=lambda f: "--" + f.replace("_", "-"))
    check_device(options.device)  # a GPU asked for must exist before anything is loaded
    return options


def cmd_grasp(args) -> int:
    from cotograsp_sdk.io import ensure_writable
    from cotograsp_sdk.objects.sets import object_ref, object_set
    from cotograsp_sdk.plugins.registry import embodiment_of
    from cotograsp_sdk.topology.templates import topologies_of

    # Bad input fails here, before torch, the hand and the network load (seconds).
    if args.num < 1:
        raise CotoError(f"--num must be at least 1, got {args.num}")
    if args.seed < 0:
        raise CotoError(f"--seed must be >= 0, got {args.seed}")
    embodiment = embodiment_of(args.hand)
    topologies_of(embodiment).get(args.topology)  # an unknown or unsupported topology
    ref = object_ref(args.object) if args.object else object_set("default")[0]
    out = Path(args.out)
    if out.is_dir():
        raise CotoError(f"--out {out} is a folder; give a file name like grasps.json")
    ensure_writable(out)
    if args.render:
        ensure_writable(args.render)
    options = options_from(args)

    from cotograsp_sdk.grasp_file import write_grasp_file
    from cotograsp_sdk.hand import Hand
    from cotograsp_sdk.objects.loading import load_object
    from cotograsp_sdk.synthesis.pipeline import GraspSynthesizer, grasp_file_for

    hand = Hand(embodiment)
    # The object at its own (or its set's) size unless --scale or --size says otherwise.
    sized = args.scale is not None or args.size is not None
    obj = load_object(ref.path, scale=args.scale, target_size_m=args.size) if sized else ref.load()
    synth = GraspSynthesizer(hand, args.weights, options=options)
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
    grasp_file = grasp_file_for(hand, obj, synth, args.seed, args.num, result, wall)
    if args.protocol:  # in this process: the hand and object are already loaded
        from cotograsp_sdk.objects.geometry import ObjectGeometry
        from cotograsp_sdk.physics.protocol import protocol
        from cotograsp_sdk.physics.simulate import HandSimulator, simulate_record

        sim, geo = HandSimulator(hand), ObjectGeometry(obj)
        for g in result.grasps:
            g.simulation[args.protocol] = simulate_record(sim, obj, geo, g, protocol(args.protocol))
        sim.close()
    write_grasp_file(out, grasp_file)
    _write_npz(out.with_suffix(".npz"), hand, result.grasps)
    t = grasp_file.timings_s
    summary = (f"{len(result.grasps)}/{args.num} grasps of {obj.path.name} with {result.topology} on {hand.name} in "
               f"{wall:.2f} s ({t['per_grasp_excluding_preprocessing']:.3f} s per grasp after {t['object_preprocessing']:.2f} s "
               f"object preprocessing) -> {out}")
    if args.json:
        print_json({"file": str(out), "found": len(result.grasps), "requested": args.num, "topology": result.topology,
                    "grasps": [g.model_dump(mode="json", include={"recognition", "checks", "simulation", "max_penetration_mm"})
                               for g in result.grasps], "timings_s": t})
    else:
        for i, g in enumerate(result.grasps):
            r = g.recognition
            sim = g.simulation.get(args.protocol) if args.protocol else None
            print(f"grasp {i}: recognised {r.label} (score {r.score:.2f}, zones {r.observed_zones}), "
                  f"E_dist {g.energy['dist']:.2e}, max penetration {g.max_penetration_mm:.1f} mm, resamples {g.resamples}"
                  + ("" if g.checks.closing_check is None else
                     f", closing check: {'kept' if g.checks.closing_check else 'lost (none better found)'}")
                  + (f", physics ({args.protocol}): {'held' if sim.success else 'failed'} ({sim.reason})" if sim else ""))
        print(summary)
    if len(result.grasps) < args.num:
        print(f"warning: only {len(result.grasps)} of {args.num} grasps found within the budget", file=sys.stderr)
    if args.render:
        _render(args.render, hand, obj, result.grasps[0], args.render_style)
        if not args.json:
            print(f"wrote {args.render}")
    return 0


def _write_npz(path: Path, hand, grasps) -> None:
    import numpy as np

    from cotograsp_sdk.io import atomic_write

    arrays = {
        "joints": np.array([g.q(hand) for g in grasps]),
        "squeezed_joints": np.array([g.q(hand, "squeezed_joints") for g in grasps]),
        "T_palm_objectfile": np.array([g.T_palm_objectfile for g in grasps]),
        "T_palm_objectfile_approach": np.array([g.T_palm_objectfile_approach for g in grasps]),
        "joint_names": np.array(hand.spec.joints),
    }

    def write(tmp: str) -> None:
        with open(tmp, "wb") as f:
            np.savez(f, **arrays)

    atomic_write(path, write)


def _render(path: str, hand, obj, g, style: str) -> None:
    from cotograsp_sdk.render.pictures import save_grasp_picture

    save_grasp_picture(path, hand, obj, g, title=f"{hand.name} {g.requested_topology} on {obj.path.name}", style=style)
