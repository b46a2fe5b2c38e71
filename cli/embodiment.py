"""`coto embodiment ...`: list, show, render, new, validate, add, remove hands."""

from __future__ import annotations

import re
import sys
from pathlib import Path

from cotograsp_sdk.embodiment.loading import load_embodiment
from cotograsp_sdk.embodiment.pybullet_meshes import write_physics_urdf
from cotograsp_sdk.errors import CotoError
from cotograsp_sdk.hand import Hand
from cotograsp_sdk.handprint.workspace import WorkspaceParams, workspace_cache_path
from cotograsp_sdk.onboarding import MIN_ZONE_POINTS, files_to_copy, validate
from cotograsp_sdk.plugins.registry import get_registry, install_local, remove_local
from cotograsp_sdk.render.styles import STYLES
from cotograsp_sdk.kinematics.hand_model import joint_range
from cotograsp_sdk.zones import zone_name
from cotograsp_cli.common import COMMAND_HELP, add_json_flag, print_json, table


def register(sub) -> None:
    p = sub.add_parser("embodiment", help=COMMAND_HELP["embodiment"])
    s = p.add_subparsers(dest="action", metavar="ACTION", required=True)

    q = s.add_parser("list", help="installed hands: name, DoF, zones, source, version")
    add_json_flag(q)
    q.set_defaults(func=cmd_list)

    q = s.add_parser("show", help="joints with limits, zones with handprint counts, workspace, checkpoint")
    q.add_argument("name")
    add_json_flag(q)
    q.add_argument("--build-workspace", action="store_true", help="build the workspace if it is not cached (~1 min)")
    q.set_defaults(func=cmd_show)

    q = s.add_parser("render", help="picture of the hand with its zones coloured (or its handprint and workspace points)")
    q.add_argument("name")
    q.add_argument("--out", required=True, help="PNG file to write (.gif: a turntable)")
    q.add_argument("--pose", default="straight", choices=["straight", "open", "canonical"])
    q.add_argument("--style", choices=STYLES, default="shaded",
                   help="shaded meshes with zone patches, or the handprint's points and the workspace (default: shaded)")
    q.add_argument("--no-workspace", action="store_true", help="points style: skip the workspace panel (no build needed)")
    q.set_defaults(func=cmd_render)

    q = s.add_parser("new", help="propose an embodiment YAML from a URDF (palm, fingers, zones, poses) to check and edit")
    q.add_argument("urdf", help="the hand's URDF")
    q.add_argument("--name", help="hand name (default: from the URDF's file name)")
    q.add_argument("--out", help="YAML to write, in the URDF's folder or above it (default: URDF_FOLDER/embodiment.yaml)")
    q.add_argument("--force", action="store_true", help="overwrite --out if it exists")
    q.add_argument("--no-render", action="store_true", help="skip the picture of the proposed zones (OUT.zones.png)")
    q.set_defaults(func=cmd_new)

    q = s.add_parser("validate", help="check an embodiment YAML (schema, URDF, zones, palm direction)")
    q.add_argument("file")
    add_json_flag(q)
    q.set_defaults(func=cmd_validate)

    q = s.add_parser("add", help="validate a YAML and register the hand in the local store")
    q.add_argument("file")
    add_json_flag(q)
    q.set_defaults(func=cmd_add)

    q = s.add_parser("remove", help="unregister a locally added hand")
    q.add_argument("name")
    q.set_defaults(func=cmd_remove)


def _summary(name: str) -> dict:
    reg = get_registry()
    emb = reg.get(name)
    return {
        "name": name,
        "dof": len(emb.spec.joints),
        "zones": emb.spec.zone_ids(),
        "source": reg.registration(name).provider,
        "version": emb.spec.version,
        "spec_path": str(emb.spec_path),
    }


def cmd_list(args) -> int:
    rows = [_summary(n) for n in get_registry().names()]
    if args.json:
        print_json(rows)
        return 0
    print(table([[r["name"], r["dof"], len(r["zones"]), r["source"], r["version"], r["spec_path"]] for r in rows],
                ["name", "dof", "zones", "source", "version", "spec"]))
    return 0


