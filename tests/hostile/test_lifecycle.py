"""Workers die with their parent (class 6 of tests/hostile/README.md), here for `coto
simulate`'s pool; `coto dataset` and `coto bench` are tested in test_dataset.py. The parent
is killed the moment its workers appear, while they still import: the window in which a
worker used to take its new parent (init) for the one to watch."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import trimesh

from cotograsp_sdk.hand import load_hand
from helpers import children, survivors


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_simulate_workers_die_with_a_killed_parent(tmp_path):
    hand = load_hand("allegro")
    trimesh.creation.icosphere(subdivisions=3, radius=0.03).export(tmp_path / "ball.stl")
    T = np.eye(4)
    T[:3, 3] = [0.08, 0.0, 0.05]
    g = {"requested_topology": "M3", "T_palm_objectfile": T.tolist(), "joints": hand.model.joint_dict(hand.model.pose("open"))}
    grasps = {"format": "cotograsp-grasps", "format_version": 2, "hand": "allegro",
              "object": {"path": str(tmp_path / "ball.stl"), "scale": 1.0}, "grasps": [g] * 8}
    (tmp_path / "g.json").write_text(json.dumps(grasps))
    proc = subprocess.Popen([sys.executable, "-m", "cotograsp_cli.main", "simulate", str(tmp_path / "g.json"), "--workers", "2"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline, workers = time.time() + 120, []
    while time.time() < deadline and len(workers) < 2:
        time.sleep(0.05)
        workers = [w for w in children(proc.pid) if b"resource_tracker" not in open(f"/proc/{w}/cmdline", "rb").read()]
    assert len(workers) >= 2, "the pool never started"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=30)
    assert not survivors(workers), "a worker outlived its parent"
