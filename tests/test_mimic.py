"""URDF `<mimic>` joints: the SDK optimises the independent joints; FK, the physics check and
the records derive the followers. The hand here is our Allegro with each finger's distal
joint coupled to its middle one (as on many real hands), written as a new user would."""

from __future__ import annotations

import re

import numpy as np
import pybullet as p
import pytest
import torch

from cotograsp_sdk.errors import SpecError
from cotograsp_sdk.hand import load_hand
from cotograsp_sdk.physics.simulate import HandSimulator
from cotograsp_sdk.record import GraspRecord
from helpers import copy_builtin

#: joint_3.0 = 0.8 x joint_2.0 (index), the same on middle and ring; thumb untouched.
COUPLED = {"joint_3.0": "joint_2.0", "joint_7.0": "joint_6.0", "joint_11.0": "joint_10.0"}
MULTIPLIER = 0.8


def _coupled_allegro(tmp_path, list_followers: bool = False):
    yaml_path = copy_builtin("allegro", tmp_path)
    urdf = yaml_path.with_name("allegro_hand_right.urdf")
    text = urdf.read_text()
    for follower, leader in COUPLED.items():
        text = re.sub(rf'(<joint name="{re.escape(follower)}" type="revolute">.*?)(</joint>)',
                      rf'\1  <mimic joint="{leader}" multiplier="{MULTIPLIER}" offset="0"/>\n  \2', text, count=1,
                      flags=re.S)
    urdf.write_text(text)
    spec = yaml_path.read_text()
    if not list_followers:
        for follower in COUPLED:
            spec = spec.replace(f" {follower},", "")  # the joints list
            spec = re.sub(rf"\n\s+{re.escape(follower)}: [^\n]*", "", spec)  # the poses
    yaml_path.write_text(spec)
    return yaml_path


@pytest.fixture(scope="module")
def coupled(tmp_path_factory):
    return load_hand(str(_coupled_allegro(tmp_path_factory.mktemp("mimic"))))


@pytest.fixture(scope="module")
def plain():
    return load_hand("allegro")


def test_followers_are_derived_not_optimised(coupled, plain):
    assert coupled.model.dof == plain.model.dof - len(COUPLED)
    assert set(coupled.model.mimic) == set(COUPLED)
    assert all(m.leader == COUPLED[f] and m.multiplier == MULTIPLIER for f, m in coupled.model.mimic.items())


def test_fk_follows_the_coupling(coupled, plain):
    q = coupled.model.random_q(4, torch.Generator().manual_seed(0))
    full = torch.zeros(4, plain.model.dof)
    for k, name in enumerate(coupled.spec.joints):
        full[:, plain.spec.joints.index(name)] = q[:, k]
    for follower, leader in COUPLED.items():
        full[:, plain.spec.joints.index(follower)] = MULTIPLIER * q[:, coupled.spec.joints.index(leader)]
    got, want = coupled.model.link_transforms(q), plain.model.link_transforms(full)
    assert torch.allclose(got, want, atol=1e-6)


def test_records_store_every_joint_and_check_the_followers(coupled):
    q = coupled.model.pose("canonical").numpy()
    joints = coupled.model.joint_dict(q)
    assert set(joints) == set(coupled.spec.joints) | set(COUPLED)
    assert joints["joint_3.0"] == pytest.approx(MULTIPLIER * joints["joint_2.0"])
    rec = GraspRecord.model_construct(joints=joints, squeezed_joints=None, pregrasp_joints=None)
    assert rec.check_joints(coupled, "grasps[0]") == []
    assert np.allclose(rec.q(coupled), q)
    bad = GraspRecord.model_construct(joints=joints | {"joint_3.0": joints["joint_3.0"] + 0.3},
                                      squeezed_joints=None, pregrasp_joints=None)
    problems = bad.check_joints(coupled, "grasps[0]")
    assert len(problems) == 1 and "joint_3.0" in problems[0] and "does not follow 'joint_2.0'" in problems[0]


