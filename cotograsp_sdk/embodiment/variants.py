"""Procedurally varied hands: a real hand made from primitives, with other finger lengths,
palm size, joint ranges and finger count. They are the universal network's extra training
hands (network/universal.py): drawn around real ones, so it learns what stays the same when
a hand changes.

    path = make_variant(load_embodiment(allegro_yaml), out_folder, "allegro-v0", seed=0)

A variant is a new URDF plus a new YAML beside it (a hand like any other: `load_hand(path)`):

- the palm scaled by s_palm, each finger (a chain of links hanging off the palm link) by
  s_palm * s_finger: box sizes, cylinder and sphere radii, link and joint origins, and the zone
  rules' half-space offsets written in those links' frames; masses by s^3, inertias by s^5;
- each spec joint keeps a share of its range from its lower limit up (flexion starts at the
  lower limit on both shipped hands), the poses clamped into it;
- sometimes one ring or little finger removed (its joints, links, zones and collision pairs).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from cotograsp_sdk.embodiment.loading import Embodiment
from cotograsp_sdk.errors import CotoError
from cotograsp_sdk.io import atomic_write_text
from cotograsp_sdk.zones import ZONES


@dataclass(frozen=True)
class VariantRanges:
    """How far a variant is drawn from its hand (uniform draws)."""

    palm_scale: tuple[float, float] = (0.9, 1.1)
    finger_scale: tuple[float, float] = (0.85, 1.15)  # on top of the palm's
    range_share: tuple[float, float] = (0.8, 1.0)  # of each joint's range, from its lower limit
    drop_finger_probability: float = 0.3  # one ring or little finger removed
    droppable_parts: tuple[str, ...] = ("ring", "little")  # the last present is removed


#: Geometry attributes that are lengths (metres), per URDF primitive.
LENGTH_ATTRIBUTES = {"box": ("size",), "cylinder": ("radius", "length"), "sphere": ("radius",),
                     "capsule": ("radius", "length")}


def _scale_xyz(elem: ET.Element | None, s: float) -> None:
    if elem is not None and elem.get("xyz"):
        elem.set("xyz", " ".join(f"{float(v) * s:.6g}" for v in elem.get("xyz").split()))


def _scale_link(link: ET.Element, s: float, urdf: Path) -> None:
    for part in link.findall("visual") + link.findall("collision"):
        _scale_xyz(part.find("origin"), s)
        geometry = part.find("geometry")
        for shape in list(geometry) if geometry is not None else []:
            if shape.tag not in LENGTH_ATTRIBUTES:
                raise CotoError(f"{urdf}: link {link.get('name')!r} has a {shape.tag} geometry; variants are made "
                                f"of primitives only ({', '.join(LENGTH_ATTRIBUTES)})")
            for attr in LENGTH_ATTRIBUTES[shape.tag]:
                if shape.get(attr):
                    shape.set(attr, " ".join(f"{float(v) * s:.6g}" for v in shape.get(attr).split()))
    inertial = link.find("inertial")
    if inertial is not None:
        _scale_xyz(inertial.find("origin"), s)
        mass = inertial.find("mass")
        if mass is not None:
            mass.set("value", f"{float(mass.get('value')) * s ** 3:.6g}")
        inertia = inertial.find("inertia")
        if inertia is not None:
            for k, v in inertia.attrib.items():
                inertia.set(k, f"{float(v) * s ** 5:.6g}")


def make_variant(emb: Embodiment, out: Path, name: str, seed: int, ranges: VariantRanges = VariantRanges()) -> Path:
    """Write OUT/<name>.urdf and OUT/embodiment.yaml, a variant of `emb`; return the YAML's path."""
    rng = np.random.default_rng(seed)
    spec = emb.spec.model_copy(deep=True)
    tree = ET.parse(emb.urdf_path)
    robot = tree.getroot()
    links = {link.get("name"): link for link in robot.findall("link")}
    joints = {j.get("name"): j for j in robot.findall("joint")}
    children: dict[str, list[ET.Element]] = {}
    for j in joints.values():
        children.setdefault(j.find("parent").get("link"), []).append(j)

    def below(link: str) -> list[str]:
        out_links = [link]
        for j in children.get(link, []):
            out_links += below(j.find("child").get("link"))
        return out_links

    # Fingers: the chains hanging off the palm link; the zone parts on each say which finger.
    chains = [below(j.find("child").get("link")) for j in children.get(spec.palm_link, [])]
    parts_of = [{ZONES[z.id][1] for z in spec.zones if set(z.links) & set(chain)} for chain in chains]
    # A finger may carry palm zones (Shadow's little finger its metacarpal): it goes with them.
    droppable = [i for i, parts in enumerate(parts_of) if parts - {"palm"} and parts - {"palm"} <= set(ranges.droppable_parts)]
    fingers = [i for i, parts in enumerate(parts_of) if parts - {"palm"}]
    dropped: set[str] = set()
    if droppable and len(fingers) >= 4 and rng.random() < ranges.drop_finger_probability:
        # The outermost first: a hand without its little finger, not one with a gap.
        order = {part: k for k, part in enumerate(reversed(ranges.droppable_parts))}
        dropped = set(chains[min(droppable, key=lambda i: min(order.get(p, len(order)) for p in parts_of[i] - {"palm"}))])

    s_palm = float(rng.uniform(*ranges.palm_scale))
    scale = {name_: s_palm for name_ in links}
    for chain in chains:
        s = s_palm * float(rng.uniform(*ranges.finger_scale))
        scale.update({link: s for link in chain})
    for link_name, link in links.items():
        _scale_link(link, scale[link_name], emb.urdf_path)
    for j in joints.values():  # a joint's origin lies in its parent's frame
        _scale_xyz(j.find("origin"), scale[j.find("parent").get("link")])

    # Remove the dropped finger.
    for j in list(joints.values()):
        if j.find("child").get("link") in dropped:
            robot.remove(j)
            del joints[j.get("name")]
    for link in dropped:
        robot.remove(links.pop(link))
    gone = set()  # joints no longer in the URDF
    for jn in spec.joints + list(spec.frozen_joints):
        if jn not in joints:
            gone.add(jn)

    # Joint ranges: a share from the lower limit up.
    limits: dict[str, tuple[float, float]] = {}
    for jn in spec.joints:
        if jn in gone:
            continue
        limit = joints[jn].find("limit")
        lo, hi = float(limit.get("lower")), float(limit.get("upper"))
        hi = lo + (hi - lo) * float(rng.uniform(*ranges.range_share))
        limit.set("upper", f"{hi:.6g}")
        limits[jn] = (lo, hi)

    spec_dict = spec.model_dump(mode="json")
    spec_dict["name"] = name
    spec_dict["description"] = f"procedural variant of {emb.name} (seed {seed}): palm x{s_palm:.3f}" + \
        (f", without {'/'.join(sorted(set().union(*(parts_of[i] for i, c in enumerate(chains) if set(c) & dropped)) - {'palm'}))}"
         if dropped else "")
    spec_dict["urdf"] = f"{name}.urdf"
    spec_dict["checkpoint"] = None
    spec_dict["joints"] = [j for j in spec.joints if j not in gone]
    spec_dict["frozen_joints"] = {j: v for j, v in spec.frozen_joints.items() if j not in gone}
    for pose, values in spec_dict["poses"].items():
        spec_dict["poses"][pose] = {j: float(np.clip(v, *limits[j])) for j, v in values.items() if j not in gone}
    zones = []
    for z in spec_dict["zones"]:
        frames = [w["frame"] for w in z["where"]] + ([z["facing"]["frame"]] if z.get("facing") else [])
        if set(z["links"]) & dropped or set(frames) & dropped:
            continue
        for w in z["where"]:
            w["offset_m"] = w["offset_m"] * scale[w["frame"]]
        zones.append(z)
    spec_dict["zones"] = zones
    spec_dict["self_collision"]["ignore_pairs"] = [p for p in spec_dict["self_collision"]["ignore_pairs"]
                                                   if not set(p) & dropped]
    ps = spec_dict["pose_sampling"]
    ps["workspace_centre_m"] = [c * s_palm for c in ps["workspace_centre_m"]]
    ps["min_height_m"] *= s_palm
    ps["radius_m"] *= float(np.mean([scale[c[0]] for c in chains]))

    out.mkdir(parents=True, exist_ok=True)
    robot.set("name", name)
    atomic_write_text(out / f"{name}.urdf", ET.tostring(robot, encoding="unicode"))
    path = out / "embodiment.yaml"
    atomic_write_text(path, f"# {spec_dict['description']}\n" + yaml.safe_dump(spec_dict, sort_keys=False))
    return path


def variant_hands(names: list[str], count: int, root: Path, seed: int = 0) -> list[Path]:
    """`count` variants of each named hand under ROOT/<hand>-v<i>/ (made once, reused): YAML paths."""
    from cotograsp_sdk.plugins.registry import get_embodiment

    paths = []
    for hand in names:
        emb = get_embodiment(hand)
        for i in range(count):
            name = f"{emb.name}-v{i}"
            folder = root / f"{name}-s{seed}"
            path = folder / "embodiment.yaml"
            if not path.is_file():
                make_variant(emb, folder, name, seed * 1000 + i)
            paths.append(path)
    return paths
