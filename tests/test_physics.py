"""The PyBullet physics check on real geometry: a hand-posed Allegro tripod holds a ball,
the same hand with the ball out of reach does not, and the protocol's gates apply."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import torch

from cotograsp_sdk.hand import load_hand
from cotograsp_sdk.objects.geometry import ObjectGeometry
from cotograsp_sdk.objects.loading import load_object
from cotograsp_sdk.physics.outcome import LOST_CONTACT, untouched_after_closing
from cotograsp_sdk.physics.protocol import PROTOCOLS, protocol
from cotograsp_sdk.physics.simulate import HandSimulator
from helpers import run_cli
from posed_grasps import CASES, posed_sphere


@pytest.fixture(scope="module")
def tripod(tmp_path_factory):
    hand = load_hand("allegro")
    joints, zones = CASES["allegro"]["M4"]
    q, sphere = posed_sphere(hand, joints, zones)
    centre = sphere.bounding_box.centroid.copy()
    sphere.apply_translation(-centre)
    path = tmp_path_factory.mktemp("tripod") / "ball.stl"
    sphere.export(path)
    obj = load_object(path)
    T = np.eye(4)
    T[:3, 3] = centre
    return hand, q.numpy(), obj, ObjectGeometry(obj, resolution=40), T, path


def test_posed_tripod_holds_and_is_deterministic(tripod):
    hand, q, obj, geo, T, _ = tripod
    sim = HandSimulator(hand)
    a = sim.run(q, q, T, geo, protocol("cotograsp"), 0.002)
    b = sim.run(q, q, T, geo, protocol("cotograsp"), 0.002)
    assert a.success, a.to_dict()
    assert max(a.displacement_m.values()) < 0.02 and a.contacts >= 3 and a.max_contact_force_n < 500
    assert a.displacement_m == b.displacement_m  # DIRECT mode, fixed step: same result twice
    assert list(a.displacement_m) == ["+x", "-x", "+y", "-y", "+z", "-z"]


def test_a_hold_ends_once_the_object_is_at_rest_only_when_asked(tripod):
    """Protocol.rest_window_s ends each push's hold once the object has stopped moving under it:
    the tripod still holds, every direction is pushed, each for less than its full hold; without
    it (the presets) every hold runs its hold_s."""
    hand, q, obj, geo, T, _ = tripod
    sim = HandSimulator(hand)
    full = sim.run(q, q, T, geo, protocol("cotograsp"), 0.002)
    rest = sim.run(q, q, T, geo, protocol("cotograsp+rest"), 0.002)
    assert full.success and rest.success and list(rest.held_s) == list(full.held_s) == list(full.displacement_m)
    assert set(full.held_s.values()) == {protocol("cotograsp").hold_s}
    assert all(0.2 <= s < protocol("cotograsp").hold_s for s in rest.held_s.values()), rest.held_s
    assert max(rest.displacement_m.values()) < 0.02


def test_out_of_reach_object_is_pushed_away(tripod):
    hand, q, obj, geo, T, _ = tripod
    far = T.copy()
    far[:3, 3] += np.asarray(hand.spec.palm_direction) * 0.3
    r = HandSimulator(hand).run(q, q, far, geo, protocol("cotograsp"), 0.0)
    # 0.05 N on 100 g: 0.5 m/s^2 with nothing holding it; the run stops once it is 2 cm away.
    assert not r.success and r.reason.startswith("moved") and r.contacts == 0
    assert list(r.displacement_m) == ["+x"] and r.displacement_m["+x"] >= 0.02  # later directions skipped
    closing = HandSimulator(hand).run(q, q, far, geo, protocol("strict"), 0.0, pushes=False)
    assert not closing.success and closing.reason == LOST_CONTACT and closing.contacts == 0  # the closing check's verdict


def test_deep_initial_penetration_is_rejected(tripod):
    hand, q, obj, geo, T, _ = tripod
    r = HandSimulator(hand).run(q, q, T, geo, protocol("strict"), 0.015)
    assert not r.success and "initial penetration 15.0 mm > 10 mm" in r.reason


def test_presets_match_the_protocol_table():
    c, s = PROTOCOLS["cotograsp"], PROTOCOLS["strict"]
    assert (c.force_n, c.friction, c.hold_s, c.max_displacement_m) == (0.05, 3.0, 1.0, 0.02)
    assert (s.force_n, s.friction, s.hold_s, s.max_rotation_deg) == (0.98, 0.6, 2.0, 15.0)
    assert c.object_mass_kg == 0.1 and c.max_contact_force_n == 500.0


def test_simulate_command_adds_outcomes(capsys, tripod, tmp_path):
    hand, q, obj, geo, T, path = tripod
    data = {"format": "cotograsp-grasps", "format_version": 2, "hand": "allegro", "object": {"path": str(path), "scale": 1.0},
            "grasps": [{"requested_topology": "M4", "T_palm_objectfile": T.tolist(), "joints": hand.model.joint_dict(q),
                        "max_penetration_mm": 2.0}]}
    f = tmp_path / "g.json"
    f.write_text(json.dumps(data))
    code, out, err = run_cli(capsys, "simulate", str(f), "--workers", "1", "--protocol", "cotograsp")
    assert code == 0, err
    assert "1/1 grasps held under the cotograsp protocol" in out
    sim = json.loads(f.read_text())["grasps"][0]["simulation"]["cotograsp"]
    assert sim["success"] and set(sim["displacement_m"]) == {"+x", "-x", "+y", "-y", "+z", "-z"}


def index_curled_into_ball(hand, q, geo, T):
    """A simulator with the tripod's ball as a static body, and the tripod's joints with the
    index finger curled 0.4 rad further, into the ball. Returns the simulator, the ball's body
    id, the index finger's joint positions and those joints."""
    import pybullet as p

    sim = HandSimulator(hand)
    sim._setup(protocol("cotograsp"))
    col = p.createCollisionShape(p.GEOM_MESH, fileName=str(geo.convex_decomposition()), physicsClientId=sim.client)
    body = p.createMultiBody(0, col, -1, T[:3, 3], [0, 0, 0, 1], physicsClientId=sim.client)
    index = [hand.spec.joints.index(j) for j in ("joint_1.0", "joint_2.0", "joint_3.0")]
    tight = q.copy()
    tight[index] = np.minimum(tight[index] + 0.4, hand.model.upper.numpy()[index])
    return sim, body, index, tight


