"""Batched, differentiable forward kinematics of a hand (pytorch_kinematics), in the palm frame.

Convention: joint vectors `q` are in the embodiment's `joints` order (not the URDF's),
radians. Every transform returned is T_palm_link: it maps link-frame points to the
palm frame.
"""

from __future__ import annotations

import math

from functools import cached_property
from typing import NamedTuple

import numpy as np
import pytorch_kinematics as pk
import torch
from torch import Tensor

from cotograsp_sdk.embodiment.loading import Embodiment
from cotograsp_sdk.errors import SpecError
from cotograsp_sdk.kinematics.collision_geometry import mesh_files, parse_urdf


#: URDF joint types that move (the rest are fixed or unsupported by the SDK).
MOVABLE_TYPES = ("revolute", "prismatic", "continuous")


class Mimic(NamedTuple):
    """A URDF `<mimic>`: the follower's value is multiplier x the leader's + offset."""

    leader: str
    multiplier: float
    offset: float


#: Range given to a `continuous` joint whose URDF has no <limit> lower/upper (radians): one
#: full turn, so FK, sampling and clamping stay defined.
CONTINUOUS_JOINT_RANGE_RAD = (-math.pi, math.pi)


def joint_range(joint) -> tuple[float, float]:
    """(lower, upper) radians of a yourdfpy joint; continuous joints without bounds get a full turn."""
    lim = joint.limit
    if lim is None or lim.lower is None or lim.upper is None or (joint.type == "continuous" and lim.lower == lim.upper):
        if joint.type == "continuous":
            return CONTINUOUS_JOINT_RANGE_RAD
        return (float(getattr(lim, "lower", 0.0) or 0.0), float(getattr(lim, "upper", 0.0) or 0.0))
    return float(lim.lower), float(lim.upper)


