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
from helpers import children as _children, survivors


@pytest.fixture(scope="module")
def objects_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("objs")
    trimesh.creation.icosphere(subdivisions=3, radius=0.03).export(d / "ball.stl")
    trimesh.creation.box(extents=(0.05, 0.04, 0.06)).export(d / "block.stl")
    trimesh.creation.cylinder(radius=0.025, height=0.08).export(d / "can.stl")
    return d


def _check(out, n_tasks):
    m = json.loads((out / "manifest.json").read_text())
    assert m["format"] == "cotograsp-run/1" and m["kind"] == "dataset" and len(m["units"]) == n_tasks
    assert all(st["status"] == "done" for st in m["units"].values()), m["units"]
    for key, st in m["units"].items():
        assert (out / "units" / f"{key}.json").is_file() and len(st["sha256"]) == 64
    return m


@pytest.mark.parametrize("backend", ["local", "ray"])
def test_backend_runs_resumes_and_loads(backend, objects_dir, tmp_path):
    if backend == "ray":
        pytest.importorskip("ray")
    out = tmp_path / backend
    s = run_dataset("allegro", str(objects_dir), "M3", 1, out, protocol="cotograsp", backend=backend, workers=2, progress=False)
    assert s["tasks"] == 3 and s["done"] == 3 and s["failed"] == 0 and s["ran_now"] == 3
    m = _check(out, 3)
    assert m["last_run"]["backend"] == backend and m["last_run"]["device"] == "cpu"
    assert {json.loads(f.read_text())["synthesis"]["device"] for f in (out / "units").rglob("*.json")} == {"cpu"}
    again = run_dataset("allegro", str(objects_dir), "M3", 1, out, protocol="cotograsp", backend=backend, workers=2, progress=False)
    assert again["ran_now"] == 0  # finished tasks are skipped
    (out / "units" / "allegro" / "ball" / "M3.json").write_text("{}")  # a corrupted file fails its checksum: redone
    third = run_dataset("allegro", str(objects_dir), "M3", 1, out, protocol="cotograsp", backend=backend, workers=2, progress=False)
    assert third["ran_now"] == 1
    manifest = out / "manifest.json"
    manifest.write_text(manifest.read_text()[:400])  # truncated: rebuilt from the unit files, nothing redone
    fourth = run_dataset("allegro", str(objects_dir), "M3", 1, out, protocol="cotograsp", backend=backend, workers=2, progress=False)
    assert fourth["ran_now"] == 0 and fourth["done"] == 3 and (out / "manifest.json.damaged").is_file()
    ds = GraspDataset(out)
    a = ds.arrays()
    assert len(a["joints"]) == s["grasps"] and a["joints"].shape[1] == 16 and a["T_palm_objectfile"].shape[1:] == (4, 4)
    assert set(a["requested"]) == {"M3"}
    assert len(ds.torch()) == s["grasps"]


def test_other_parameters_need_a_new_folder(objects_dir, tmp_path):
    run_dataset("allegro", str(objects_dir), "M3", 1, tmp_path, backend="local", workers=1, progress=False)
    from cotograsp_sdk.errors import CotoError

    with pytest.raises(CotoError, match="made with other parameters"):
        run_dataset("allegro", str(objects_dir), "M3", 2, tmp_path, backend="local", workers=1, progress=False)


def _start_dataset(objects_dir, out) -> subprocess.Popen:
    """`coto dataset` in a subprocess of its own session: 3 units (one topology on 3 objects), one worker."""
    cmd = [sys.executable, "-m", "cotograsp_cli.main", "dataset", "--hand", "allegro", "--objects", str(objects_dir),
           "--topologies", "M12", "--per", "1", "--out", str(out), "--workers", "1"]
    # SIGINT back to its default in the child: a suite started from a background job (`cmd &` in
    # a script) inherits SIGINT ignored, and Python then installs no Ctrl-C handler, so the
    # signal this test sends would be ignored (seen: the run went on to the end).
    return subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))


def _wait_until_done(out, n: int, timeout_s: float = 240) -> dict:
    """The manifest once at least n units are done (polled every 0.2 s)."""
    deadline = time.time() + timeout_s
    while time.time() < deadline:
        time.sleep(0.2)
        try:
            m = json.loads((out / "manifest.json").read_text())
        except (FileNotFoundError, json.JSONDecodeError):
            continue
        if sum(st["status"] == "done" for st in m["units"].values()) >= n:
            return m
    raise AssertionError(f"fewer than {n} units done after {timeout_s} s")


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGKILL], ids=["SIGINT", "SIGTERM", "SIGKILL"])
def test_kill_midway_then_resume_loses_nothing(sig, objects_dir, tmp_path):
    out = tmp_path / "run"
    proc = _start_dataset(objects_dir, out)
    _wait_until_done(out, 1)
    os.killpg(proc.pid, sig) if sig == signal.SIGKILL else proc.send_signal(sig)
    proc.wait(timeout=60)
    m = json.loads((out / "manifest.json").read_text())
    done_at_kill = {k for k, st in m["units"].items() if st["status"] == "done"}
    assert 1 <= len(done_at_kill) < 3, "the run finished before the signal: nothing was tested"
    if sig in (signal.SIGINT, signal.SIGTERM):  # a scheduler's SIGTERM stops the run as Ctrl-C does
        assert proc.returncode == 130 and m["interrupted"] is True
        assert not any(st["status"] == "running" for st in m["units"].values())
    res = run_dataset("allegro", str(objects_dir), "M12", 1, out, backend="local", workers=1, progress=False)
    m2 = _check(out, 3)
    assert res["ran_now"] == 3 - len(done_at_kill)  # nothing finished is done twice
    for k in done_at_kill:
        assert m2["units"][k]["attempts"] == m["units"][k]["attempts"]


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_workers_die_with_a_killed_parent(objects_dir, tmp_path):
    """SIGKILL of the main process alone (not its group): its pool worker must stop too, and
    write no unit file that no manifest records."""
    out = tmp_path / "run"
    proc = _start_dataset(objects_dir, out)
    _wait_until_done(out, 1)
    workers = _children(proc.pid)
    assert workers, "the dataset run has no worker process"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=30)
    files_at_kill = set(out.glob("units/*/*/*.json"))
    assert not survivors(workers, within_s=10), "a worker outlived its parent"
    time.sleep(1.0)
    assert set(out.glob("units/*/*/*.json")) <= files_at_kill | set()  # nothing written after the parent died