def test_static_overlaps_and_per_finger_pregrasp(tripod):
    """PyBullet's own overlap test: the posed tripod touches (within the final check's 5 mm), the ball pushed 1 cm
    towards the palm overlaps deeply; the pre-grasp opens the fingers that overlap until they
    are free, leaving the others at the first opening."""
    from cotograsp_sdk.physics.simulate import PREGRASP_MAX_OVERLAP_M, PREGRASP_OPENING

    hand, q, obj, geo, T, _ = tripod
    probe = HandSimulator(hand)
    touching, self_overlap = probe.static_overlaps(q, T, geo)
    assert touching < 0.005 and self_overlap < 0.002
    deep = T.copy()
    deep[:3, 3] -= np.asarray(hand.spec.palm_direction) * 0.01
    assert probe.static_overlaps(q, deep, geo)[0] > touching + 0.005
    sim, body, index, tight = index_curled_into_ball(hand, q, geo, T)
    lower, upper = hand.model.lower.numpy(), hand.model.upper.numpy()
    assert sim._overlap(tight, body) > 0.005
    q_pre, widest = sim._pregrasp(tight, body, lower, upper)
    assert widest > PREGRASP_OPENING[0] and sim._overlap(q_pre, body) <= PREGRASP_MAX_OVERLAP_M
    first = np.clip(tight + (hand.model.pose("open").numpy() - tight) * PREGRASP_OPENING[0], lower, upper)
    others = [k for k in range(len(q)) if k not in index and hand.spec.joints[k] != "joint_0.0"]
    np.testing.assert_allclose(q_pre[others], first[others])  # fingers already free open by the first step only
    assert len(sim._fingers()) == 4  # Allegro: index, middle, ring, thumb


