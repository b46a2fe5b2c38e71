"""`coto dataset` on both backends (local pool, Ray with 2 workers): manifest, resume,
checksums, interruption by SIGINT and SIGKILL, and the loader."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pytest
import trimesh

from cotograsp_sdk.dataset.loader import GraspDataset
from cotograsp_sdk.dataset.run import run_dataset


@pytest.fixture(scope="module")
def objects_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("objs")
    trimesh.creation.icosphere(subdivisions=3, radius=0.03).export(d / "ball.stl")
    trimesh.creation.box(extents=(0.05, 0.04, 0.06)).export(d / "block.stl")
    trimesh.creation.cylinder(radius=0.025, height=0.08).export(d / "can.stl")
    return d


def _check(out, n_tasks):
    m = json.loads((out / "manifest.json").read_text())
    assert m["format"] == "cotograsp-dataset/1" and len(m["tasks"]) == n_tasks
    assert all(st["status"] == "done" for st in m["tasks"].values()), m["tasks"]
    for key, st in m["tasks"].items():
        assert (out / "tasks" / f"{key}.json").is_file() and len(st["sha256"]) == 64
    return m


@pytest.mark.parametrize("backend", ["local", "ray"])
def test_backend_runs_resumes_and_loads(backend, objects_dir, tmp_path):
    if backend == "ray":
        pytest.importorskip("ray")
    out = tmp_path / backend
    s = run_dataset("allegro", str(objects_dir), "M3,M21", 1, out, sim="cotograsp", backend=backend, workers=2, progress=False)
    assert s["tasks"] == 6 and s["done"] == 6 and s["failed"] == 0 and s["ran_now"] == 6
    m = _check(out, 6)
    assert m["last_run"]["backend"] == backend
    again = run_dataset("allegro", str(objects_dir), "M3,M21", 1, out, sim="cotograsp", backend=backend, workers=2, progress=False)
    assert again["ran_now"] == 0  # finished tasks are skipped
    (out / "tasks" / "ball" / "M3.json").write_text("{}")  # a corrupted file fails its checksum: redone
    third = run_dataset("allegro", str(objects_dir), "M3,M21", 1, out, sim="cotograsp", backend=backend, workers=2, progress=False)
    assert third["ran_now"] == 1
    ds = GraspDataset(out)
    a = ds.arrays()
    assert len(a["joints"]) == s["grasps"] and a["joints"].shape[1] == 16 and a["T_palm_object"].shape[1:] == (4, 4)
    assert set(a["requested"]) <= {"M3", "M21"}
    assert len(ds.torch()) == s["grasps"]


def test_other_parameters_need_a_new_folder(objects_dir, tmp_path):
    run_dataset("allegro", str(objects_dir), "M3", 1, tmp_path, backend="local", workers=1, progress=False)
    from cotograsp_sdk.errors import CotoError

    with pytest.raises(CotoError, match="made with other parameters"):
        run_dataset("allegro", str(objects_dir), "M3", 2, tmp_path, backend="local", workers=1, progress=False)


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGKILL], ids=["SIGINT", "SIGKILL"])
def test_kill_midway_then_resume_loses_nothing(sig, objects_dir, tmp_path):
    out = tmp_path / "run"
    cmd = [sys.executable, "-m", "cotograsp_cli.main", "dataset", "--hand", "allegro", "--objects", str(objects_dir),
           "--topologies", "M12,M20,M21", "--per", "1", "--out", str(out), "--workers", "1"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env={**os.environ}, start_new_session=True)
    deadline = time.time() + 240
    done_before = 0
    while time.time() < deadline:
        time.sleep(0.5)
        try:
            m = json.loads((out / "manifest.json").read_text())
        except (FileNotFoundError, json.JSONDecodeError):
            continue
        done_before = sum(st["status"] == "done" for st in m["tasks"].values())
        if done_before >= 2:
            break
    os.killpg(proc.pid, sig) if sig == signal.SIGKILL else proc.send_signal(sig)
    proc.wait(timeout=60)
    m = json.loads((out / "manifest.json").read_text())
    done_at_kill = {k for k, st in m["tasks"].items() if st["status"] == "done"}
    assert len(done_at_kill) >= 2
    if sig == signal.SIGINT:
        assert proc.returncode == 130 and m["interrupted"] is True
        assert not any(st["status"] == "running" for st in m["tasks"].values())
    res = run_dataset("allegro", str(objects_dir), "M12,M20,M21", 1, out, backend="local", workers=1, progress=False)
    m2 = _check(out, 9)
    assert res["ran_now"] == 9 - len(done_at_kill)  # nothing finished is done twice
    for k in done_at_kill:
        assert m2["tasks"][k]["attempts"] == m["tasks"][k]["attempts"]
