"""`coto view --hand NAME`: one hand's zones (the surface patches), its handprint points and
its canonical workspace, at a chosen pose."""

from __future__ import annotations

import numpy as np

from cotograsp_sdk.render.scene import hand_meshes
from cotograsp_sdk.viewer.nodes import WORKSPACE_POINT_SIZE_M, HandNodes, frame_camera, zone_points
from cotograsp_sdk.zones import ZONES

POSES = ("straight", "open", "canonical")


class HandView:
    def __init__(self, server, hand):
        self.server, self.hand = server, hand
        self.nodes = HandNodes(server, hand)
        self.nodes.show_zones(True)
        gui = server.gui
        zones = hand.handprint.zone_ids()
        gui.add_markdown(f"**{hand.name}**: {hand.model.dof} joints, {len(zones)} zones, "
                         f"{hand.handprint.num_points} handprint points\n\n"
                         + "\n".join(f"- {z} {ZONES[z][0]}" for z in zones))
        self.pose = gui.add_dropdown("pose", POSES, initial_value="straight")
        self.zones = gui.add_checkbox("zone colours", True)
        self.handprint = gui.add_checkbox("handprint points", False)
        self.workspace = gui.add_checkbox("workspace points", False,
                                          hint="the canonical workspace the network predicts on (built on first use, ~30 s)")
        self.cloud = self.ws_cloud = None
        self.pose.on_update(lambda _: self.show_pose())
        self.zones.on_update(lambda _: self.nodes.show_zones(self.zones.value))
        self.handprint.on_update(lambda _: self.show_pose())
        self.workspace.on_update(lambda _: self.show_workspace())
        self.show_pose()
        verts = np.concatenate([m.vertices for m in hand_meshes(hand, hand.model.pose("straight").numpy())])
        centre = (verts.max(0) + verts.min(0)) / 2
        frame_camera(server, hand, centre, float(np.linalg.norm(verts.max(0) - verts.min(0))) / 2)

    def show_pose(self) -> None:
        q = self.hand.model.pose(self.pose.value)
        self.nodes.set_joints(q.numpy())
        if self.cloud is not None:
            self.cloud.remove()
            self.cloud = None
        if self.handprint.value:
            pts = self.hand.handprint_at(q)[0].numpy()
            self.cloud = zone_points(self.server, "/handprint", pts, self.hand.handprint.zone.numpy())

    def show_workspace(self) -> None:
        if self.ws_cloud is None and self.workspace.value:
            pts = self.hand.workspace().points.numpy()
            order = np.linspace(0, 1, len(pts))  # colour = position along the Hilbert order
            colours = (np.stack([order, 0.4 + 0 * order, 1 - order], 1) * 255).astype(np.uint8)
            self.ws_cloud = self.server.scene.add_point_cloud("/workspace", pts.astype(np.float32), colours,
                                                              point_size=WORKSPACE_POINT_SIZE_M, point_shape="circle")
        if self.ws_cloud is not None:
            self.ws_cloud.visible = self.workspace.value