def show_data(name: str, build_workspace: bool = False) -> dict:
    reg = get_registry()
    emb = reg.get(name)
    hand = Hand(emb)
    hp = hand.handprint
    params = WorkspaceParams()
    ws_path = workspace_cache_path(hand.model, hp, params)
    if build_workspace:
        hand.workspace(params)
    ckpt = emb.checkpoint_path
    return {
        "name": name,
        "version": emb.spec.version,
        "description": emb.spec.description,
        "source": reg.registration(name).provider,
        "spec_path": str(emb.spec_path),
        "spec_hash": emb.spec_hash,
        "urdf": str(emb.urdf_path),
        "palm_link": emb.spec.palm_link,
        "palm_direction": emb.spec.palm_direction,
        "joints": [  # the URDF's own values (not their float32 copies)
            {"name": j, "lower_rad": float(lo), "upper_rad": float(hi)}
            for j in emb.spec.joints for lo, hi in [joint_range(hand.model.urdf.joint_map[j])]
        ],
        "zones": [
            {"id": z, "name": zone_name(z), "handprint_points": int((hp.zone == z).sum())} for z in hp.zone_ids()
        ],
        "handprint_points": hp.num_points,
        "workspace": {
            "points": params.num_points,
            "configurations": params.num_configs,
            "cache_path": str(ws_path),
            "cached": ws_path.is_file(),
        },
        "checkpoint": _checkpoint_info(ckpt),
    }


def _checkpoint_info(ckpt) -> dict:
    info = {"path": str(ckpt) if ckpt else None, "present": bool(ckpt and ckpt.is_file())}
    if info["present"]:
        from cotograsp_sdk.network.checkpoint import read_meta

        try:
            meta = read_meta(ckpt)
        except CotoError as err:  # shown, not raised: `show` is how a user finds out what is wrong
            return info | {"problem": str(err)}
        validation = meta.get("validation")
        keys = ("point_accuracy", "mean_iou", "label_consistency")
        if not (isinstance(validation, dict) and all(isinstance(validation.get(k), (int, float)) for k in keys)):
            validation = None
        workspace = meta.get("workspace") if isinstance(meta.get("workspace"), dict) else {}
        info.update({"hand": meta.get("hand"), "steps": meta.get("steps"), "commit": meta.get("commit"),
                     "spec_hash": meta.get("spec_hash"), "workspace_points": workspace.get("num_points"), "validation": validation})
    return info


def cmd_show(args) -> int:
    data = show_data(args.name, args.build_workspace)
    if args.json:
        print_json(data)
        return 0
    print(f"{data['name']} {data['version']}  ({data['source']})\n  {data['description']}")
    print(f"  spec {data['spec_path']}  hash {data['spec_hash']}\n  urdf {data['urdf']}")
    print(f"  palm link {data['palm_link']}, palm direction {data['palm_direction']}\n")
    print(table([[j["name"], f"{j['lower_rad']:.4f}", f"{j['upper_rad']:.4f}"] for j in data["joints"]],
                ["joint", "lower (rad)", "upper (rad)"]))
    print()
    print(table([[z["id"], z["name"], z["handprint_points"]] for z in data["zones"]], ["zone", "name", "handprint points"]))
    ws = data["workspace"]
    print(f"\nhandprint: {data['handprint_points']} points")
    print(f"workspace: {ws['points']} points from {ws['configurations']} configurations; "
          f"{'cached' if ws['cached'] else 'not built yet'} at {ws['cache_path']}")
    ck = data["checkpoint"]
    print(f"checkpoint: {ck['path'] or 'none declared'}{'' if ck['present'] or not ck['path'] else ' (missing)'}")
    if ck.get("problem"):
        print(f"  unusable: {ck['problem']}")
    if ck.get("validation"):
        v = ck["validation"]
        print(f"  trained {ck['steps']} steps at commit {ck['commit']}, {ck['workspace_points']} workspace points; validation: "
              f"point accuracy {v['point_accuracy']:.3f}, mean IoU {v['mean_iou']:.3f}, label consistency {v['label_consistency']:.3f}")
    return 0


def cmd_render(args) -> int:
    from cotograsp_sdk.io import ensure_writable
    from cotograsp_sdk.render.pictures import save_hand_picture

    ensure_writable(args.out)  # before the workspace build
    hand = Hand(get_registry().get(args.name))
    what = "zones" if args.style == "shaded" else f"handprint ({hand.handprint.num_points} points) coloured by zone"
    save_hand_picture(args.out, hand, args.pose, title=f"{args.name}: {what} at the {args.pose} pose", style=args.style,
                      workspace=not args.no_workspace)
    print(f"wrote {args.out}")
    return 0


def _hand_name(urdf: Path) -> str:
    name = re.sub(r"[^a-z0-9_-]+", "_", urdf.stem.lower()).strip("_-")
    name = name if name[:1].isalpha() else f"hand_{name}"
    return name[:40]


