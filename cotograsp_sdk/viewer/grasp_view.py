"""`coto view FILE.json`: a grasp file in the browser. A list of its grasps with their
topology, checks and simulation outcomes; a slider through pre-grasp (the approach pose),
grasp and squeeze; zone colours and contact points on and off; with a protocol, the PyBullet
run of the selected grasp replayed frame by frame (physics/simulate.py TraceFrame)."""

from __future__ import annotations

import threading
import time
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from cotograsp_sdk.render.scene import OBJECT_FRAME_MARGIN
from cotograsp_sdk.viewer.nodes import HandNodes, add_object, frame_camera, place, zone_points

#: Replay frame period (s): the trace holds one frame per 1/60 s of simulated time, so the
#: replay runs at the simulation's own speed (a protocol's run lasts 3-7 s).
REPLAY_FRAME_S = 1 / 60


def grasp_table(grasp_file) -> str:
    """The grasp list as markdown: one row per grasp."""
    protocols = sorted({p for g in grasp_file.grasps for p in g.simulation})
    head = "| # | requested | recognised | checks passed |" + "".join(f" {p} |" for p in protocols)
    rows = [head, "|---|---|---|---|" + "---|" * len(protocols)]
    for i, g in enumerate(grasp_file.grasps):
        r = g.recognition
        done = [v for v in g.checks.model_dump().values() if v is not None]
        checks = f"{sum(done)}/{len(done)}" if done else "-"
        sims = "".join(f" {'held' if g.simulation[p].success else 'failed'} |" if p in g.simulation else " - |"
                       for p in protocols)
        rows.append(f"| {i} | {g.requested_topology} | {r.label if r else '-'} | {checks} |{sims}")
    return "\n".join(rows)


def grasp_details(g) -> str:
    r = g.recognition
    lines = [f"**requested** {g.requested_topology}; **recognised** "
             + (f"{r.label} (score {r.score:.2f}, zones {r.observed_zones})" if r else "-"),
             f"max penetration {g.max_penetration_mm:.1f} mm"
             + (f"; contact imbalance {g.contact_imbalance:.2f}" if g.contact_imbalance is not None else "")]
    for name, sim in g.simulation.items():
        moved = ", ".join(f"{d} {v * 100:.1f} cm" for d, v in sim.displacement_m.items())
        lines.append(f"**{name}**: {'held' if sim.success else 'failed'} ({sim.reason}); moved under each push: {moved or '-'}")
    return "\n\n".join(lines)


