"""The PyBullet physics check of one grasp (evaluation.md, seed section G; docs/physics.md).

The palm frame is the world frame: the hand's base is fixed so that its palm sits at the
origin, the object (100 g, convex decomposition) is placed at T_palm_object, gravity is
off. Joints start at the pre-grasp (each finger opened until it is clear of the object) and
close to q, each finger's torques capped as in the closing below (a finger whose q lies inside
the object presses on it instead of driving in at full effort). Then every finger within
CLOSING_REACH_M of the object closes onto it with its joint torques capped so that it presses
with forces about the hand's `squeeze.contact_force_n` that balance on the object (the
protocol's `closing` "balanced", closing_forces.py) or with that force itself ("force"),
planned CLOSING_PLANS times, so that a finger follows an object another one pushed, and holds
that ("squeeze" drives to the record's squeezed joints at full URDF effort instead, for
ablation). After settling, a constant force pushes the object along +x, -x, +y, -y, +z, -z
for `hold_s` each. Success: the object stays within 2 cm of its settled position (and, for
`strict`, turns less than 15 deg), and no hand-object contact force exceeds 500 N.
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
from cotograsp_sdk.physics.closing_forces import balanced_forces, least_push_forces
from cotograsp_sdk.physics.outcome import LOST_CONTACT, lost_contact
from cotograsp_sdk.physics.protocol import DIRECTIONS, PROTOCOLS, Protocol
from cotograsp_sdk.record import GraspRecord, SimulationRecord
from cotograsp_sdk.tolerances import CLOSING_REACH_M

#: Pre-grasp: each finger opened along the way from the grasp q to the hand's `open` pose,
#: by the first of these fractions (0 = the grasp itself, 1 = fully open) at which PyBullet
#: sees that finger and the object overlap by at most PREGRASP_MAX_OVERLAP_M (else by the
#: least-overlapping one). Spawning the object into overlapping links (even 0.9 q, the peers'
#: convention) made the solver fire impulses of 10^3-10^5 N in the first step and throw the
#: object out; opening the whole hand together swung the Shadow thumb into the object.
PREGRASP_OPENING = (0.1, 0.2, 0.3, 0.5, 0.7, 1.0)
PREGRASP_MAX_OVERLAP_M = 0.001
#: A finger that no opening clears (on the Shadow hand the `open` pose swings the thumb into
#: the object: 42 of 67 iteration-cell pre-grasps overlapped it by more than 1 mm, most of
#: them deeper than the grasp itself, and the first step threw the object at ~0.15 m/s) backs
#: away instead: its deepest overlapping point is moved straight out of the object (the
#: finger's Jacobian transposed), this far past the surface, at most PREGRASP_RETREAT_STEPS
#: times.
PREGRASP_RETREAT_CLEARANCE_M = 0.002
PREGRASP_RETREAT_STEPS = 8
#: Hand links whose collision shapes PyBullet sees overlapping by more than this at the
#: straight pose (metres) never collide with each other in the check: the overlap is the
#: convex hulls of the meshes, not the hand (the spec's own self-collision test passed at that
#: pose), and the solver pushed such links apart every step. On the Fourier hand the
#: neighbouring proximal phalanges overlap by 0.6-0.9 mm: their joints spun at 40-65 rad/s
#: and threw the object 4-54 cm. The shipped Allegro and Shadow hands have no such pair.
REST_OVERLAP_IGNORED_M = 0.0001
#: Torque (N m) of a URDF joint that declares no effort (effort="0", as the Fourier hand's do):
#: enough to move a finger, too little to hold much; `validate` warns about such joints.
MIN_JOINT_EFFORT_NM = 0.1
#: Joint speed limit (rad/s) for URDF joints that declare none (velocity="0").
DEFAULT_MAX_JOINT_SPEED = 3.0
#: Each closing finger's target lies this far past the object's surface (metres): far enough
#: that the torque cap, not the target, sets the force; close enough that a finger whose
#: opposite one yields under a push stops within 1 cm (the success test allows 2 cm).
CLOSING_PRESS_M = 0.005
#: Times the closing is planned over close_s, from the current state: a finger not touching
#: (one whose object another finger pushed away) follows the object instead of stopping at
#: its first target; a touching finger keeps the target it presses with (re-targeting it too
#: pushed pinched objects out). On the iteration grasps, 5 plans instead of 1 held Allegro
#: 52 -> 62 of 88 under strict, 76 -> 83 under cotograsp; Shadow 11 -> 13 of 67 and 46 -> 52.
CLOSING_PLANS = 5
#: Joint targets move in this many equal stages over close_s (the approach, and the closing
#: plans together), so that no finger is driven at a step change; the closing plans share
#: them, so CLOSING_PLANS must divide it.
RAMP_STAGES = 10
if RAMP_STAGES % CLOSING_PLANS:
    raise ValueError(f"CLOSING_PLANS = {CLOSING_PLANS} must divide RAMP_STAGES = {RAMP_STAGES}")
#: The approach (pre-grasp -> grasp) caps the torques of every finger with a link this close to
#: the object at the pre-grasp (metres: any finger that could reach it) as the closing does. At
#: full URDF effort a finger whose grasp joints lie inside the object (the final check allows
#: 5 mm) shoved it: on the Shadow iteration grasps 20 of 48 lost under strict had moved >= 1 cm
#: before the closing began; capped, 19 of 66 held instead of 14 (cotograsp 45 and 45; Allegro
#: strict 61 and 61 of 88, cotograsp 83 -> 82).
APPROACH_REACH_M = 0.1
#: A palm (non-finger) contact point this close to the object (metres) pushes back in the balance.
PALM_TOUCH_M = 0.001
#: Torques are scaled by the contacts' distance from the object's centre, at least this (metres).
BALANCE_MIN_RADIUS_M = 0.01
#: Smallest torque cap of a closing joint (N m): a joint with almost no lever on the contact
#: still holds its position against friction.
MIN_CLOSING_TORQUE_NM = 0.05
#: Friction coefficient of the hand's links (unitless). PyBullet multiplies the coefficients of
#: the two bodies in a contact (lateral: a * b; spinning: a_spin * b + a * b_spin), so the hand
#: at 1 with no spinning friction of its own and the object at the protocol's values give every
#: hand-object contact exactly the protocol's friction (a test on an incline). Set on both
#: bodies, as until 7d4bbc0, strict's 0.6 was a contact of 0.36 and cotograsp's 3.0 one of 9.
HAND_FRICTION = 1.0
#: Position-control gains (unitless in pybullet; the effort cap limits grip strength).
POSITION_GAIN, VELOCITY_GAIN = 0.3, 1.0
#: A traced run (`coto view --sim`) records one frame every this many steps: 1/125 s of
#: simulated time at the protocols' 1/500 s step, smooth enough to watch.
TRACE_EVERY_STEPS = 4
#: A push's hold reads the object's pose every this many steps (0.1 s at 1/500 s) to end it
#: once the grasp has failed or the object is at rest.
CHECK_EVERY_STEPS = 50


@dataclass
class TraceFrame:
    """The state of a traced run at one moment, palm frame (the simulation's world frame)."""

    phase: str  # "approach", "closing", "settling" or "push +x" ... (the disturbance under way)
    t_s: float  # simulated time since the pre-grasp
    object_position: list  # (3,) metres
    object_quaternion: list  # (4,) x, y, z, w
    joints: list  # (D,) radians, spec order


@dataclass
class SimResult:
    success: bool
    reason: str
    displacement_m: dict = field(default_factory=dict)  # per direction, max during the hold; stops at the first failure
    rotation_deg: dict = field(default_factory=dict)
    max_contact_force_n: float = 0.0
    penetration_m: float = 0.0  # deepest hand-object contact after settling
    contacts: int = 0
    pregrasp_opening: float = 0.0  # PREGRASP_OPENING used: 0 = the grasp q, 1 = the open pose
    closing_fingers: int = 0  # fingers the force-limited closing's first plan moved onto the object
    touching_fingers: int = 0  # fingers (thumb included) touching the object before the first push
    approach_displacement_m: float = 0.0  # object moved from where it was placed, pre-grasp -> grasp
    closing_displacement_m: float = 0.0  # ... up to the end of closing and settling (before any push)
    closed_joints: list = field(default_factory=list)  # radians, spec order, after closing and settling
    contact_friction: float | None = None  # Coulomb friction of each hand-object contact (HAND_FRICTION)
    closing: str | None = None  # how the hand closed: "balanced", "force" or "squeeze" (protocol.py CLOSINGS)
    held_s: dict = field(default_factory=dict)  # per direction, simulated seconds of its hold (Protocol.rest_window_s)
    wall_s: float = 0.0

    def to_dict(self) -> dict:
        d = asdict(self)
        return {k: (round(v, 6) if isinstance(v, float) else v) for k, v in d.items()}


class HandSimulator:
    """One hand to simulate many grasps with. Every `run` gets a new PyBullet client, so that
    its outcome depends on the grasp alone, not on what ran before: a reused client (even
    after resetSimulation) carries engine state from earlier runs, and that changed 3 of 48
    baseline outcomes depending on which units a bench worker had simulated before."""

    def __init__(self, hand: Hand):
        self.hand = hand
        self.client = p.connect(p.DIRECT)
        self.body = None
        self._probe_objects: dict[str, int] | None = None  # static_overlaps' scene: convex-parts file -> body
        self.rest_overlaps: list[tuple[str, str]] | None = None  # they depend on the hand only: found once

    def close(self) -> None:
        p.disconnect(self.client)

    def _new_client(self) -> None:
        """Replace the PyBullet client with a new, empty one (about 1 ms)."""
        p.disconnect(self.client)
        self.client = p.connect(p.DIRECT)
        self._probe_objects = None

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
        self.body = p.loadURDF(str(hand.embodiment.physics_urdf_path), pos, orn, useFixedBase=True, flags=flags, physicsClientId=c)
        names = {p.getJointInfo(self.body, i, physicsClientId=c)[1].decode(): i for i in range(p.getNumJoints(self.body, physicsClientId=c))}
        self.link_index = {p.getJointInfo(self.body, i, physicsClientId=c)[12].decode(): i for i in names.values()}
        self.link_index[p.getBodyInfo(self.body, physicsClientId=c)[0].decode()] = -1
        self.joint_ids = [names[j] for j in hand.spec.joints]
        self.efforts = [max(p.getJointInfo(self.body, i, physicsClientId=c)[10], MIN_JOINT_EFFORT_NM) for i in self.joint_ids]
        self.speeds = [p.getJointInfo(self.body, i, physicsClientId=c)[11] or DEFAULT_MAX_JOINT_SPEED for i in self.joint_ids]
        # Joints the spec does not optimise: frozen ones hold their value, <mimic> followers
        # track their leader (PyBullet ignores <mimic>); both by position control at full effort.
        self.derived_ids = {j: names[j] for j in [*hand.spec.frozen_joints, *hand.model.mimic]}
        self.derived_limits = {j: (max(p.getJointInfo(self.body, i, physicsClientId=c)[10], MIN_JOINT_EFFORT_NM),
                                   p.getJointInfo(self.body, i, physicsClientId=c)[11] or DEFAULT_MAX_JOINT_SPEED)
                               for j, i in self.derived_ids.items()}  # (effort N m, speed rad/s)
        self.follower_columns = [(hand.spec.joints.index(m.leader), names[f], m.multiplier)
                                 for f, m in hand.model.mimic.items() if m.leader in hand.spec.joints]
        for a, b in [tuple(x) for x in hand.spec.self_collision.ignore_pairs] + self._adjacent_pairs():
            if a in self.link_index and b in self.link_index:
                p.setCollisionFilterPair(self.body, self.body, self.link_index[a], self.link_index[b], 0, physicsClientId=c)
        if self.rest_overlaps is None:
            self.rest_overlaps = self._rest_overlaps()
            # That ran collision detection in this client, which a later run's client would
            # not have: set the scene up again in a new one.
            self._new_client()
            self._setup(proto)
            return
        for a, b in self.rest_overlaps:
            p.setCollisionFilterPair(self.body, self.body, self.link_index[a], self.link_index[b], 0, physicsClientId=c)
        for i in range(-1, p.getNumJoints(self.body, physicsClientId=c)):
            p.changeDynamics(self.body, i, lateralFriction=HAND_FRICTION, spinningFriction=0.0,
                             rollingFriction=0.0, jointDamping=0.0, physicsClientId=c)
        for i in [*self.joint_ids, *self.derived_ids.values()]:  # velocity motors start on: switch them off
            p.setJointMotorControl2(self.body, i, p.VELOCITY_CONTROL, force=0, physicsClientId=c)
        self.jacobian_columns = self._movable_columns()
        self.fingers = self._fingers()  # read once per setup: the closing plans use it 5 times

    def pairs_left_apart(self) -> list[tuple[str, str]]:
        """Link pairs (names) that never collide in the check because PyBullet sees them
        overlapping at rest (REST_OVERLAP_IGNORED_M): what `coto embodiment add` reports."""
        if self.rest_overlaps is None:
            self._setup(PROTOCOLS["strict"])
            self._probe_objects = None  # the scene was reset
        return list(self.rest_overlaps)

    def _rest_overlaps(self) -> list[tuple[str, str]]:
        """Link pairs (names) that overlap by more than REST_OVERLAP_IGNORED_M at the straight
        pose, after the ignore pairs (no stepping; the joints are set again before any run)."""
        c = self.client
        self._reset_joints(self.hand.model.pose("straight").numpy())
        p.performCollisionDetection(physicsClientId=c)
        name = {i: n for n, i in self.link_index.items()}
        return sorted({tuple(sorted((name[cp[3]], name[cp[4]]))) for cp in p.getContactPoints(self.body, self.body, physicsClientId=c)
                       if -cp[8] > REST_OVERLAP_IGNORED_M})

    def _adjacent_pairs(self) -> list[tuple[str, str]]:
        """Links that touch by construction: parent and child, and grandparent and grandchild
        (through a geometry-less link such as a knuckle or the Shadow thumb hub)."""
        parent = self.hand.model.parent_of
        pairs = []
        for link, up in parent.items():
            pairs.append((link, up))
            if up in parent:
                pairs.append((link, parent[up]))
        return pairs

    def _set_targets(self, q: np.ndarray, caps: np.ndarray | None = None) -> None:
        """Position targets (spec order), each joint's torque capped by `caps` (N m; default: the
        URDF efforts)."""
        # Per joint, to pass the URDF's velocity limit: without it the light finger links of a
        # hand reached hundreds of rad/s within a few steps, tunnelled into the object and the
        # solver answered with 10^5 N contact forces.
        caps = self.efforts if caps is None else caps
        for i, target, effort, speed in zip(self.joint_ids, q, caps, self.speeds):
            p.setJointMotorControl2(self.body, i, p.POSITION_CONTROL, targetPosition=float(target), force=effort,
                                    positionGain=POSITION_GAIN, velocityGain=VELOCITY_GAIN, maxVelocity=speed,
                                    physicsClientId=self.client)
        for name, target in self._derived(q).items():
            effort, speed = self.derived_limits[name]
            p.setJointMotorControl2(self.body, self.derived_ids[name], p.POSITION_CONTROL, targetPosition=float(target),
                                    force=effort, positionGain=POSITION_GAIN, velocityGain=VELOCITY_GAIN,
                                    maxVelocity=speed, physicsClientId=self.client)

    def _derived(self, q: np.ndarray) -> dict[str, float]:
        """Frozen joints' and <mimic> followers' values at spec joints q."""
        return dict(self.hand.spec.frozen_joints) | self.hand.model.coupled_values(q)

    def _reset_joints(self, q: np.ndarray) -> None:
        """Teleport every joint to spec joints q (derived joints with them), no stepping."""
        c = self.client
        for i, v in zip(self.joint_ids, q):
            p.resetJointState(self.body, i, float(v), physicsClientId=c)
        for name, v in self._derived(q).items():
            p.resetJointState(self.body, self.derived_ids[name], float(v), physicsClientId=c)

    def static_overlaps(self, q: np.ndarray, T_palm_object: np.ndarray, geometry: ObjectGeometry) -> tuple[float, float]:
        """Deepest hand-object and hand-hand overlap (metres) PyBullet sees with the joints at q,
        no dynamics. Surface samples miss a finger that passes through a thin wall (a mug's
        handle) as a whole; the engine's convex-convex test does not, and overlapping links make
        the simulated hand explode. Keeps its own scene: do not mix with run()."""
        obj = self._probe_object(T_palm_object, geometry)
        c = self.client
        with_object = self._overlap(q, obj)
        # Contact points (unlike closest points) honour the ignore pairs set in _setup.
        self_overlap = max([-cp[8] for cp in p.getContactPoints(self.body, self.body, physicsClientId=c)] + [0.0])
        return with_object, self_overlap

    def _probe_object(self, T_palm_object: np.ndarray, geometry: ObjectGeometry) -> int:
        """The static scene's body of `geometry` (made on first use) placed at T_palm_object."""
        if self._probe_objects is None:
            self._setup(PROTOCOLS["cotograsp"])
            self._probe_objects = {}
        c = self.client  # after _setup: the first one replaces the client
        key = str(geometry.convex_decomposition())
        if key not in self._probe_objects:
            col = p.createCollisionShape(p.GEOM_MESH, fileName=key, physicsClientId=c)
            self._probe_objects[key] = p.createMultiBody(0, col, -1, physicsClientId=c)
        obj = self._probe_objects[key]
        p.resetBasePositionAndOrientation(obj, T_palm_object[:3, 3], _quat(T_palm_object[:3, :3]), physicsClientId=c)
        return obj

    def closing_balance(self, q: np.ndarray, T_palm_object: np.ndarray, geometry: ObjectGeometry,
                        friction: float) -> bool:
        """Whether the closing could press the object in balance with the joints at q (no
        dynamics): forces on each closing finger's nearest point (CLOSING_REACH_M) and the palm's
        contacts that cancel with `friction` (closing_forces.py). Same scene as static_overlaps."""
        obj = self._probe_object(T_palm_object, geometry)
        self._reset_joints(q)
        p.performCollisionDetection(physicsClientId=self.client)
        near = [cp for _, cp in self._nearest_per_finger(obj, CLOSING_REACH_M)]
        return self._balanced_shares(obj, near, friction, self.hand.spec.squeeze.contact_force_n) is not None

    def _link_overlaps(self, q: np.ndarray, obj: int) -> dict[int, float]:
        """Deepest overlap (metres) of each overlapping hand link (pybullet index) with the object,
        the joints set to q (no stepping)."""
        c = self.client
        self._reset_joints(q)
        p.performCollisionDetection(physicsClientId=c)
        depth: dict[int, float] = {}
        for cp in p.getClosestPoints(self.body, obj, 0.0, physicsClientId=c):
            depth[cp[3]] = max(depth.get(cp[3], 0.0), -cp[8])
        return depth

    def _overlap(self, q: np.ndarray, obj: int) -> float:
        """Deepest hand-object overlap (metres) with the joints set to q (no stepping)."""
        return max(self._link_overlaps(q, obj).values(), default=0.0)

    def _fingers(self) -> list[tuple[list[int], list[int]]]:
        """Per finger (a subtree hanging off the palm link): its pybullet link indices and the
        positions of its joints in spec order."""
        c, palm = self.client, self.link_index[self.hand.spec.palm_link]
        parent = {i: p.getJointInfo(self.body, i, physicsClientId=c)[16] for i in range(p.getNumJoints(self.body, physicsClientId=c))}
        roots: dict[int, list[int]] = {}
        for link in parent:
            root = link
            while parent[root] not in (palm, -1):
                root = parent[root]
            if parent[root] == palm:
                roots.setdefault(root, []).append(link)
        return [(links, [k for k, j in enumerate(self.joint_ids) if j in links]) for links in roots.values()]

    def _pregrasp(self, q: np.ndarray, obj: int, lower: np.ndarray, upper: np.ndarray) -> tuple[np.ndarray, float]:
        """Pre-grasp joints (see PREGRASP_OPENING and PREGRASP_RETREAT_CLEARANCE_M) and the
        largest opening any finger needed (1.0 for a finger that backed away instead)."""
        q_open = self.hand.model.pose("open").numpy()
        candidates = [np.clip(q + (q_open - q) * a, lower, upper) for a in PREGRASP_OPENING]
        depth = [self._link_overlaps(qa, obj) for qa in candidates]  # per candidate: link -> deepest overlap (m)
        q_pre, widest = candidates[0].copy(), PREGRASP_OPENING[0]
        for links, joints in self.fingers:
            per = [max([d.get(link, 0.0) for link in links] + [0.0]) for d in depth]
            k = next((k for k, v in enumerate(per) if v <= PREGRASP_MAX_OVERLAP_M), None)
            if k is not None:
                q_pre[joints] = candidates[k][joints]
                widest = max(widest, PREGRASP_OPENING[k])
                continue
            backed, left = self._retreat(q, obj, links, joints, lower, upper)
            if left < min(per):
                q_pre[joints] = backed[joints]
                widest = 1.0
            else:
                q_pre[joints] = candidates[int(np.argmin(per))][joints]
                widest = max(widest, PREGRASP_OPENING[int(np.argmin(per))])
        return q_pre, widest

    def _retreat(self, q: np.ndarray, obj: int, links: list[int], joints: list[int], lower: np.ndarray,
                 upper: np.ndarray) -> tuple[np.ndarray, float]:
        """One finger (its links and spec joint positions) backed straight out of the object from
        joints q (PREGRASP_RETREAT_CLEARANCE_M). Returns the joints and the finger's overlap left (m)."""
        c, q = self.client, q.copy()
        left = 0.0
        for _ in range(PREGRASP_RETREAT_STEPS + 1):
            self._reset_joints(q)
            p.performCollisionDetection(physicsClientId=c)
            mine = [cp for cp in p.getClosestPoints(self.body, obj, 0.0, physicsClientId=c) if cp[3] in links]
            cp = min(mine, key=lambda x: x[8], default=None)
            left = max(-cp[8], 0.0) if cp is not None else 0.0
            if left <= PREGRASP_MAX_OVERLAP_M:
                break
            out = np.asarray(cp[7])  # the object's normal there, pointing at the hand
            J = self._point_jacobian(cp[3], np.asarray(cp[5]), joints)
            g = J.T @ out
            move = np.linalg.norm(J @ g)
            if move < 1e-9:
                break
            q[joints] = np.clip(q[joints] + g * (left + PREGRASP_RETREAT_CLEARANCE_M) / move, lower[joints], upper[joints])
        return q, left

    def _point_jacobian(self, link: int, point: np.ndarray, joints: list[int]) -> np.ndarray:
        """(3, n) how a point (world frame, metres) fixed to `link` moves per radian of the spec
        joints `joints`, at the joints' current state (a <mimic> leader moves its followers too)."""
        c, cols = self.client, self.jacobian_columns
        all_q = [p.getJointState(self.body, i, physicsClientId=c)[0] for i in cols]
        com, com_orn = p.getLinkState(self.body, link, physicsClientId=c)[:2]
        R = np.asarray(p.getMatrixFromQuaternion(com_orn)).reshape(3, 3)
        local = R.T @ (point - np.asarray(com))  # calculateJacobian wants the COM frame
        J, _ = p.calculateJacobian(self.body, link, local.tolist(), all_q, [0.0] * len(all_q), [0.0] * len(all_q),
                                   physicsClientId=c)
        J = np.asarray(J)
        for leader, follower, multiplier in self.follower_columns:
            J[:, cols[self.joint_ids[leader]]] += multiplier * J[:, cols[follower]]
        return J[:, [cols[self.joint_ids[k]] for k in joints]]

    def _movable_columns(self) -> dict[int, int]:
        """pybullet joint index -> its column in calculateJacobian (movable joints, in body order)."""
        c, cols = self.client, {}
        for i in range(p.getNumJoints(self.body, physicsClientId=c)):
            if p.getJointInfo(self.body, i, physicsClientId=c)[2] != p.JOINT_FIXED:
                cols[i] = len(cols)
        return cols

    def _approach_caps(self, obj: int) -> np.ndarray:
        """Per joint (spec order) the torque cap (N m) of the approach: per finger, the torque
        that puts the hand's contact force on the finger's point nearest the object (as the
        closing's caps), so that a finger whose grasp joints lie inside the object presses on it
        instead of driving in at full effort."""
        force = self.hand.spec.squeeze.contact_force_n
        caps = np.asarray(self.efforts, dtype=float).copy()
        for joints, cp in self._nearest_per_finger(obj, APPROACH_REACH_M):
            J = self._point_jacobian(cp[3], np.asarray(cp[5]), joints)
            caps[joints] = np.minimum(caps[joints], _pressing_torques(J, force))
        return caps

    def _nearest_per_finger(self, obj: int, reach_m: float) -> list[tuple[list[int], tuple]]:
        """Per finger that has joints and a link within reach_m (metres) of the object: its
        joints' spec positions and its point nearest the object (a getClosestPoints row)."""
        near = p.getClosestPoints(self.body, obj, reach_m, physicsClientId=self.client)
        out = []
        for links, joints in self.fingers:
            mine = [cp for cp in near if cp[3] in links]
            if mine and joints:
                out.append((joints, min(mine, key=lambda x: x[8])))
        return out

    def _closing(self, obj: int, q_now: np.ndarray, lower: np.ndarray, upper: np.ndarray, friction: float | None,
                 previous: tuple[np.ndarray, np.ndarray] | None = None,
                 least_push: bool = False) -> tuple[np.ndarray, np.ndarray, int]:
        """The force-limited closing (module docstring): per joint (spec order) a position target
        and a torque cap (N m). Fingers with a link within CLOSING_REACH_M of the object close: the
        finger's nearest point moves along the line to the object, its target the gap plus
        CLOSING_PRESS_M past the surface, each joint capped at the torque that puts the finger's
        force on that point: the hand's contact force (squeeze.contact_force_n), or with a
        `friction` (the balanced closing) the forces about it that balance on the object with
        that friction (physics/closing_forces.py), where some do (least_push: else the forces that
        push the object least, the "least-push" closing). Other fingers hold q_now at
        full effort. previous: the last plan's (targets, caps), whose targets a finger already
        touching the object keeps (and its caps, unless balanced). Returns targets, caps and the
        number of closing fingers."""
        force = self.hand.spec.squeeze.contact_force_n
        targets, caps = q_now.copy(), np.asarray(self.efforts, dtype=float).copy()
        near = self._nearest_per_finger(obj, CLOSING_REACH_M)
        shares = None if friction is None else \
            self._balanced_shares(obj, [cp for _, cp in near], friction, force, least_push)
        closing = 0
        for k, (joints, cp) in enumerate(near):
            link, on_hand, gap = cp[3], np.asarray(cp[5]), cp[8]
            press = force if shares is None else shares[k]
            if previous is not None and gap <= 0:  # touching: keeps the target it presses with
                targets[joints] = previous[0][joints]
                caps[joints] = previous[1][joints] if shares is None else \
                    np.minimum(caps[joints], _pressing_torques(self._point_jacobian(link, on_hand, joints), press))
                closing += 1
                continue
            u = -np.asarray(cp[7])  # normal on the object points at the hand: into the object is -n
            J = self._point_jacobian(link, on_hand, joints)  # (3, n) this finger's joints
            g = J.T @ u  # joint-space direction that moves the point into the object
            move = J @ g
            if np.linalg.norm(move) < 1e-9:
                continue
            travel = max(gap, 0.0) + CLOSING_PRESS_M
            targets[joints] = np.clip(q_now[joints] + g * travel / np.linalg.norm(move), lower[joints], upper[joints])
            caps[joints] = np.minimum(caps[joints], _pressing_torques(J, press))  # never above the URDF's effort
            closing += 1
        return targets, caps, closing

    def _balanced_shares(self, obj: int, finger_points: list[tuple], friction: float, force_n: float,
                         least_push: bool = False) -> np.ndarray | None:
        """Per closing finger (its nearest point, a getClosestPoints row) the force (N) it presses
        with so that the fingers' and the palm's contacts balance (closing_forces.py), or None;
        least_push: where they cannot, the forces that push the object least."""
        c = self.client
        finger_links = {link for links, _ in self.fingers for link in links}
        palm = [cp for cp in p.getContactPoints(self.body, obj, physicsClientId=c)
                if cp[3] not in finger_links and cp[8] <= PALM_TOUCH_M]
        rows = list(finger_points) + palm
        if len(finger_points) < 1 or len(rows) < 2:
            return None
        points = np.array([cp[6] for cp in rows])  # on the object, palm frame
        inward = -np.array([cp[7] for cp in rows])
        centre = np.asarray(p.getBasePositionAndOrientation(obj, physicsClientId=c)[0])
        radius = max(float(np.linalg.norm(points - centre, axis=1).max()), BALANCE_MIN_RADIUS_M)
        pressing = np.arange(len(rows)) < len(finger_points)
        solve = least_push_forces if least_push else balanced_forces
        return solve(points, inward, pressing, centre, radius, friction, force_n)

    def run(self, q: np.ndarray, q_squeeze: np.ndarray, T_palm_object: np.ndarray, geometry: ObjectGeometry,
            proto: Protocol, initial_penetration_m: float, closing: str | None = None,
            trace: list | None = None, pushes: bool = True) -> SimResult:
        """Simulate one grasp (module docstring). closing: one of protocol.py CLOSINGS; default the
        protocol's. A list given as `trace` receives TraceFrames as the run goes (reading the
        state only: the outcome is the same with or without it). pushes False: stop after the
        settling (the approach, closing and settling are the same steps as a full run's); success
        then says whether the closing kept the object: touched, and moved less than the push test's
        limit (physics/outcome.py lost_contact)."""
        closing = closing or proto.closing
        t0 = time.perf_counter()
        if initial_penetration_m > proto.max_initial_penetration_m:
            return SimResult(False, f"initial penetration {initial_penetration_m * 1000:.1f} mm > "
                                    f"{proto.max_initial_penetration_m * 1000:.0f} mm")
        self._new_client()  # removes the static_overlaps scene too
        self._setup(proto)
        c = self.client
        lower, upper = self.hand.model.lower.numpy(), self.hand.model.upper.numpy()
        col = p.createCollisionShape(p.GEOM_MESH, fileName=str(geometry.convex_decomposition()), physicsClientId=c)
        obj = p.createMultiBody(proto.object_mass_kg, col, -1, T_palm_object[:3, 3], _quat(T_palm_object[:3, :3]), physicsClientId=c)
        p.changeDynamics(obj, -1, lateralFriction=proto.friction / HAND_FRICTION,
                         spinningFriction=proto.spinning_friction / HAND_FRICTION,
                         rollingFriction=0.0, linearDamping=0.0, angularDamping=0.0, physicsClientId=c)
        q_pre, opening = self._pregrasp(q, obj, lower, upper)
        self._reset_joints(q_pre)
        dt = proto.time_step_s
        res = SimResult(True, "held", pregrasp_opening=opening, contact_friction=proto.friction, closing=closing)
        phase, steps = ["approach"], [0]  # mutable: the phases below set them

        def record() -> None:
            pos, orn = p.getBasePositionAndOrientation(obj, physicsClientId=c)
            joints = [p.getJointState(self.body, i, physicsClientId=c)[0] for i in self.joint_ids]
            trace.append(TraceFrame(phase[0], round(steps[0] * dt, 5), list(pos), list(orn), joints))

        def step(n: int, force=None) -> bool:
            for _ in range(n):
                if trace is not None and steps[0] % TRACE_EVERY_STEPS == 0:
                    record()
                steps[0] += 1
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
        placed = np.asarray(T_palm_object[:3, 3])

        def moved_m() -> float:
            return float(np.linalg.norm(np.subtract(p.getBasePositionAndOrientation(obj, physicsClientId=c)[0], placed)))

        stage_steps = n_close // RAMP_STAGES
        approach_caps = None if closing == "squeeze" else self._approach_caps(obj)  # "squeeze": full effort
        for k in range(1, RAMP_STAGES + 1):  # ramp the targets: pre-grasp -> grasp
            self._set_targets(q_pre + (q - q_pre) * k / RAMP_STAGES, approach_caps)
            step(stage_steps)
        res.approach_displacement_m = moved_m()
        phase[0] = "closing"
        if closing != "squeeze":  # "force", "balanced" or "least-push"
            balance_friction = proto.friction if closing in ("balanced", "least-push") else None
            ramp = RAMP_STAGES // CLOSING_PLANS  # each plan ramps its targets over its share of close_s
            last_plan = None  # (targets, caps): what the touching fingers keep
            for plan in range(CLOSING_PLANS):
                q_now = np.array([p.getJointState(self.body, i, physicsClientId=c)[0] for i in self.joint_ids])
                targets, caps, fingers = self._closing(obj, q_now, lower, upper, balance_friction, last_plan,
                                                       least_push=closing == "least-push")
                last_plan = (targets, caps)
                if plan == 0:
                    res.closing_fingers = fingers
                for k in range(1, ramp + 1):
                    self._set_targets(q_now + (targets - q_now) * k / ramp, caps)
                    step(stage_steps)
        else:  # "squeeze": the record's squeezed joints at full effort (seed section J)
            for k in range(1, RAMP_STAGES + 1):
                self._set_targets(q + (q_squeeze - q) * k / RAMP_STAGES)
                step(stage_steps)
        phase[0] = "settling"
        step(int(proto.settle_s / dt))
        res.closing_displacement_m = moved_m()
        res.closed_joints = [round(float(p.getJointState(self.body, i, physicsClientId=c)[0]), 5) for i in self.joint_ids]
        pos0, orn0 = p.getBasePositionAndOrientation(obj, physicsClientId=c)
        contacts = p.getContactPoints(self.body, obj, physicsClientId=c)
        res.contacts = len(contacts)
        touched = {cp[3] for cp in contacts}
        res.touching_fingers = sum(1 for links, _ in self.fingers if touched & set(links))
        res.penetration_m = max([-cp[8] for cp in contacts] + [0.0])
        if not pushes:
            res.success = not lost_contact(res, proto)
            res.reason = "kept after closing" if res.success else LOST_CONTACT
            res.wall_s = time.perf_counter() - t0
            return res
        span = CHECK_EVERY_STEPS * dt  # simulated seconds between two reads of the pose during a push
        rest_checks = None if proto.rest_window_s is None else max(1, round(proto.rest_window_s / span))
        for d in DIRECTIONS:
            if res.max_contact_force_n > proto.max_contact_force_n:
                break  # already a failure (severe interpenetration): no need to push the object
            force = [proto.force_n * x for x in d]
            name = "".join(("+" if x > 0 else "-") + a for x, a in zip(d, "xyz") if x)
            phase[0] = f"push {name}"
            worst, worst_rot, turned = 0.0, 0.0, False
            last_pos, last_orn, still, held_s = pos0, orn0, 0, 0.0
            for _ in range(int(proto.hold_s / dt / CHECK_EVERY_STEPS)):
                if not step(CHECK_EVERY_STEPS, force):
                    res.success, res.reason = False, f"over the {proto.wall_limit_s:.0f} s time limit"
                    break
                held_s += span
                pos, orn = p.getBasePositionAndOrientation(obj, physicsClientId=c)
                worst = max(worst, float(np.linalg.norm(np.subtract(pos, pos0))))
                worst_rot = max(worst_rot, _angle_deg(orn0, orn))
                turned = proto.max_rotation_deg is not None and worst_rot >= proto.max_rotation_deg
                if worst >= proto.max_displacement_m or turned or res.max_contact_force_n > proto.max_contact_force_n:
                    break  # the grasp has failed: the rest of this hold cannot change that
                if rest_checks is not None:
                    resting = (np.linalg.norm(np.subtract(pos, last_pos)) < proto.rest_speed_m_s * span
                               and _angle_deg(last_orn, orn) < proto.rest_turn_deg_s * span)
                    still = still + 1 if resting else 0
                    last_pos, last_orn = pos, orn
                    if still >= rest_checks:
                        break  # at rest under the push: the rest of this hold would keep it there
            res.displacement_m[name] = round(worst, 5)
            res.rotation_deg[name] = round(worst_rot, 3)
            res.held_s[name] = round(held_s, 4)
            if worst >= proto.max_displacement_m and res.success:
                res.success, res.reason = False, f"moved {worst * 100:.1f} cm under {name}"
            if not res.success or turned:
                break  # later directions are not simulated: the outcome is decided (saves most of the time)
        if res.success and proto.max_rotation_deg is not None and max(res.rotation_deg.values(), default=0.0) >= proto.max_rotation_deg:
            res.success, res.reason = False, f"turned {max(res.rotation_deg.values()):.0f} deg"
        if res.max_contact_force_n > proto.max_contact_force_n:
            res.success, res.reason = False, f"contact force {res.max_contact_force_n:.0f} N > {proto.max_contact_force_n:.0f} N"
        if trace is not None:
            record()  # the last state
        res.wall_s = time.perf_counter() - t0
        return res


def _pressing_torques(J: np.ndarray, force_n: float) -> np.ndarray:
    """(n,) torque caps (N m): what a force of force_n newtons at a contact point exerts about
    each of n joints, J (3, n) being how the point moves per radian (|J_j| is joint j's lever
    arm), at least MIN_CLOSING_TORQUE_NM."""
    return np.maximum(force_n * np.linalg.norm(J, axis=0), MIN_CLOSING_TORQUE_NM)


def _quat(R: np.ndarray) -> list[float]:
    """Rotation matrix -> pybullet quaternion (x, y, z, w)."""
    return [float(v) for v in Rotation.from_matrix(R).as_quat()]


def _angle_deg(q0, q1) -> float:
    """Angle (degrees) of the rotation between two pybullet quaternions (x, y, z, w)."""
    return math.degrees((Rotation.from_quat(q0).inv() * Rotation.from_quat(q1)).magnitude())


def simulate_record(sim: HandSimulator, obj, geometry: ObjectGeometry, grasp: GraspRecord, proto: Protocol,
                    trace: list | None = None) -> SimulationRecord:
    """Simulate one grasp record of `obj` under `proto` (`trace`: see HandSimulator.run).

    Uses the record's joints, squeezed joints (the joints when absent), its pose and
    max_penetration_mm (for the initial-penetration gate)."""
    q, qs = grasp.q(sim.hand), grasp.q(sim.hand, "squeezed_joints")
    result = sim.run(q, qs, grasp.T_palm_objectcentred(obj), geometry, proto, grasp.max_penetration_mm / 1000.0,
                     trace=trace)
    return SimulationRecord(**result.to_dict())
