"""`Hand`: one embodiment with everything the pipeline derives from it, built lazily.

    hand = load_hand("allegro")
    hand.model        # FK, joint limits            (kinematics/)
    hand.handprint    # N_H zone-labelled points    (handprint/)
    hand.collision    # self-collision test         (kinematics/)
    hand.workspace()  # canonical workspace, cached (handprint/)
"""

from __future__ import annotations

from functools import cached_property

import trimesh

from cotograsp_sdk.embodiment.loading import Embodiment, load_embodiment
from cotograsp_sdk.handprint.handprint import DEFAULT_NUM_POINTS, Handprint, build_handprint
from cotograsp_sdk.handprint.workspace import Workspace, WorkspaceParams, load_or_build_workspace
from cotograsp_sdk.kinematics.hand_model import HandModel
from cotograsp_sdk.kinematics.surface import SelfCollision, link_meshes
from cotograsp_sdk.plugins.registry import get_embodiment


class Hand:
    def __init__(self, embodiment: Embodiment, num_handprint_points: int = DEFAULT_NUM_POINTS):
        self.embodiment = embodiment
        self.num_handprint_points = num_handprint_points
        self.model = HandModel(embodiment)  # checks the spec against the URDF
        self._workspaces: dict[WorkspaceParams, Workspace] = {}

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
        return build_handprint(self.model, self.num_handprint_points)

    @cached_property
    def collision(self) -> SelfCollision:
        return SelfCollision(self.model, self.meshes)

    def workspace(self, params: WorkspaceParams = WorkspaceParams()) -> Workspace:
        if params not in self._workspaces:
            self._workspaces[params] = load_or_build_workspace(self.model, self.handprint, self.collision, params)
        return self._workspaces[params]


def load_hand(name_or_path: str, **kwargs) -> Hand:
    """A hand by registered name, or from a YAML path (not registered)."""
    if name_or_path.endswith((".yaml", ".yml")):
        return Hand(load_embodiment(name_or_path), **kwargs)
    return Hand(get_embodiment(name_or_path), **kwargs)
