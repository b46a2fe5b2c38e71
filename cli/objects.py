"""`coto objects list|show`."""

from __future__ import annotations

from cotograsp_sdk.objects.geometry import ObjectGeometry
from cotograsp_sdk.objects.loading import load_object
from cotograsp_sdk.objects.sets import OBJECT_FORMS, SETS, object_ref, object_set
from cotograsp_cli.common import COMMAND_HELP, add_json_flag, print_json, table


def register(sub) -> None:
    p = sub.add_parser("objects", help=COMMAND_HELP["objects"])
    s = p.add_subparsers(dest="action", metavar="ACTION", required=True)
    q = s.add_parser("list", help="the named sets, or the objects of one set")
    q.add_argument("set", nargs="?")
    add_json_flag(q)
    q.set_defaults(func=cmd_list)
    q = s.add_parser("show", help="extents, watertightness, convexity, SDF grid, cache path of an object")
    q.add_argument("path", help=OBJECT_FORMS)
    q.add_argument("--scale", type=float, help="multiply the file's coordinates by this")
    q.add_argument("--size", type=float, help="rescale so the largest extent is this many metres")
    add_json_flag(q)
    q.set_defaults(func=cmd_show)


def cmd_list(args) -> int:
    if args.set is None:
        rows = [{"set": k, "objects": len(object_set(k)), "description": v[0]} for k, v in SETS.items()]
        if args.json:
            print_json(rows)
        else:
            print(table([[r["set"], r["objects"], r["description"]] for r in rows], ["set", "objects", "description"]))
        return 0
    refs = object_set(args.set)
    rows = [{"name": r.name, "path": str(r.path), "scale": r.scale, "target_size_m": r.target_size_m} for r in refs]
    if args.json:
        print_json(rows)
    else:
        print(table([[r["name"], r["path"], r["scale"] or (f"size {r['target_size_m']} m" if r["target_size_m"] else "file")]
                     for r in rows], ["name", "path", "scale"]))
    return 0


def cmd_show(args) -> int:
    ref = object_ref(args.path)
    obj = load_object(ref.path, scale=args.scale or ref.scale, target_size_m=args.size or ref.target_size_m)
    info = ObjectGeometry(obj).info()
    if args.json:
        print_json(info)
    else:
        for k, v in info.items():
            print(f"{k:16s} {v}")
    return 0