class GraspFileView:
    def __init__(self, server, path: Path, sim_protocol: str | None = None):
        from cotograsp_sdk.grasp_file import check_for_hand, read_grasp_file
        from cotograsp_sdk.hand import load_hand
        from cotograsp_sdk.objects.geometry import ObjectGeometry
        from cotograsp_sdk.objects.loading import load_object

        path = Path(path)
        self.file = read_grasp_file(path)
        self.hand = load_hand(self.file.hand)
        check_for_hand(self.file, self.hand, f"grasp file {path}")
        if not self.file.grasps:
            from cotograsp_sdk.errors import CotoError

            raise CotoError(f"grasp file {path}: no grasps to show")
        from cotograsp_sdk.physics.batch import object_path

        obj_path = object_path(self.file, path.resolve().parent)
        self.obj = load_object(obj_path, total_scale=self.file.object.scale)  # the file records the total scale
        self.geometry = ObjectGeometry(self.obj)
        self.server, self.protocol = server, sim_protocol
        self._contacts: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self._traces: dict[int, tuple[list, object]] = {}
        self._lock = threading.Lock()

        self.hand_nodes = HandNodes(server, self.hand)
        self.object = add_object(server, self.obj)
        self.contact_cloud = None
        gui = server.gui
        gui.add_markdown(f"**{len(self.file.grasps)} grasps** of {obj_path.name} by {self.hand.name}\n\n{grasp_table(self.file)}")
        labels = [self._label(i, g) for i, g in enumerate(self.file.grasps)]
        self.choice = gui.add_dropdown("grasp", labels, initial_value=labels[0])
        self.motion = gui.add_slider("motion", 0.0, 2.0, 0.02, 1.0, marks=((0.0, "pre-grasp"), (1.0, "grasp"), (2.0, "squeeze")),
                                     hint="0 pre-grasp at the approach pose, 1 the grasp, 2 the squeeze")
        self.zones = gui.add_checkbox("zone colours", True)
        self.show_contacts = gui.add_checkbox("contact points", True)
        self.details = gui.add_markdown("")
        self.choice.on_update(lambda _: self.select(self._index()))
        self.motion.on_update(lambda _: self.show_motion())
        self.zones.on_update(lambda _: self.hand_nodes.show_zones(self.zones.value))
        self.show_contacts.on_update(lambda _: self._contacts_visible())
        if sim_protocol:
            with gui.add_folder(f"simulation ({sim_protocol})"):
                self.sim_time = gui.add_slider("frame", 0, 1, 1, 0, hint="the PyBullet run, one frame per 1/60 s")
                self.play = gui.add_button("play")
                self.sim_readout = gui.add_markdown("")
            self.sim_time.on_update(lambda _: self.show_frame())
            self.play.on_click(lambda _: threading.Thread(target=self._play, daemon=True).start())
        self.hand_nodes.show_zones(True)
        self.select(0)
        verts = self.obj.mesh.vertices if self.obj.mesh is not None else self.obj.points
        T = self.file.grasps[0].T_palm_objectcentred(self.obj)
        focus = T[:3, :3] @ ((verts.max(0) + verts.min(0)) / 2) + T[:3, 3]
        frame_camera(server, self.hand, focus, float(np.linalg.norm(verts.max(0) - verts.min(0))) * OBJECT_FRAME_MARGIN / 2)

    @staticmethod
    def _label(i: int, g) -> str:
        r = g.recognition
        sims = ", ".join(f"{p} {'held' if s.success else 'failed'}" for p, s in g.simulation.items())
        return f"{i}: {g.requested_topology} -> {r.label if r else '-'}" + (f" ({sims})" if sims else "")

    def _index(self) -> int:
        return int(str(self.choice.value).split(":", 1)[0])

    def select(self, i: int) -> None:
        g = self.file.grasps[i]
        self.details.content = grasp_details(g)
        points, zone = self.contacts(i)
        if self.contact_cloud is not None:
            self.contact_cloud.remove()
        self.contact_cloud = zone_points(self.server, "/contacts", points, zone, visible=self.show_contacts.value)
        self.show_motion()
        if self.protocol:
            self.sim_readout.content = f"simulating grasp {i} under {self.protocol} ..."
            threading.Thread(target=self._simulate, args=(i,), daemon=True).start()

    def contacts(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        """(K, 3) palm frame handprint points in contact at grasp i's joints and (K,) their zones."""
        if i not in self._contacts:
            g = self.file.grasps[i]
            q = g.q(self.hand)
            touching = self.hand.contacts(self.hand.handprint_in_object(q, g.T_palm_objectcentred(self.obj)), self.geometry).numpy()
            self._contacts[i] = (self.hand.handprint_at(q)[0].numpy()[touching], self.hand.handprint.zone.numpy()[touching])
        return self._contacts[i]

    def _contacts_visible(self) -> None:
        if self.contact_cloud is not None:
            self.contact_cloud.visible = self.show_contacts.value and self.motion.value >= 1.0

    def show_motion(self) -> None:
        """Pose the hand and the object at the motion slider's value."""
        g, s = self.file.grasps[self._index()], float(self.motion.value)
        T_grasp = g.T_palm_objectcentred(self.obj)
        if s <= 1.0:
            q = g.q(self.hand, "pregrasp_joints") * (1 - s) + g.q(self.hand) * s
            T_far = (np.asarray(g.T_palm_objectfile_approach) @ self.obj.T_original_centred
                     if g.T_palm_objectfile_approach is not None else T_grasp)
            T = _between(T_far, T_grasp, s)
        else:
            q = g.q(self.hand) * (2 - s) + g.q(self.hand, "squeezed_joints") * (s - 1)
            T = T_grasp
        self.hand_nodes.set_joints(q)
        place(self.object, T)
        self._contacts_visible()

    # -- the PyBullet replay ---------------------------------------------------------
    def _simulate(self, i: int) -> None:
        from cotograsp_sdk.physics.protocol import protocol
        from cotograsp_sdk.physics.simulate import HandSimulator, simulate_record

        with self._lock:
            if i not in self._traces:
                frames: list = []
                sim = HandSimulator(self.hand)
                try:
                    outcome = simulate_record(sim, self.obj, self.geometry, self.file.grasps[i], protocol(self.protocol), trace=frames)
                finally:
                    sim.close()
                self._traces[i] = (frames, outcome)
        if i != self._index():
            return
        frames, outcome = self._traces[i]
        self.sim_time.max = len(frames) - 1
        self.sim_time.value = 0
        self.sim_readout.content = (f"grasp {i}: {'held' if outcome.success else 'failed'} ({outcome.reason}); "
                                    f"{len(frames)} frames: move the frame slider or press play")

    def show_frame(self) -> None:
        trace = self._traces.get(self._index())
        if not trace:
            return
        frames, outcome = trace
        f = frames[min(int(self.sim_time.value), len(frames) - 1)]
        T = np.eye(4)
        T[:3, :3] = Rotation.from_quat(f.object_quaternion).as_matrix()
        T[:3, 3] = f.object_position
        self.hand_nodes.set_joints(np.asarray(f.joints))
        place(self.object, T)
        if self.contact_cloud is not None:
            self.contact_cloud.visible = False  # the contacts were the grasp's, not the simulation's
        moved = np.linalg.norm(np.subtract(f.object_position, frames[0].object_position))
        self.sim_readout.content = (f"**{f.phase}**, t = {f.t_s:.2f} s, object moved {moved * 100:.1f} cm from where "
                                    f"it was placed; outcome: {'held' if outcome.success else 'failed'} ({outcome.reason})")

    def _play(self) -> None:
        trace = self._traces.get(self._index())
        if not trace:
            return
        for k in range(int(self.sim_time.value), len(trace[0])):
            self.sim_time.value = k
            time.sleep(REPLAY_FRAME_S)


def _between(T0: np.ndarray, T1: np.ndarray, s: float) -> np.ndarray:
    """The pose a fraction s of the way from T0 to T1 (positions linear, rotations slerped)."""
    T = np.eye(4)
    T[:3, 3] = T0[:3, 3] * (1 - s) + T1[:3, 3] * s
    T[:3, :3] = Slerp([0, 1], Rotation.from_matrix([T0[:3, :3], T1[:3, :3]]))(s).as_matrix()
    return T
