"""`coto embodiment new URDF`: propose an embodiment YAML from a URDF, for the user to check.

What is read from the URDF, at the straight pose (every joint at 0, clamped into its limits):
- the palm: the first link, walking down from the root, from which two or more branches
  with movable joints leave (a wrist chain above it is skipped);
- the fingers: one per such branch; each movable joint starts a phalanx, fixed children
  (tip frames) belong to their parent's phalanx, links without collision geometry are left out;
- the thumb: the finger without which the other bases lie best on one line (the knuckle
  row); with three fingers, the one pointing most unlike the other two;
- finger_direction: the mean direction from the non-thumb bases to their tips;
- palm_direction: where the non-thumb fingers' flexion joints (ranges mostly to one side of 0)
  move the tips, orthogonal to finger_direction;
- the finger order: by distance from the thumb along the radial axis (index first).
Zones follow the half-space rules of the shipped YAMLs (docs/zones.md): index and middle
phalanges split radial / ulnar through their centre, the palm cut in thirds across and at
45 % and 75 % of its length. Everything here is a proposal; the YAML says what to check.
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import trimesh

from cotograsp_sdk.errors import CotoError
from cotograsp_sdk.kinematics.collision_geometry import link_collision_meshes, parse_urdf
from cotograsp_sdk.kinematics.hand_model import joint_range

MOVABLE = ("revolute", "continuous", "prismatic")
#: A joint whose limits reach more than this many times farther to one side of 0 than to the
#: other is taken to be a flexion joint (abduction joints are about symmetric). The shipped
#: hands' flexion joints: 0..1.57 (Shadow), -0.30..1.71 (Allegro), -1.5..0 (Fourier).
FLEXION_ASYMMETRY = 2.0
#: canonical pose: each flexion joint this fraction of the way to its far limit ("partly curled").
CANONICAL_CURL_FRACTION = 0.3
#: Palm zone cuts along the palm, as fractions of its length from the wrist end (the Fourier
#: YAML's 45 / 75 mm of a 94 mm palm; the authors' Shadow cuts are at about the same places).
PALM_MID_FRACTION, PALM_DISTAL_FRACTION = 0.45, 0.75
#: Finger names in order from the thumb side, and their zone ids: (proximal+middle, distal),
#: each (ulnar, radial) where the taxonomy splits the finger, else one id.
FINGER_ZONES = {"index": ((8, 9), (10, 11)), "middle": ((12, 13), (14, 15)), "ring": ((16,), (17,)),
                "little": ((18,), (19,))}
THUMB_ZONES = (20, 21, 22)  # proximal, middle, distal phalanx
#: Workspace centre: this far out of the palm face (metres); the shipped hands' are 0-3 cm.
WORKSPACE_OUT_M = 0.02
#: Sub-workspace floor below the knuckle row along finger_direction (metres; Allegro: -0.01).
MIN_HEIGHT_BELOW_KNUCKLES_M = 0.01


@dataclass
class Finger:
    name: str
    joints: list[str]  # movable joints base -> tip (mimic followers included)
    phalanges: list[list[str]]  # links with geometry, grouped per phalanx, base -> tip
    base: np.ndarray = field(default_factory=lambda: np.zeros(3))  # palm frame, metres
    tip: np.ndarray = field(default_factory=lambda: np.zeros(3))


@dataclass
class Proposal:
    name: str
    urdf: str  # relative to the YAML
    palm_link: str
    palm_direction: np.ndarray
    finger_direction: np.ndarray
    joints: list[str]
    poses: dict[str, dict[str, float]]
    zones: list[dict]  # {"id", "links", "where", "comment"}
    fingers: list[Finger]
    workspace_centre_m: np.ndarray
    radius_m: float
    min_height_m: float
    ignore_pairs: list[tuple[str, str]] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)


def _motion(joint, q: float) -> np.ndarray:
    T = np.eye(4)
    if joint.type not in MOVABLE:
        return T
    axis = np.asarray(joint.axis if joint.axis is not None else [1, 0, 0], dtype=float)  # URDF default: x
    axis = axis / np.linalg.norm(axis)
    if joint.type == "prismatic":
        T[:3, 3] = axis * q
    elif joint.type in ("revolute", "continuous"):
        T[:3, :3] = trimesh.transformations.rotation_matrix(q, axis)[:3, :3]
    return T


class _Tree:
    """The URDF's kinematic tree with numpy forward kinematics from a chosen link."""

    def __init__(self, urdf):
        self.urdf = urdf
        self.joints = {j.name: j for j in urdf.robot.joints}
        self.children: dict[str, list] = defaultdict(list)
        for j in urdf.robot.joints:
            self.children[j.parent].append(j)
        child_links = {j.child for j in urdf.robot.joints}
        self.root = next(link.name for link in urdf.robot.links if link.name not in child_links)

    def movable_below(self, joint) -> int:
        own = 1 if joint.type in MOVABLE else 0
        return own + sum(self.movable_below(j) for j in self.children[joint.child])

    def with_followers(self, q: dict[str, float]) -> dict[str, float]:
        """q with every <mimic> follower set from its leader (followers of followers too)."""
        q = dict(q)
        for _ in range(len(self.joints)):  # one pass per link of the longest follower chain
            before = dict(q)
            for name, j in self.joints.items():
                if j.mimic is not None and j.mimic.joint in q:
                    q[name] = q[j.mimic.joint] * (j.mimic.multiplier or 1.0) + (j.mimic.offset or 0.0)
            if q == before:
                break
        return q

    def fk(self, start: str, q: dict[str, float]) -> dict[str, np.ndarray]:
        """link -> 4x4 transform into `start`'s frame, for `start`'s subtree."""
        out, stack = {start: np.eye(4)}, [start]
        while stack:
            link = stack.pop()
            for j in self.children[link]:
                origin = np.asarray(j.origin, dtype=float) if j.origin is not None else np.eye(4)
                out[j.child] = out[link] @ origin @ _motion(j, q.get(j.name, 0.0))
                stack.append(j.child)
        return out