def cmd_new(args) -> int:
    from cotograsp_sdk.embodiment.scaffold import propose, to_yaml
    from cotograsp_sdk.io import atomic_write_text
    from cotograsp_sdk.render.pictures import save_hand_picture

    urdf = Path(args.urdf)
    if not urdf.is_file():
        raise CotoError(f"URDF not found: {urdf}")
    out = Path(args.out) if args.out else urdf.parent / "embodiment.yaml"
    if out.exists() and not args.force:
        raise CotoError(f"{out} exists; pass --force to overwrite it, or --out another file")
    p = propose(urdf, args.name or _hand_name(urdf), out.parent)
    atomic_write_text(out, to_yaml(p, urdf.name))
    # Links that overlap at a proposed pose: most are neighbours through a short link (a
    # knuckle); listed for the user to confirm rather than failing validation.
    hand = Hand(load_embodiment(out))
    pairs = sorted({tuple(sorted(pair)) for pose in ("open", "straight", "canonical")
                    for pair in hand.collision.describe(hand.model.pose(pose))})
    if pairs:
        p.ignore_pairs = pairs
        atomic_write_text(out, to_yaml(p, urdf.name))
    fingers = ", ".join(f"{f.name} ({len(f.phalanges)} phalanges)" for f in p.fingers)
    print(f"wrote {out}: hand {p.name!r}, palm {p.palm_link!r}, {len(p.joints)} joints, fingers {fingers}")
    print(f"  palm_direction {[round(float(c), 3) for c in p.palm_direction]}, "
          f"finger_direction {[round(float(c), 3) for c in p.finger_direction]} (palm frame)")
    for note in p.notes:
        print(f"  note: {note}")
    if pairs:
        print(f"  {len(pairs)} link pairs overlap at a proposed pose and are listed in self_collision.ignore_pairs: check them")
    try:
        _, summary = validate(load_embodiment(out))
    except CotoError as err:
        print(f"  the proposal does not validate yet; edit {out}:\n  {err}", file=sys.stderr)
        return 1
    zones = ", ".join(f"{z}:{n}" for z, n in summary["zones"].items())
    print(f"  validates: {len(summary['zones'])} zones (handprint points per zone {zones})")
    if not args.no_render:
        picture = out.with_suffix(".zones.png")
        save_hand_picture(picture, hand, "straight", title=f"{p.name}: proposed zones at the straight pose", style="shaded",
                          workspace=False)
        print(f"  wrote {picture}: check which zone is where (docs/zones.md), then `coto embodiment add {out}`")
    return 0


def cmd_validate(args) -> int:
    emb = load_embodiment(args.file)
    _, summary = validate(emb)
    files_to_copy(emb)
    if args.json:
        print_json({"file": args.file, "valid": True, **summary})
        return 0
    zones = ", ".join(f"{z}:{n}" for z, n in summary["zones"].items())
    print(f"{args.file}: valid. hand {summary['name']!r}, {summary['dof']} joints, "
          f"{len(summary['zones'])} zones (handprint points per zone {zones})")
    few = {z: n for z, n in summary["zones"].items() if n < MIN_ZONE_POINTS}
    if few:
        print(f"  warning: zones with fewer than {MIN_ZONE_POINTS} handprint points ({', '.join(f'{z}:{n}' for z, n in few.items())}) "
              "give the network and the label check few points to decide by: these zones have little "
              "surface; check their `links` and `where` cuts")
    if summary["joints_without_effort"]:
        from cotograsp_sdk.physics.simulate import MIN_JOINT_EFFORT_NM

        print(f"  warning: the URDF declares no effort for {len(summary['joints_without_effort'])} joints "
              f"({', '.join(summary['joints_without_effort'][:4])}{' ...' if len(summary['joints_without_effort']) > 4 else ''}); "
              f"the physics check drives them with {MIN_JOINT_EFFORT_NM} N m: set <limit effort=...> to the motors' torque")
    if summary["coupled_joints"]:
        print(f"  {len(summary['coupled_joints'])} joints follow others through <mimic>: "
              + ", ".join(f"{f} <- {leader}" for f, leader in summary["coupled_joints"].items()))
    if summary["meshes_to_convert"]:
        print(f"  {len(summary['meshes_to_convert'])} meshes are in formats PyBullet cannot load; `coto embodiment add` "
              "converts them to OBJ for the physics check (checked: the hand so converted loads)")
    return 0