def test_a_finger_whose_opening_runs_into_the_object_backs_away(tripod, monkeypatch):
    """The index finger curled 0.4 rad into the ball, and an `open` pose that curls it further
    (as the Shadow `open` pose swings its thumb into many objects): no opening clears it, so it
    backs straight out of the object until it overlaps by at most 1 mm."""
    from cotograsp_sdk.physics.simulate import PREGRASP_MAX_OVERLAP_M, PREGRASP_OPENING

    hand, q, obj, geo, T, _ = tripod
    sim, body, index, tight = index_curled_into_ball(hand, q, geo, T)
    lower, upper = hand.model.lower.numpy(), hand.model.upper.numpy()
    into = tight.copy()
    into[index] = np.minimum(tight[index] + 0.15, upper[index])
    real_pose = hand.model.pose
    monkeypatch.setattr(hand.model, "pose", lambda name: torch.as_tensor(into, dtype=torch.float32) if name == "open" else real_pose(name))
    finger = next(f for f in sim._fingers() if set(index) <= set(f[1]))
    opened = [np.clip(tight + (into - tight) * a, lower, upper) for a in PREGRASP_OPENING]
    assert min(max([sim._link_overlaps(qa, body).get(link, 0.0) for link in finger[0]] + [0.0]) for qa in opened) > 0.003
    q_pre, widest = sim._pregrasp(tight, body, lower, upper)
    assert widest == 1.0 and sim._overlap(q_pre, body) <= PREGRASP_MAX_OVERLAP_M
    assert all(np.abs(q_pre[index] - qa[index]).max() > 0.01 for qa in opened)  # backed away, not opened
    others = [k for k in range(len(q)) if k not in finger[1]]  # touching the ball by a few mm, their `open` is q:
    assert np.abs(q_pre[others] - tight[others]).max() < 0.05  # they back off a little, no more


@pytest.mark.parametrize("closing", ["force", "balanced"])
def test_force_closing_brings_a_finger_left_short_onto_the_object(tripod, closing):
    """The middle finger opened 0.2 rad short of the ball: the force-limited closing (even or
    balanced forces) moves it on until it touches (three fingers on the ball); the record's
    squeezed joints at full effort (the old squeeze, here equal to the grasp) leave it in the air."""
    hand, q, obj, geo, T, _ = tripod
    short = q.copy()
    short[[hand.spec.joints.index(j) for j in ("joint_6.0", "joint_7.0")]] -= 0.2
    sim = HandSimulator(hand)
    closed = sim.run(short, short, T, geo, protocol("cotograsp"), 0.002, closing=closing)
    # Only its closing is compared: no pushes (a third of the steps).
    squeezed = sim.run(short, short, T, geo, protocol("cotograsp"), 0.002, closing="squeeze", pushes=False)
    assert closed.success and closed.closing_fingers == 3 and closed.touching_fingers == 3, closed.to_dict()
    assert closed.closing == closing and squeezed.closing == "squeeze"
    assert squeezed.touching_fingers == 2 and squeezed.closing_fingers == 0
    assert len(closed.closed_joints) == len(hand.spec.joints)


@pytest.mark.parametrize("name", ["allegro", "shadow"])
def test_shipped_hands_have_no_links_overlapping_at_rest(name):
    """Only hands whose collision hulls overlap at the straight pose lose those pairs' collisions
    (REST_OVERLAP_IGNORED_M); the shipped hands keep every collision."""
    assert HandSimulator(load_hand(name)).pairs_left_apart() == []