def _straight(joint) -> float:
    lo, hi = joint_range(joint)
    return float(np.clip(0.0, lo, hi))


def _flexion_sign(joint) -> int:
    """+1 / -1 for a joint whose range reaches far to that side of 0, 0 for a symmetric one."""
    lo, hi = joint_range(joint)
    up, down = max(hi, 0.0), max(-lo, 0.0)
    if up > FLEXION_ASYMMETRY * down and up > 0:
        return 1
    if down > FLEXION_ASYMMETRY * up and down > 0:
        return -1
    return 0


def _unit(v: np.ndarray, what: str) -> np.ndarray:
    n = float(np.linalg.norm(v))
    if n < 1e-9:
        raise CotoError(f"cannot propose {what}: the geometry gives no direction; write it by hand")
    return v / n


def propose(urdf_path: Path, name: str, yaml_folder: Path) -> Proposal:
    urdf = parse_urdf(urdf_path)
    tree = _Tree(urdf)
    meshes = {link: trimesh.util.concatenate(shapes) for link, shapes in link_collision_meshes(urdf_path, urdf).items()}

    # The palm: walk down single movable branches from the root.
    palm = tree.root
    while True:
        branches = [j for j in tree.children[palm] if tree.movable_below(j)]
        if len(branches) >= 2:
            break
        if not branches:
            raise CotoError(f"{urdf_path}: no link has two or more branches with movable joints; "
                            "is this a hand? (write palm_link by hand)")
        palm = branches[0].child

    fingers: list[Finger] = []
    for b in branches:
        joints, phalanges, stack = [], [], [(b, None)]
        while stack:  # depth-first along the branch; every movable joint starts a phalanx
            j, group = stack.pop()
            if j.type in MOVABLE:
                joints.append(j.name)
                group = []
                phalanges.append(group)
            if group is not None and j.child in meshes:
                group.append(j.child)
            stack.extend((c, group) for c in tree.children[j.child])
        phalanges = [g for g in phalanges if g]
        if phalanges:
            fingers.append(Finger(f"branch {b.name}", joints, phalanges))
    if len(fingers) < 2:
        raise CotoError(f"{urdf_path}: {len(fingers)} finger(s) with collision geometry under {palm!r}; need 2 or more")
    if len(fingers) > 5:
        raise CotoError(f"{urdf_path}: {len(fingers)} branches leave {palm!r}; the taxonomy has 5 fingers")

    actuated = [jn for f in fingers for jn in f.joints if tree.joints[jn].mimic is None]
    straight = tree.with_followers({jn: _straight(tree.joints[jn]) for jn in actuated})
    T = tree.fk(palm, straight)

    def points(links: list[str]) -> np.ndarray:
        return np.concatenate([trimesh.transform_points(meshes[link].vertices, T[link]) for link in links])

    for f in fingers:
        f.base = T[f.phalanges[0][0]][:3, 3]
        tip_pts = points(f.phalanges[-1])
        f.tip = tip_pts[np.argmax(np.linalg.norm(tip_pts - f.base, axis=1))]

    def thumb_score(i: int) -> float:
        """Higher = more thumb-like. With 3+ other fingers: how well the others' bases lie on
        one line (the knuckle row); with 2: how far this finger's direction is from theirs."""
        others = [g for k, g in enumerate(fingers) if k != i]
        if len(others) >= 3:
            b = np.array([g.base for g in others])
            return -float(np.linalg.svd(b - b.mean(0), compute_uv=False)[1:].sum())
        mean = sum(_unit(g.tip - g.base, "finger_direction") for g in others)
        return -float(_unit(fingers[i].tip - fingers[i].base, "finger_direction") @ _unit(mean, "finger_direction"))

    thumb = fingers.pop(int(np.argmax([thumb_score(i) for i in range(len(fingers))])))
    finger_dir = _unit(sum(_unit(f.tip - f.base, "finger_direction") for f in fingers), "finger_direction")

    # Palm direction: where flexion moves the non-thumb tips, across the fingers.
    push = np.zeros(3)
    for f in fingers:
        for jn in f.joints:
            j = tree.joints[jn]
            s = _flexion_sign(j)
            if not s or j.mimic is not None:
                continue
            moved = tree.with_followers(dict(straight, **{jn: straight[jn] + s * 0.3}))
            tip_link = f.phalanges[-1][0]
            p = tree.fk(palm, moved)[tip_link] @ np.linalg.inv(T[tip_link]) @ np.append(f.tip, 1.0)
            push += p[:3] - f.tip
    palm_dir = _unit(push - (push @ finger_dir) * finger_dir, "palm_direction")

    centre = np.mean([f.base for f in fingers], axis=0)
    radial = thumb.base - centre
    radial = _unit(radial - (radial @ finger_dir) * finger_dir - (radial @ palm_dir) * palm_dir, "the radial axis")
    fingers.sort(key=lambda f: -(f.base @ radial))
    names = ["index", "middle", "ring", "little"][:len(fingers)]
    notes = []
    if len(fingers) < 4:
        notes.append(f"{len(fingers)} finger(s) besides the thumb: taken as {', '.join(names)}"
                     + (" (no little finger, as on Allegro)" if len(fingers) == 3 else ""))
    for f, n in zip(fingers, names):
        f.name = n
    thumb.name = "thumb"

    zones: list[dict] = []
    palm_pts = trimesh.transform_points(meshes[palm].vertices, T[palm]) if palm in meshes else np.zeros((0, 3))
    if len(palm_pts):
        d, r = palm_pts @ finger_dir, palm_pts @ radial
        d_mid = d.min() + PALM_MID_FRACTION * (d.max() - d.min())
        d_dist = d.min() + PALM_DISTAL_FRACTION * (d.max() - d.min())
        r_ulnar, r_radial = r.min() + (r.max() - r.min()) / 3, r.min() + 2 * (r.max() - r.min()) / 3
        fd, rd = finger_dir.tolist(), radial.tolist()
        neg = lambda v: [-c for c in v]  # noqa: E731
        radial_side = [(rd, r_radial)]
        central = [(rd, r_ulnar), (neg(rd), -r_radial)]
        ulnar_side = [(neg(rd), -r_ulnar)]
        proximal, mid, distal = [(neg(fd), -d_mid)], [(fd, d_mid), (neg(fd), -d_dist)], [(fd, d_dist)]
        for zid, cuts, what in ((2, radial_side + proximal, "thenar: radial third, wrist end"),
                                (4, radial_side + mid, "mid radial"), (3, central + mid, "mid central"),
                                (7, radial_side + distal, "distal radial, under the index finger"),
                                (6, central + distal, "distal central"), (5, ulnar_side + distal, "distal ulnar"),
                                (1, [], "the rest of the palm")):
            zones.append({"id": zid, "links": [palm], "where": [(palm, n, o) for n, o in cuts], "comment": what})
    else:
        notes.append(f"the palm link {palm!r} has no collision geometry: no palm zones (1-7) proposed")

    for f in fingers:
        proxmid, distal = [x for g in f.phalanges[:-1] for x in g], f.phalanges[-1]
        for links, ids, what in ((proxmid, FINGER_ZONES[f.name][0], "proximal + middle"), (distal, FINGER_ZONES[f.name][1], "distal")):
            if not links:
                notes.append(f"{f.name}: one phalanx only; zone {ids[0]} left out")
                continue
            if len(ids) == 2:  # ulnar half first (the cut), then the radial rest
                c = float(points(links).mean(0) @ -radial)
                zones.append({"id": ids[0], "links": links, "where": [(palm, (-radial).tolist(), c)],
                              "comment": f"{f.name} {what}, ulnar half (away from the thumb)"})
                zones.append({"id": ids[1], "links": links, "where": [], "comment": f"{f.name} {what}, radial half"})
            else:
                zones.append({"id": ids[0], "links": links, "where": [], "comment": f"{f.name} {what}"})
    th = thumb.phalanges
    groups = [[x for g in th[:-2] for x in g], th[-2] if len(th) >= 2 else [], th[-1]]
    for zid, links, what in zip(THUMB_ZONES, groups, ("proximal", "middle", "distal")):
        if links:
            zones.append({"id": zid, "links": links, "where": [], "comment": f"thumb {what}"})
        else:
            notes.append(f"thumb: too few phalanges for zone {zid} ({what})")

    poses = {"straight": {jn: straight[jn] for jn in actuated}}
    canonical = {}
    for jn in actuated:
        j = tree.joints[jn]
        s = _flexion_sign(j)
        lo, hi = joint_range(j)
        far = hi if s > 0 else lo
        canonical[jn] = straight[jn] + (CANONICAL_CURL_FRACTION * (far - straight[jn]) if s else 0.0)
    poses["open"] = dict(poses["straight"])
    poses["canonical"] = canonical

    tips = np.array([f.tip for f in [*fingers, thumb]])
    ws_centre = (palm_pts.mean(0) if len(palm_pts) else centre) + WORKSPACE_OUT_M * palm_dir
    radius = float(np.clip(np.linalg.norm(tips - ws_centre, axis=1).max() * 0.75, 0.03, 0.5))
    knuckles = float(np.mean([f.base @ finger_dir for f in fingers]))
    try:
        rel = Path(urdf_path).resolve().relative_to(yaml_folder.resolve())
    except ValueError:
        raise CotoError(f"{urdf_path}: the YAML must be written in the URDF's folder or above it "
                        f"(the urdf path is relative to the YAML, inside its folder); not {yaml_folder}") from None
    return Proposal(name, rel.as_posix(), palm, palm_dir, finger_dir, actuated, poses, zones, [*fingers, thumb],
                    ws_centre, radius, knuckles - MIN_HEIGHT_BELOW_KNUCKLES_M, notes=notes)