def cmd_add(args) -> int:
    emb = load_embodiment(args.file)
    reg = get_registry()
    if emb.name in reg.names():
        existing = reg.registration(emb.name)
        raise CotoError(f"a hand named {emb.name!r} is already registered by {existing.provider} ({existing.spec_path}); "
                        "rename yours (the `name:` field) or remove the other")
    _, summary = validate(emb)
    urdf_rel = emb.urdf_path.relative_to(emb.folder)
    physics: dict = {}
    target = install_local(emb, files_to_copy(emb),
                           finish=lambda folder: physics.update(write_physics_urdf(emb, folder / urdf_rel)))
    get_registry(refresh=True)
    hand = Hand(get_registry().get(emb.name))
    ws = _workspace_with_bar(hand, WorkspaceParams(), "workspace", args.json)  # built once here, not at the first grasp
    network = network_statement(hand)
    _prepare_network(hand, quiet=args.json)
    from cotograsp_sdk.physics.simulate import HandSimulator

    probe = HandSimulator(hand)
    try:
        physics["rest_overlaps"] = [list(pair) for pair in probe.pairs_left_apart()]
    finally:
        probe.close()
    if args.json:
        print_json({"name": emb.name, "folder": str(target), "physics_urdf": physics,
                    "workspace_points": len(ws.points), "network": network})
        return 0
    print(f"added hand {emb.name!r} to the local store: {target}")
    if physics["converted"]:
        print(f"physics URDF: {len(physics['converted'])} meshes converted to OBJ for PyBullet: "
              f"{', '.join(physics['converted'][:5])}{' ...' if len(physics['converted']) > 5 else ''}")
    if physics["decomposed"]:
        print(f"physics URDF: {len(physics['decomposed'])} concave collision meshes replaced by their convex parts "
              "(PyBullet collides with each mesh's hull): "
              + ", ".join(f"{link} ({n})" for link, n in physics["decomposed"].items()))
    if physics["rest_overlaps"]:
        print(f"physics check: {len(physics['rest_overlaps'])} link pairs overlap as PyBullet's convex hulls at the "
              "straight pose and will not collide with each other: "
              + ", ".join(f"{a} / {b}" for a, b in physics["rest_overlaps"]))
    print(f"workspace: {len(ws.points)} points ({ws.cache_path})")
    print(f"network: {network}")
    return 0


def _workspace_with_bar(hand: Hand, params, desc: str, quiet: bool):
    """hand.workspace(params), built (when not cached) under a progress bar."""
    from tqdm import tqdm

    with tqdm(total=1, desc=desc, unit="step", file=sys.stderr, disable=quiet) as bar:
        def progress(done: int, total: int) -> None:
            bar.total = total
            bar.update(done - bar.n)

        return hand.workspace(params, progress=progress)


def _prepare_network(hand: Hand, quiet: bool) -> None:
    """Build the workspace the network `coto grasp` will use reads, when its checkpoint does not
    ship one (the universal network reads the hand's own, at its size), so the first grasp does
    not wait for it."""
    from cotograsp_sdk.network.checkpoint import load_workspace, read_meta, workspace_params_of
    from cotograsp_sdk.network.inference import checkpoint_for

    try:
        path = checkpoint_for(hand)
        params = workspace_params_of(read_meta(path))
        if load_workspace(path) is not None:
            return  # the checkpoint ships the workspace it reads
    except (CotoError, KeyError, TypeError):
        return  # no usable network: the statement says what is wrong and what to do
    _workspace_with_bar(hand, params, "network workspace", quiet)


def network_statement(hand: Hand) -> str:
    """Which contact network `coto grasp` will use for `hand`, and what to do when there is none."""
    info = _checkpoint_info(hand.embodiment.checkpoint_path)
    name = hand.name
    fallback = (f"`coto grasp --hand {name} --no-network` works now (template zones projected onto the object); "
                f"`coto train --hand {name}` trains its own network")
    if not info["present"]:
        from cotograsp_sdk.network.inference import shared_checkpoint

        from cotograsp_sdk.network.universal import UNIVERSAL_WEIGHTS

        shared = shared_checkpoint(hand)
        if shared is not None:
            return (f"{shared} (trained for hand {_checkpoint_info(shared).get('hand')!r}: the network cannot tell the "
                    "two apart, same zone centres and joint limits)")
        if UNIVERSAL_WEIGHTS.is_file():
            from cotograsp_sdk.network.checkpoint import read_meta

            trained_on = ", ".join(read_meta(UNIVERSAL_WEIGHTS).get("hands", {}))
            return (f"the universal network {UNIVERSAL_WEIGHTS} (trained across {trained_on}; this hand is new to it), "
                    f"until it has its own: `coto train --hand {name} --from universal --max-minutes 10` fine-tunes "
                    f"it for this hand; `coto grasp --hand {name} --no-network` needs no network")
        return f"none yet: {fallback}"
    if "problem" in info:
        return f"its checkpoint is unusable ({info['problem']}): {fallback}"
    if info["spec_hash"] != hand.embodiment.spec_hash:
        return (f"its checkpoint {info['path']} was trained for spec {info['spec_hash']}, not this one "
                f"({hand.embodiment.spec_hash}): {fallback}")
    return f"its own, {info['path']} ({info['steps']} training steps)"


def cmd_remove(args) -> int:
    folder = remove_local(args.name)
    get_registry(refresh=True)
    print(f"removed hand {args.name!r} ({folder})")
    return 0