def test_protocol_names_pick_the_closing():
    assert protocol("strict").closing == "balanced"
    assert protocol("strict:force").closing == "force"
    ablation = protocol("strict:squeeze")
    assert ablation.closing == "squeeze" and ablation.force_n == 0.98 and ablation.name == "strict:squeeze"
    from cotograsp_sdk.errors import UnknownNameError

    with pytest.raises(UnknownNameError, match="valid: balanced, least-push, force, squeeze"):
        protocol("strict:grip")
    with pytest.raises(UnknownNameError, match="valid: cotograsp, strict"):
        protocol("loose")
    assert protocol("strict").rest_window_s is None and protocol("strict:force").rest_window_s is None
    rest = protocol("strict+rest")
    assert (rest.name, rest.rest_window_s, rest.closing, rest.hold_s) == ("strict+rest", 0.2, "balanced", 2.0)
    assert (protocol("cotograsp:force+rest").closing, protocol("cotograsp:force+rest").rest_window_s) == ("force", 0.2)
    with pytest.raises(UnknownNameError, match=r"valid: cotograsp, strict.*\+rest"):
        protocol("strict+fast")


def test_a_traced_run_has_the_same_outcome_and_records_every_phase(tripod):
    from cotograsp_sdk.physics.simulate import TRACE_EVERY_STEPS

    hand, q, obj, geo, T, _ = tripod
    sim = HandSimulator(hand)
    frames: list = []
    # Strict with 0.25 s pushes, not 2 s: what is compared is the same either way, at an eighth of the steps.
    short = replace(protocol("strict"), hold_s=0.25)
    plain = sim.run(q, q, T, geo, short, 0.002)
    traced = sim.run(q, q, T, geo, short, 0.002, trace=frames)
    # pushes=False (synthesis's closing check) takes the same steps up to the first push, and
    # its success says the closing kept the object.
    closing = sim.run(q, q, T, geo, short, 0.002, pushes=False)
    sim.close()
    assert (traced.success, traced.reason, traced.displacement_m) == (plain.success, plain.reason, plain.displacement_m)
    same = ("contacts", "closing_displacement_m", "closed_joints", "touching_fingers", "closing_fingers")
    assert {k: getattr(closing, k) for k in same} == {k: getattr(plain, k) for k in same}
    assert closing.success and closing.displacement_m == {} and not untouched_after_closing(plain)
    phases = list(dict.fromkeys(f.phase for f in frames))
    assert phases[:3] == ["approach", "closing", "settling"] and phases[3] == "push +x"
    dt = protocol("strict").time_step_s
    assert np.allclose(np.diff([f.t_s for f in frames[:-1]]), TRACE_EVERY_STEPS * dt, atol=1e-6)
    assert len(frames[0].joints) == hand.model.dof and len(frames[0].object_quaternion) == 4
    # The trace follows the object: it shows the displacement the outcome reports.
    settled = next(f for f in frames if f.phase == "push +x").object_position
    moved = max(np.linalg.norm(np.subtract(f.object_position, settled)) for f in frames if f.phase.startswith("push"))
    assert moved == pytest.approx(max(traced.displacement_m.values()), abs=0.005)


def _fixture_grasp(name: str):
    from cotograsp_sdk.objects.sets import local_path
    from cotograsp_sdk.record import parse_records

    path = Path(__file__).parent / "fixtures" / "grasps" / f"{name}.json"
    data = json.loads(path.read_text())
    u = data["unit"]
    obj = load_object(local_path(u["object_path"]), scale=u["scale"], target_size_m=u["target_size_m"])
    return obj, ObjectGeometry(obj), parse_records(data["grasps"], path)[0]


