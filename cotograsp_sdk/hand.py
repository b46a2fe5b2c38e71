"""`Hand`: one embodiment with everything the pipeline derives from it, built lazily.

    hand = load_hand("allegro")
    hand.model        # FK, joint limits            (kinematics/)
    hand.handprint    # N_H zone-labelled points    (handprint/)
    hand.collision    # self-collision test         (kinematics/)
    hand.workspace()  # canonical workspace, cached (handprint/)
    hand.topologies   # the templates as they apply to this hand (topology/)
    hand.recognise(q, T_palm_objectcentred, geometry)  # the one recogniser

Everything per-hand that the pipeline, the CLI, the bench and the dataset need goes
through this class: none of them builds a topology table or a contact test of its own.
"""

from __future__ import annotations

import copy
from functools import cached_property

import numpy as np
import torch
import trimesh

from cotograsp_sdk.embodiment.loading import Embodiment
from cotograsp_sdk.handprint.fingerprint import fingerprint
from cotograsp_sdk.handprint.handprint import BACKGROUND, DEFAULT_NUM_POINTS, Handprint, load_or_build_handprint
from cotograsp_sdk.handprint.workspace import Workspace, WorkspaceParams, load_or_build_workspace
from cotograsp_sdk.kinematics.hand_model import HandModel
from cotograsp_sdk.kinematics.surface import SelfCollision, even_surface_samples, link_meshes
from cotograsp_sdk.plugins.registry import embodiment_of
from cotograsp_sdk.topology.recognition import Recognition, observed_zones, recognise, touching
from cotograsp_sdk.topology.templates import HandTopologies, HandTopology, topologies_of
from cotograsp_sdk.tolerances import CONTACT_DISTANCE_M
from cotograsp_sdk.zones import ZONES