class HandModel:
    """FK and joint data of one embodiment. Build it with `HandModel(embodiment)`."""

    def __init__(self, embodiment: Embodiment, device: str | torch.device = "cpu", dtype: torch.dtype = torch.float32):
        self.embodiment = embodiment
        self.spec = embodiment.spec
        self.device = torch.device(device)
        self.dtype = dtype
        self.urdf = parse_urdf(embodiment.urdf_path)
        self._check_files_inside()
        self._check_against_urdf()
        with open(embodiment.urdf_path, "rb") as f:
            self.chain = pk.build_chain_from_urdf(f.read()).to(device=self.device, dtype=dtype)
        pk_joints = self.chain.get_joint_parameter_names()
        # Column of each pk joint in the full pk vector; frozen joints take fixed values.
        self._pk_joints = pk_joints
        self._spec_to_pk = torch.tensor([pk_joints.index(j) for j in self.spec.joints], device=self.device)
        base = torch.zeros(len(pk_joints), dtype=dtype)
        for j, v in self.spec.frozen_joints.items():
            base[pk_joints.index(j)] = v
        self._pk_base = base.to(self.device)
        # <mimic> followers, leaders first (a leader may itself follow another joint).
        self._mimic_order = [(pk_joints.index(f), pk_joints.index(m.leader), m.multiplier, m.offset)
                             for f, m in self.mimic.items()]
        self.link_names: list[str] = [link.name for link in self.urdf.robot.links]
        self._fk_frames = self.chain.get_frame_indices(*self.link_names)
        lower, upper = [], []
        for j in self.spec.joints:
            lo, hi = joint_range(self.urdf.joint_map[j])
            lower.append(lo)
            upper.append(hi)
        #: (D,) joint limits in radians, spec joint order.
        self.lower = torch.tensor(lower, dtype=dtype, device=self.device)
        self.upper = torch.tensor(upper, dtype=dtype, device=self.device)
        self._palm_index = self.link_names.index(self.spec.palm_link)

    # -- structure -----------------------------------------------------------------
    @cached_property
    def mimic(self) -> dict[str, "Mimic"]:
        """URDF joints that follow another through `<mimic>` (value = multiplier x leader +
        offset), follower -> Mimic, ordered so that every leader comes before its followers.
        They are not optimised: FK, the physics check and the records derive them."""
        found = {j.name: Mimic(j.mimic.joint, float(j.mimic.multiplier if j.mimic.multiplier is not None else 1.0),
                               float(j.mimic.offset or 0.0))
                 for j in self.urdf.robot.joints if j.mimic is not None and j.type in MOVABLE_TYPES}
        ordered: dict[str, Mimic] = {}
        while len(ordered) < len(found):
            ready = [f for f, m in found.items() if f not in ordered and (m.leader not in found or m.leader in ordered)]
            if not ready:  # a cycle: reported by _check_against_urdf
                break
            ordered.update((f, found[f]) for f in ready)
        return ordered

    def coupled_values(self, q: Tensor | np.ndarray) -> dict[str, float]:
        """The <mimic> followers' values (radians or metres) at joints q (D,), spec order."""
        values = dict(self.spec.frozen_joints) | self.joint_dict(q, coupled=False)
        out = {}
        for f, m in self.mimic.items():
            values[f] = out[f] = m.multiplier * values.get(m.leader, 0.0) + m.offset
        return out

    @property
    def dof(self) -> int:
        return len(self.spec.joints)

    def _check_files_inside(self) -> None:
        """Every mesh the URDF names resolves (symlinks and `..` followed) inside the YAML's
        folder: nothing outside the hand's own files is read, or copied by `embodiment add`."""
        emb = self.embodiment
        outside = [str(f) for f in mesh_files(emb.urdf_path, self.urdf) if not f.is_relative_to(emb.folder)]
        if outside:
            raise SpecError(str(emb.spec_path), [(emb.line_of("urdf"), "urdf",
                f"the URDF names meshes outside the YAML's folder {emb.folder}: {outside[:3]}; "
                "keep the URDF and its meshes under the YAML's folder")])

    def _check_against_urdf(self) -> None:
        spec, emb = self.spec, self.embodiment
        problems = []
        links = {link.name for link in self.urdf.robot.links}
        movable = {j.name for j in self.urdf.robot.joints if j.type in MOVABLE_TYPES}
        followers = {j.name: j.mimic.joint for j in self.urdf.robot.joints if j.mimic is not None and j.name in movable}
        all_joints = {j.name for j in self.urdf.robot.joints}

        def bad(key: tuple, msg: str) -> None:
            problems.append((emb.line_of(*key), ".".join(map(str, key)), msg))

        if spec.palm_link not in links:
            bad(("palm_link",), f"link {spec.palm_link!r} is not in the URDF; links: {', '.join(sorted(links))}")
        for i, j in enumerate(spec.joints):
            if j not in all_joints:
                bad(("joints", i), f"joint {j!r} is not in the URDF; movable joints: {', '.join(sorted(movable))}")
            elif j not in movable:
                bad(("joints", i), f"joint {j!r} is fixed in the URDF; list only movable joints")
            elif j in followers:
                bad(("joints", i), f"joint {j!r} follows {followers[j]!r} through <mimic> in the URDF: list "
                                   f"{followers[j]!r} only (the SDK derives its followers)")
        for j in spec.frozen_joints:
            if j not in movable:
                bad(("frozen_joints", j), f"joint {j!r} is not a movable URDF joint")
            elif j in followers:
                bad(("frozen_joints", j), f"joint {j!r} follows {followers[j]!r} through <mimic>: freeze the leader")
        for f, leader in followers.items():
            if leader not in movable:
                bad(("urdf",), f"<mimic> of joint {f!r} names {leader!r}, which is not a movable URDF joint")
        if len(self.mimic) < len(followers):
            bad(("urdf",), f"<mimic> joints follow each other in a cycle: "
                           f"{sorted(set(followers) - set(self.mimic))}")
        unlisted = sorted(movable - set(spec.joints) - set(spec.frozen_joints) - set(followers))
        if unlisted:
            bad(("joints",), f"movable URDF joints missing from `joints` (or `frozen_joints`): {unlisted}")
        for zi, zone in enumerate(spec.zones):
            for li, name in enumerate(zone.links):
                if name not in links:
                    bad(("zones", zi, "links", li), f"link {name!r} is not in the URDF; links: {', '.join(sorted(links))}")
            for hi, hs in enumerate(zone.where):
                if hs.frame not in links:
                    bad(("zones", zi, "where", hi, "frame"), f"frame {hs.frame!r} is not a URDF link")
            if zone.facing is not None and zone.facing.frame not in links:
                bad(("zones", zi, "facing", "frame"), f"frame {zone.facing.frame!r} is not a URDF link")
        for pi, pair in enumerate(spec.self_collision.ignore_pairs):
            for k, name in enumerate(pair):
                if name not in links:
                    bad(("self_collision", "ignore_pairs", pi, k), f"link {name!r} is not in the URDF")
        if not problems:
            for pose_name in ("open", "straight", "canonical"):
                pose = getattr(spec.poses, pose_name)
                for j, v in pose.items():
                    lo, hi = joint_range(self.urdf.joint_map[j])
                    if not (lo - 1e-6 <= v <= hi + 1e-6):
                        bad(("poses", pose_name, j), f"{v} rad is outside the joint limits [{lo}, {hi}]")
        if problems:
            raise SpecError(str(emb.spec_path), problems)

    def pose(self, name: str) -> Tensor:
        """(D,) a named pose ('open', 'straight', 'canonical'), radians."""
        values = getattr(self.spec.poses, name)
        return torch.tensor([values[j] for j in self.spec.joints], dtype=self.dtype, device=self.device)

    @cached_property
    def parent_of(self) -> dict[str, str]:
        """child link -> parent link, from the URDF joints."""
        return {j.child: j.parent for j in self.urdf.robot.joints}

    # -- kinematics ----------------------------------------------------------------
    def link_transforms(self, q: Tensor) -> Tensor:
        """T_palm_link for every link.

        Args:
            q: (B, D) joint values, spec order, radians.
        Returns:
            (B, L, 4, 4) with L = len(self.link_names), in the palm frame.
        """
        th = self._pk_base.expand(q.shape[0], -1).clone()
        th[:, self._spec_to_pk] = q.to(self.dtype)
        for follower, leader, multiplier, offset in self._mimic_order:
            th[:, follower] = multiplier * th[:, leader] + offset
        # The chain's (frames, B, 4, 4) tensor, our links picked by one index: its per-frame
        # Transform3d dict cost ~110 tensor ops per call (a tenth of an optimiser step's).
        T = self.chain.forward_kinematics_tensor(th)[self._fk_frames].transpose(0, 1)  # (B, L, 4, 4) root frame
        T_palm_root = torch.linalg.inv(T[:, self._palm_index])
        return T_palm_root[:, None] @ T

    def random_q(self, n: int, generator: torch.Generator | None = None) -> Tensor:
        """(n, D) joint values uniform in the joint limits."""
        u = torch.rand(n, self.dof, generator=generator, dtype=self.dtype).to(self.device)
        return self.lower + u * (self.upper - self.lower)

    def clamp(self, q: Tensor) -> Tensor:
        return torch.maximum(torch.minimum(q, self.upper), self.lower)

    def joint_dict(self, q: Tensor | np.ndarray, coupled: bool = True) -> dict[str, float]:
        """Joint name -> value for q (D,), spec order; with `coupled`, the <mimic> followers too
        (what a grasp record stores: every moving joint of the hand)."""
        values = {j: float(v) for j, v in zip(self.spec.joints, list(np.asarray(q, dtype=float)))}
        return values | self.coupled_values(q) if coupled and self.mimic else values