def _vec(v) -> str:
    return "[" + ", ".join(f"{float(c):.4g}" if abs(float(c)) > 1e-9 else "0" for c in v) + "]"


def to_yaml(p: Proposal, urdf_name: str) -> str:
    """The proposal as a commented YAML (every value the user should check says so)."""
    fingers = "; ".join(f"{f.name}: {', '.join(x for g in f.phalanges for x in g)}" for f in p.fingers)
    lines = [
        f"# Proposed by `coto embodiment new {urdf_name}`: CHECK every value, then",
        f"# `coto embodiment render {p.name} --out zones.png` (after `add`) or `coto embodiment validate` this file.",
        f"# Fingers found (base -> tip): {fingers}.",
        *[f"# Note: {n}." for n in p.notes],
        "schema_version: 1",
        f"name: {p.name}",
        "version: 0.1.0",
        f"description: {p.name} (proposed from {urdf_name})",
        f"urdf: {p.urdf}",
        f"palm_link: {p.palm_link}",
        f"palm_direction: {_vec(p.palm_direction)}   # out of the palm face: where the flexion joints move the fingertips",
        f"joints: [{', '.join(p.joints)}]",
        "poses:",
    ]
    for pose, comment in (("open", "fingers extended (same as straight: CHECK, open the thumb if it can)"),
                          ("straight", "every joint at 0, clamped into its limits"),
                          ("canonical", f"flexion joints {CANONICAL_CURL_FRACTION:.0%} of the way to their far limit")):
        lines.append(f"  {pose}:   # {comment}")
        lines += [f"    {jn}: {v:.4g}" for jn, v in p.poses[pose].items()]
    lines.append("zones:   # canonical zone ids: docs/zones.md; the first zone that claims a point keeps it")
    for z in p.zones:
        lines.append(f"  - id: {z['id']}   # {z['comment']}")
        lines.append(f"    links: [{', '.join(z['links'])}]")
        if z["where"]:
            lines.append("    where:")
            lines += [f"      - {{frame: {f}, normal: {_vec(n)}, offset_m: {o:.4g}}}" for f, n, o in z["where"]]
    lines.append("self_collision:")
    if p.ignore_pairs:
        lines.append("  ignore_pairs:   # these overlap at a proposed pose: CHECK they are meant to")
        lines += [f"    - [{a}, {b}]" for a, b in p.ignore_pairs]
    else:
        lines.append("  ignore_pairs: []")
    lines += [
        "pose_sampling:",
        f"  workspace_centre_m: {_vec(p.workspace_centre_m)}   # in front of the palm face",
        f"  radius_m: {p.radius_m:.3g}   # three quarters of the farthest fingertip's distance",
        f"  finger_direction: {_vec(p.finger_direction)}",
        f"  min_height_m: {p.min_height_m:.3g}   # {MIN_HEIGHT_BELOW_KNUCKLES_M * 100:.0f} cm below the knuckle row",
        "",
    ]
    return "\n".join(lines)