def test_an_outcome_does_not_depend_on_what_the_simulator_ran_before():
    """A bench worker simulates units in no fixed order with one HandSimulator: a grasp's
    outcome must be the same first, or after other grasps (a reused PyBullet client changed
    this Shadow mug grasp's +x displacement from 6.0 to 6.7 cm)."""
    from cotograsp_sdk.physics.simulate import simulate_record

    hand, strict = load_hand("shadow"), protocol("strict")
    mug, cube = _fixture_grasp("shadow_mug_M4"), _fixture_grasp("shadow_toy_cube_M4")
    sim = HandSimulator(hand)
    first = simulate_record(sim, *mug, strict)
    simulate_record(sim, *cube, strict)
    sim.static_overlaps(mug[2].q(hand), mug[2].T_palm_objectcentred(mug[0]), mug[1])
    again = simulate_record(sim, *mug, strict)
    fresh = simulate_record(HandSimulator(hand), *mug, strict)
    drop = {"wall_s"}
    assert first.model_dump(exclude=drop) == again.model_dump(exclude=drop) == fresh.model_dump(exclude=drop)


def _slides_on_incline(plane_friction: float, box_friction: float, slope: float) -> bool:
    """A 100 g flat box (10 x 10 x 2 cm: it tips only beyond slope 5) on a plane tilted to
    `slope` (tan of its angle), under gravity, 1 s: did it slide (> 1 cm)?"""
    import math

    import pybullet as p

    c = p.connect(p.DIRECT)
    try:
        p.setGravity(0, 0, -9.81, physicsClientId=c)
        a = math.atan(slope)
        tilt = p.getQuaternionFromEuler([a, 0, 0])
        plane = p.createMultiBody(0, p.createCollisionShape(p.GEOM_BOX, halfExtents=[1, 1, 0.05], physicsClientId=c),
                                  baseOrientation=tilt, physicsClientId=c)
        lift = 0.05 + 0.01 + 0.0005  # plane and box half-thicknesses, a gap (metres), along the plane's normal
        box = p.createMultiBody(0.1, p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.05, 0.05, 0.01], physicsClientId=c),
                                basePosition=[0, -math.sin(a) * lift, math.cos(a) * lift], baseOrientation=tilt,
                                physicsClientId=c)
        p.changeDynamics(plane, -1, lateralFriction=plane_friction, physicsClientId=c)
        p.changeDynamics(box, -1, lateralFriction=box_friction, physicsClientId=c)
        start = p.getBasePositionAndOrientation(box, physicsClientId=c)[0]
        for _ in range(240):
            p.stepSimulation(physicsClientId=c)
        return math.dist(start, p.getBasePositionAndOrientation(box, physicsClientId=c)[0]) > 0.01
    finally:
        p.disconnect(c)


@pytest.mark.parametrize("name", ["strict", "cotograsp"])
def test_a_hand_object_contact_has_the_protocols_friction(name):
    """PyBullet multiplies the two bodies' friction coefficients: the hand's links at
    HAND_FRICTION (1) and the object at the protocol's value give a contact that value. A box
    on an incline holds just below it and slides just above it; set on both bodies, as the
    check did before, strict's 0.6 slid at 0.54 (a contact of 0.36)."""
    from cotograsp_sdk.physics.simulate import HAND_FRICTION

    mu = PROTOCOLS[name].friction
    assert not _slides_on_incline(HAND_FRICTION, mu, 0.9 * mu)
    assert _slides_on_incline(HAND_FRICTION, mu, 1.1 * mu)
    if mu < 1:
        assert _slides_on_incline(mu, mu, 0.9 * mu)


def test_the_posed_tripod_can_close_in_balance_and_a_ball_out_of_reach_cannot(tripod):
    hand, q, obj, geo, T, _ = tripod
    sim = HandSimulator(hand)
    assert sim.closing_balance(q, T, geo, 0.6)
    far = T.copy()
    far[:3, 3] += np.asarray(hand.spec.palm_direction) * 0.3
    assert not sim.closing_balance(q, far, geo, 0.6)  # no finger within the closing's reach
