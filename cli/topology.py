"""`coto topology list|show` and `coto classify`."""

from __future__ import annotations

from pathlib import Path

from cotograsp_sdk.render.styles import STYLES
from cotograsp_sdk.zones import ZONE_IDS, zone_name
from cotograsp_cli.common import COMMAND_HELP, add_json_flag, print_json, table


def register(sub) -> None:
    p = sub.add_parser("topology", help=COMMAND_HELP["topology"])
    s = p.add_subparsers(dest="action", metavar="ACTION", required=True)
    q = s.add_parser("list", help="topologies (all, or those valid on --hand)")
    q.add_argument("--hand", help="restrict to the topologies valid on this hand")
    add_json_flag(q)
    q.set_defaults(func=cmd_list)
    q = s.add_parser("show", help="one topology's zones, optionally drawn on the hand")
    q.add_argument("topology", help="M3, m3 or a Feix number like F24")
    q.add_argument("--hand", required=True)
    q.add_argument("--render", metavar="FILE", help="draw the template's zones on the hand: .png views, or a .gif turntable")
    q.add_argument("--render-style", choices=STYLES, default="shaded",
                   help="shaded meshes, or the handprint's points (default: shaded)")
    add_json_flag(q)
    q.set_defaults(func=cmd_show)

    c = sub.add_parser("classify", help=COMMAND_HELP["classify"])
    c.add_argument("grasps", help="grasp JSON (see docs/grasp_file.md)")
    c.add_argument("--out", help="write the grasp file back with a 'recognition' entry per grasp")
    add_json_flag(c)
    c.set_defaults(func=cmd_classify)


def _rows(topologies) -> list[dict]:
    return [{"id": t.id, "name": t.template.name, "group": t.template.group, "feix": t.template.feix,
             "palm": t.template.palm, "zones": sorted(t.zones), "zone_names": [zone_name(z) for z in sorted(t.zones)]}
            for t in topologies]


def _for_hand(name: str):
    from cotograsp_sdk.plugins.registry import get_registry
    from cotograsp_sdk.topology.templates import topologies_of

    return topologies_of(get_registry().get(name))


def cmd_list(args) -> int:
    if args.hand:
        ht = _for_hand(args.hand)
        rows = _rows(ht.valid)
        notes = [f"{k} equals {v} on {args.hand}" for k, v in ht.replaced.items()]
    else:
        from cotograsp_sdk.topology.templates import HandTopologies

        rows = _rows(HandTopologies(list(ZONE_IDS), "the canonical hand").valid)
        notes = []
    if args.json:
        print_json(rows)
        return 0
    print(table([[r["id"], r["name"], r["group"], ",".join(f"F{f}" for f in r["feix"]), " ".join(r["zone_names"])]
                 for r in rows], ["id", "name", "group", "feix", "zones"]))
    print(f"\n{len(rows)} topologies" + (f" on {args.hand}" if args.hand else "") + ("; " + "; ".join(notes) if notes else ""))
    return 0


def cmd_show(args) -> int:
    ht = _for_hand(args.hand)
    t = ht.get(args.topology)
    row = _rows([t])[0] | {"description": t.template.description}
    if args.json:
        print_json(row)
    else:
        print(f"{row['id']}  {row['name']}  ({row['group']}, Feix {', '.join(map(str, row['feix']))})\n  {row['description']}")
        for z, n in zip(row["zones"], row["zone_names"]):
            print(f"  zone {z:2d}  {n}")
    if args.render:
        from cotograsp_sdk.hand import load_hand
        from cotograsp_sdk.render.pictures import save_hand_picture

        save_hand_picture(args.render, load_hand(args.hand), "canonical", zones=set(t.zones),
                          title=f"{t.id} ({t.template.name}) on {args.hand}: its zones in colour", style=args.render_style)
        if not args.json:
            print(f"wrote {args.render}")
    return 0


def cmd_classify(args) -> int:
    from cotograsp_sdk.grasp_file import check_for_hand, read_grasp_file, write_grasp_file

    grasp_file = read_grasp_file(args.grasps)  # a bad file fails before torch loads
    from cotograsp_sdk.hand import load_hand
    from cotograsp_sdk.objects.geometry import ObjectGeometry
    from cotograsp_sdk.objects.loading import load_object
    from cotograsp_sdk.physics.batch import object_path
    from cotograsp_sdk.record import RecognitionRecord

    hand = load_hand(grasp_file.hand)
    check_for_hand(grasp_file, hand, f"grasp file {args.grasps}")
    obj = load_object(object_path(grasp_file, Path(args.grasps).resolve().parent), total_scale=grasp_file.object.scale)
    geo = ObjectGeometry(obj)
    rows = []
    for i, g in enumerate(grasp_file.grasps):
        rec = hand.recognise(g.q(hand), g.T_palm_objectcentred(obj), geo).to_dict()
        g.recognition = RecognitionRecord(**rec)
        rows.append({"index": i, "requested": g.requested_topology, **rec})
    if args.out:
        write_grasp_file(args.out, grasp_file)
    if args.json:
        print_json(rows)
    else:
        print(table([[r["index"], r["requested"] or "-", r["label"], f"{r['score']:.3f}", ",".join(r["tied"]) or "-",
                      " ".join(map(str, r["observed_zones"]))] for r in rows],
                    ["grasp", "requested", "recognised", "score", "tied", "zones in contact"]))
    return 0