def test_listing_a_follower_is_refused_with_its_leader_named(tmp_path):
    with pytest.raises(SpecError) as err:
        load_hand(str(_coupled_allegro(tmp_path, list_followers=True)))
    msg = str(err.value)
    assert "joint_3.0" in msg and "follows 'joint_2.0' through <mimic>" in msg and "embodiment.yaml:" in msg


def test_pybullet_drives_the_followers(coupled):
    sim = HandSimulator(coupled)
    try:
        from cotograsp_sdk.physics.protocol import PROTOCOLS

        sim._setup(PROTOCOLS["strict"])
        c = sim.client
        q_open, q_curl = coupled.model.pose("open").numpy(), coupled.model.pose("canonical").numpy()
        sim._reset_joints(q_open)
        sim._set_targets(q_curl)
        for _ in range(500):  # 1 s: every joint reaches its target
            p.stepSimulation(physicsClientId=c)
        state = {name: p.getJointState(sim.body, i, physicsClientId=c)[0]
                 for name, i in [*zip(coupled.spec.joints, sim.joint_ids), *sim.derived_ids.items()]}
        for follower, leader in COUPLED.items():
            assert state[follower] == pytest.approx(MULTIPLIER * q_curl[coupled.spec.joints.index(leader)], abs=0.02)
            assert state[leader] == pytest.approx(q_curl[coupled.spec.joints.index(leader)], abs=0.02)
    finally:
        sim.close()


def _edit_urdf(yaml_path, old: str, new: str) -> None:
    urdf = yaml_path.with_name("allegro_hand_right.urdf")
    text = urdf.read_text()
    assert old in text
    urdf.write_text(text.replace(old, new, 1))


@pytest.mark.parametrize("case, message", [
    ("cycle", "<mimic> joints follow each other in a cycle: ['joint_2.0', 'joint_3.0']"),
    ("fixed_leader", "<mimic> of joint 'joint_3.0' names 'joint_3.0_tip', which is not a movable URDF joint"),
    ("frozen_follower", "joint 'joint_3.0' follows 'joint_2.0' through <mimic>: freeze the leader"),
])
def test_bad_couplings_are_refused_with_the_joints_named(tmp_path, case, message):
    yaml_path = _coupled_allegro(tmp_path)
    if case == "cycle":  # joint_2.0 follows joint_3.0, which follows joint_2.0
        _edit_urdf(yaml_path, '<joint name="joint_2.0" type="revolute">',
                   '<joint name="joint_2.0" type="revolute">\n    <mimic joint="joint_3.0" multiplier="1.0" offset="0"/>')
        spec = yaml_path.read_text().replace(" joint_2.0,", "")
        yaml_path.write_text(re.sub(r"\n\s+joint_2\.0: [^\n]*", "", spec))
    elif case == "fixed_leader":
        _edit_urdf(yaml_path, '<mimic joint="joint_2.0"', '<mimic joint="joint_3.0_tip"')
    else:
        yaml_path.write_text(yaml_path.read_text().replace("poses:", "frozen_joints: {joint_3.0: 0.1}\nposes:", 1))
    with pytest.raises(SpecError) as err:
        load_hand(str(yaml_path))
    assert message in str(err.value)


def test_validate_warns_about_joints_without_effort(capsys, tmp_path):
    from helpers import run_cli

    yaml_path = _coupled_allegro(tmp_path)
    text = yaml_path.with_name("allegro_hand_right.urdf").read_text()
    start = text.index('<joint name="joint_1.0" type="revolute">')
    limit = text.index('effort="15"', start)
    yaml_path.with_name("allegro_hand_right.urdf").write_text(text[:limit] + 'effort="0"' + text[limit + len('effort="15"'):])
    code, out, err = run_cli(capsys, "embodiment", "validate", str(yaml_path))
    assert code == 0, err
    assert "warning: the URDF declares no effort for 1 joints (joint_1.0); the physics check drives them with 0.1 N m" in out
    assert "3 joints follow others through <mimic>: joint_3.0 <- joint_2.0" in out