class Hand:
    def __init__(self, embodiment: Embodiment, num_handprint_points: int = DEFAULT_NUM_POINTS):
        self.embodiment = embodiment
        self.num_handprint_points = num_handprint_points
        self.model = HandModel(embodiment)  # checks the spec against the URDF
        self._workspaces: dict[WorkspaceParams, Workspace] = {}
        self._on: dict[torch.device, Hand] = {}  # on(): this hand's copies on other devices

    @property
    def name(self) -> str:
        return self.embodiment.name

    @property
    def spec(self):
        return self.embodiment.spec

    @cached_property
    def meshes(self) -> dict[str, trimesh.Trimesh]:
        return link_meshes(self.model)

    @cached_property
    def handprint(self) -> Handprint:
        return load_or_build_handprint(self.model, self.num_handprint_points)

    @cached_property
    def fingerprint(self) -> dict:
        """The hand as the network sees it, without names (handprint/fingerprint.py)."""
        return fingerprint(self)

    @cached_property
    def surface(self) -> Handprint:
        """Even samples of every link's whole surface, about 5 mm apart: what E_pen keeps out of
        the object. A Handprint for its FK (link-sorted blocks); every point is zone BACKGROUND,
        as these are not contact zones."""
        s = even_surface_samples(self.model, self.meshes)
        return Handprint(s.points, s.normals, s.link_index, torch.full_like(s.link_index, BACKGROUND))

    @cached_property
    def collision(self) -> SelfCollision:
        return SelfCollision(self.model, self.meshes)

    @cached_property
    def topologies(self) -> HandTopologies:
        return topologies_of(self.embodiment)

    def on(self, device: torch.device | str) -> "Hand":
        """This hand with its FK, handprint, whole surface and self-collision test on `device`
        (what the optimiser reads), made once per device; on the hand's own device, itself."""
        device = torch.device(device)
        if device == self.model.device:
            return self
        if device not in self._on:
            self._on[device] = self.copy_on(device)
        return self._on[device]

    def copy_on(self, device: torch.device) -> "Hand":
        """A copy of this hand whose FK, handprint, whole surface and self-collision test are on
        `device`, the rest shared (on() keeps one per device)."""
        from cotograsp_sdk.device import on_device

        other = copy.copy(self)
        other.model = HandModel(self.embodiment, device)
        other.__dict__["handprint"] = on_device(self.handprint, device)
        other.__dict__["surface"] = on_device(self.surface, device)
        collision = on_device(self.collision, device)
        collision.hand = other.model  # its cached rest gaps are computed from the model
        other.__dict__["collision"] = collision
        other._on = {}
        return other

    def topology(self, name: str) -> HandTopology:
        """`M3`, `m3` or `F24` on this hand; unknown or unsupported names list the valid ones."""
        return self.topologies.get(name)

    def handprint_at(self, q) -> torch.Tensor:
        """Handprint points at joints q ((D,) or (B, D) radians, spec order): (B, N, 3) xyz, palm frame, metres."""
        q = q.float() if torch.is_tensor(q) else torch.as_tensor(np.asarray(q, dtype=np.float32))
        with torch.no_grad():
            return self.handprint.at(self.model, q.reshape(-1, self.model.dof), normals=False)

    def handprint_in_object(self, q, T_palm_objectcentred: np.ndarray) -> torch.Tensor:
        """(N, 3) handprint points at joints q (D,) in the object's centred frame (metres);
        `T_palm_objectcentred` (4, 4) places that frame in the palm frame."""
        T_op = torch.tensor(np.linalg.inv(T_palm_objectcentred), dtype=torch.float32)
        return self.handprint_at(q)[0] @ T_op[:3, :3].T + T_op[:3, 3]

    def contacts(self, points_objectcentred: torch.Tensor, geometry) -> torch.Tensor:
        """(N,) bool: which handprint points (N, 3), object centred frame (handprint_in_object),
        touch the object by the one contact rule (topology/recognition.py `touching`: within
        CONTACT_DISTANCE_M of its dense surface samples, or inside it). `geometry`: its ObjectGeometry."""
        dist = geometry.surface_distance(points_objectcentred, 2 * CONTACT_DISTANCE_M)  # +inf: too far to touch
        return touching(dist, geometry.signed_distance(points_objectcentred))

    def recognise(self, q, T_palm_objectcentred: np.ndarray, geometry) -> Recognition:
        """The topology a grasp at joints q realises (asymmetric Tversky over the zones in contact)."""
        return self.recognise_points(self.handprint_in_object(q, T_palm_objectcentred), geometry)

    def recognise_points(self, points_objectcentred: torch.Tensor, geometry) -> Recognition:
        """As `recognise`, from handprint points already placed in the object's centred frame."""
        mask = self.contacts(points_objectcentred, geometry)
        return recognise(observed_zones(self.handprint.zone, mask), self.topologies)

    def measured_finger_direction(self) -> np.ndarray:
        """(3,) unit, palm frame: from the palm towards the fingers at the straight pose: from the
        centre of the palm's handprint points to that of the fingers' (the thumb left out: it
        sits beside the palm, and on Allegro its many points pulled the mean 70 deg off),
        orthogonal to the palm normal. Read from the hand's geometry, so no hand's axes are
        assumed; validation checks the spec's pose_sampling.finger_direction against it."""
        n = np.asarray(self.spec.palm_direction, dtype=float)
        n = n / np.linalg.norm(n)
        pts = self.handprint_at(self.model.pose("straight"))[0].numpy()
        part = np.array([ZONES[int(z)][1] for z in self.handprint.zone])
        fingers = ~np.isin(part, ["palm", "thumb"])
        if not fingers.any():  # a thumb-only hand: the thumb is the finger
            fingers = part != "palm"
        palm = pts[part == "palm"].mean(0) if (part == "palm").any() else np.zeros(3)
        d = pts[fingers].mean(0) - palm
        d = d - n * (d @ n)
        if np.linalg.norm(d) < 1e-6:  # degenerate: any direction orthogonal to n
            d = np.cross(n, [1.0, 0, 0] if abs(n[0]) < 0.9 else [0, 1.0, 0])
        return d / np.linalg.norm(d)

    def workspace(self, params: WorkspaceParams = WorkspaceParams(), progress=None) -> Workspace:
        """The hand's workspace, built on first use (`progress(done, total)`: see build_workspace)."""
        if params not in self._workspaces:
            self._workspaces[params] = load_or_build_workspace(self.model, self.handprint, self.collision, params,
                                                               progress)
        return self._workspaces[params]


def load_hand(name_or_path: str, **kwargs) -> Hand:
    """A hand by registered name, or from a YAML path (not registered)."""
    return Hand(embodiment_of(name_or_path), **kwargs)
