"""The PyBullet physics check of one grasp (evaluation.md, seed section G).

The palm frame is the world frame: the hand's base is fixed so that its palm sits at the
origin, the object (100 g, convex decomposition) is placed at T_palm_object, gravity is
off. Joints start at the pre-grasp (0.9 q, clamped), close to q, then to the squeezed q
under position control capped by the URDF's efforts. After settling, a constant force
pushes the object along +x, -x, +y, -y, +z, -z for `hold_s` each. Success: the object
stays within 2 cm of its settled position (and, for `strict`, turns less than 15 deg),
and no hand-object contact force exceeds 500 N.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field

import numpy as np
import pybullet as p
from scipy.spatial.transform import Rotation

from cotograsp_sdk.hand import Hand
from cotograsp_sdk.objects.geometry import ObjectGeometry
from cotograsp_sdk.physics.protocol import DIRECTIONS, Protocol

#: Pre-grasp as a fraction of the grasp joints (peers' 0.9 q convention).
PREGRASP_FRACTION = 0.9
#: Position-control gains (unitless in pybullet; the effort cap limits grip strength).
POSITION_GAIN, VELOCITY_GAIN = 0.3, 1.0


@dataclass
class SimResult:
    success: bool
    reason: str
    displacement_m: dict = field(default_factory=dict)  # per direction, max during the hold
    rotation_deg: dict = field(default_factory=dict)
    max_contact_force_n: float = 0.0
    penetration_m: float = 0.0  # deepest hand-object contact after settling
    contacts: int = 0
    wall_s: float = 0.0

    def to_dict(self) -> dict:
        d = asdict(self)
        return {k: (round(v, 6) if isinstance(v, float) else v) for k, v in d.items()}


class HandSimulator:
    """One PyBullet client with one hand loaded; simulate many grasps with it."""

    def __init__(self, hand: Hand):
        self.hand = hand
        self.client = p.connect(p.DIRECT)
        self.body = None

    def close(self) -> None:
        p.disconnect(self.client)

    def _setup(self, proto: Protocol) -> None:
        c = self.client
        p.resetSimulation(physicsClientId=c)
        p.setGravity(0, 0, 0, physicsClientId=c)
        p.setTimeStep(proto.time_step_s, physicsClientId=c)
        p.setPhysicsEngineParameter(numSolverIterations=proto.solver_iterations, deterministicOverlappingPairs=1,
                                    physicsClientId=c)
        hand = self.hand
        root = next(i for i, n in enumerate(hand.model.link_names) if n not in hand.model.parent_of)  # URDF root
        T_palm_root = hand.model.link_transforms(hand.model.pose("straight")[None])[0, root].numpy()
        pos, orn = T_palm_root[:3, 3], _quat(T_palm_root[:3, :3])
        flags = p.URDF_USE_SELF_COLLISION | p.URDF_USE_INERTIA_FROM_FILE
        self.body = p.loadURDF(str(hand.embodiment.urdf_path), pos, orn, useFixedBase=True, flags=flags, physicsClientId=c)
        names = {p.getJointInfo(self.body, i, physicsClientId=c)[1].decode(): i for i in range(p.getNumJoints(self.body, physicsClientId=c))}
        self.link_index = {p.getJointInfo(self.body, i, physicsClientId=c)[12].decode(): i for i in names.values()}
        self.link_index[p.getBodyInfo(self.body, physicsClientId=c)[0].decode()] = -1
        self.joint_ids = [names[j] for j in hand.spec.joints]
        self.efforts = [max(p.getJointInfo(self.body, i, physicsClientId=c)[10], 0.1) for i in self.joint_ids]
        for a, b in [tuple(x) for x in hand.spec.self_collision.ignore_pairs] + self._adjacent_pairs():
            if a in self.link_index and b in self.link_index:
                p.setCollisionFilterPair(self.body, self.body, self.link_index[a], self.link_index[b], 0, physicsClientId=c)
        for i in range(-1, p.getNumJoints(self.body, physicsClientId=c)):
            p.changeDynamics(self.body, i, lateralFriction=proto.friction, spinningFriction=proto.spinning_friction,
                             rollingFriction=0.0, jointDamping=0.0, physicsClientId=c)
        for i in self.joint_ids:  # revolute joints start with velocity motors on: switch them off
            p.setJointMotorControl2(self.body, i, p.VELOCITY_CONTROL, force=0, physicsClientId=c)

    def _adjacent_pairs(self) -> list[tuple[str, str]]:
        """Links that touch by construction: through geometry-less links, or a grandparent."""
        col = self.hand.collision
        return [(col.link_names[int(i)], col.link_names[int(j)]) for i, j in col.pairs
                if self._near_in_tree(col.link_names[int(i)], col.link_names[int(j)])]

    def _near_in_tree(self, a: str, b: str) -> bool:
        parent = self.hand.model.parent_of
        return parent.get(parent.get(a, ""), None) == b or parent.get(parent.get(b, ""), None) == a

    def _set_targets(self, q: np.ndarray) -> None:
        p.setJointMotorControlArray(self.body, self.joint_ids, p.POSITION_CONTROL, targetPositions=list(q),
                                    forces=self.efforts, positionGains=[POSITION_GAIN] * len(q),
                                    velocityGains=[VELOCITY_GAIN] * len(q), physicsClientId=self.client)

    def run(self, q: np.ndarray, q_squeeze: np.ndarray, T_palm_object: np.ndarray, geometry: ObjectGeometry,
            proto: Protocol, initial_penetration_m: float) -> SimResult:
        t0 = time.perf_counter()
        if initial_penetration_m > proto.max_initial_penetration_m:
            return SimResult(False, f"initial penetration {initial_penetration_m * 1000:.1f} mm > "
                                    f"{proto.max_initial_penetration_m * 1000:.0f} mm")
        c = self.client
        self._setup(proto)
        lower, upper = self.hand.model.lower.numpy(), self.hand.model.upper.numpy()
        q_pre = np.clip(PREGRASP_FRACTION * q, lower, upper)
        for i, v in zip(self.joint_ids, q_pre):
            p.resetJointState(self.body, i, float(v), physicsClientId=c)
        col = p.createCollisionShape(p.GEOM_MESH, fileName=str(geometry.convex_decomposition()), physicsClientId=c)
        obj = p.createMultiBody(proto.object_mass_kg, col, -1, T_palm_object[:3, 3], _quat(T_palm_object[:3, :3]), physicsClientId=c)
        p.changeDynamics(obj, -1, lateralFriction=proto.friction, spinningFriction=proto.spinning_friction,
                         rollingFriction=0.0, linearDamping=0.0, angularDamping=0.0, physicsClientId=c)
        dt = proto.time_step_s
        res = SimResult(True, "held")

        def step(n: int, force=None) -> bool:
            for _ in range(n):
                if force is not None:
                    pos, _ = p.getBasePositionAndOrientation(obj, physicsClientId=c)
                    p.applyExternalForce(obj, -1, force, pos, p.WORLD_FRAME, physicsClientId=c)
                p.stepSimulation(physicsClientId=c)
                for cp in p.getContactPoints(self.body, obj, physicsClientId=c):
                    res.max_contact_force_n = max(res.max_contact_force_n, cp[9])
                if time.perf_counter() - t0 > proto.wall_limit_s:
                    return False
            return True

        n_close = int(proto.close_s / dt)
        for k in range(1, 11):  # ramp the targets: pre-grasp -> grasp -> squeeze
            self._set_targets(q_pre + (q - q_pre) * k / 10)
            step(n_close // 10)
        for k in range(1, 11):
            self._set_targets(q + (q_squeeze - q) * k / 10)
            step(n_close // 10)
        step(int(proto.settle_s / dt))
        pos0, orn0 = p.getBasePositionAndOrientation(obj, physicsClientId=c)
        contacts = p.getContactPoints(self.body, obj, physicsClientId=c)
        res.contacts = len(contacts)
        res.penetration_m = max([-cp[8] for cp in contacts] + [0.0])
        for d in DIRECTIONS:
            force = [proto.force_n * x for x in d]
            name = "".join(("+" if x > 0 else "-") + a for x, a in zip(d, "xyz") if x)
            worst, worst_rot = 0.0, 0.0
            for _ in range(int(proto.hold_s / dt / 50)):
                if not step(50, force):
                    res.success, res.reason = False, f"over the {proto.wall_limit_s:.0f} s time limit"
                    break
                pos, orn = p.getBasePositionAndOrientation(obj, physicsClientId=c)
                worst = max(worst, float(np.linalg.norm(np.subtract(pos, pos0))))
                worst_rot = max(worst_rot, _angle_deg(orn0, orn))
            res.displacement_m[name] = round(worst, 5)
            res.rotation_deg[name] = round(worst_rot, 3)
            if worst >= proto.max_displacement_m and res.success:
                res.success, res.reason = False, f"moved {worst * 100:.1f} cm under {name}"
        if res.success and proto.max_rotation_deg is not None and max(res.rotation_deg.values()) >= proto.max_rotation_deg:
            res.success, res.reason = False, f"turned {max(res.rotation_deg.values()):.0f} deg"
        if res.max_contact_force_n > proto.max_contact_force_n:
            res.success, res.reason = False, f"contact force {res.max_contact_force_n:.0f} N > {proto.max_contact_force_n:.0f} N"
        res.wall_s = time.perf_counter() - t0
        return res


def _quat(R: np.ndarray) -> list[float]:
    """Rotation matrix -> pybullet quaternion (x, y, z, w)."""
    return [float(v) for v in Rotation.from_matrix(R).as_quat()]


def _angle_deg(q0, q1) -> float:
    dot = abs(sum(a * b for a, b in zip(q0, q1)))
    return math.degrees(2 * math.acos(min(1.0, dot)))


def simulate_record(sim: HandSimulator, obj, geometry: ObjectGeometry, grasp: dict, proto: Protocol) -> dict:
    """Simulate one grasp record (docs/grasp_file.md) of `obj`; returns SimResult.to_dict().

    Uses the record's joints, squeezed joints (the joints when absent), T_palm_object in the
    object's file frame and max_penetration_mm (for the initial-penetration gate)."""
    joints = sim.hand.spec.joints
    q = np.array([grasp["joints"][j] for j in joints])
    qs = np.array([grasp.get("squeezed_joints", grasp["joints"])[j] for j in joints])
    T = np.asarray(grasp["T_palm_object"]) @ obj.T_original_centred  # centred frame -> palm
    return sim.run(q, qs, T, geometry, proto, grasp.get("max_penetration_mm", 0.0) / 1000.0).to_dict()
