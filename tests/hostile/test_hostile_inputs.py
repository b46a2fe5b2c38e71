"""Hostile files and values, one class at a time (tests/hostile/README.md): each is refused
with one `error:` message naming the file, field or flag (exit 1, no traceback), before any
long work, and nothing is written outside the places the command owns."""

from __future__ import annotations

import json
import os
import resource
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from cotograsp_sdk.plugins.registry import get_registry, local_hands_dir
from helpers import run_cli
from hostile_files import billion_laughs, fifo, palm_mesh, scratch_hand, set_yaml_value, tree, with_palm_mesh


@pytest.fixture
def home(tmp_path, monkeypatch):
    monkeypatch.setenv("COTO_HOME", str(tmp_path / "home"))
    return tmp_path / "home"


def refused(capsys, *argv: str) -> str:
    """Run the CLI; assert exit 1 with an `error:` message and no traceback; return stderr."""
    code, out, err = run_cli(capsys, *argv)
    assert code == 1, (code, out, err)
    assert err.startswith("error: ") and "Traceback" not in err, err
    return err


# -- 1. files read or written outside the store -------------------------------------------
def _outside_mesh(tmp_path: Path) -> Path:
    return palm_mesh(tmp_path / "outside" / "evil.stl")


SECURITY = {
    # an absolute mesh path with `..` passed a lexical inside-the-folder test and was copied out of the store
    "mesh_absolute_dotdot": lambda t: {"urdf_edit": with_palm_mesh(f"{t}/hand/../outside/evil.stl")},
    "mesh_package_climbs_out": lambda t: {"urdf_edit": with_palm_mesh("package://../outside/evil.stl")},
    "mesh_symlink_out": lambda t: (os.symlink(t / "outside" / "evil.stl", t / "hand" / "palm.stl"),
                                   {"urdf_edit": with_palm_mesh("palm.stl")})[1],
    "checkpoint_outside": lambda t: {"yaml_edit": lambda s: s.replace("checkpoint: ", "checkpoint: ../outside/", 1)},
}


@pytest.mark.parametrize("case", sorted(SECURITY))
@pytest.mark.parametrize("command", ["validate", "add"])
def test_paths_out_of_the_hand_folder_are_refused(capsys, home, tmp_path, case, command):
    _outside_mesh(tmp_path)
    (tmp_path / "hand").mkdir()
    edits = SECURITY[case](tmp_path)
    yaml_path = scratch_hand(tmp_path / "hand", **edits)
    before = tree(tmp_path)
    err = refused(capsys, "embodiment", command, str(yaml_path))
    assert "outside the YAML's folder" in err or "leaves the YAML's folder" in err, err
    assert str(yaml_path) in err  # file:line key message
    assert tree(tmp_path) == before  # nothing copied anywhere, the store included
    assert not (local_hands_dir() / "hostile").exists()


# -- 2. resource exhaustion from small files ----------------------------------------------
def _limited(max_bytes: int):
    def apply() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (max_bytes, max_bytes))
    return apply


def test_billion_laughs_yaml_is_cut_off(tmp_path, home):
    """9 levels of 10 aliases = 10^9 values; refused within a few seconds, under a 4 GB cap."""
    spec = tmp_path / "laughs.yaml"
    spec.write_text(billion_laughs())
    proc = subprocess.run([sys.executable, "-m", "cotograsp_cli.main", "embodiment", "validate", str(spec)],
                          capture_output=True, text=True, timeout=120, preexec_fn=_limited(4 << 30),
                          env={**os.environ, "COTO_HOME": str(home)})
    assert proc.returncode == 1, proc.stderr
    assert "expands to more than 100000 values" in proc.stderr and "Traceback" not in proc.stderr


def test_spec_too_large_is_refused(capsys, home, tmp_path):
    spec = tmp_path / "big.yaml"
    spec.write_text("schema_version: 1\n" + "# padding\n" * 200_000)
    assert "too large for a spec" in refused(capsys, "embodiment", "validate", str(spec))


def test_palm_mesh_in_millimetres_is_refused_before_sampling(capsys, home, tmp_path):
    palm_mesh(tmp_path / "hand" / "palm_mm.stl", scale=1000.0)
    yaml_path = scratch_hand(tmp_path / "hand", urdf_edit=with_palm_mesh("palm_mm.stl"))
    err = refused(capsys, "embodiment", "validate", str(yaml_path))
    assert "link 'palm_link' is 113 m across" in err and "millimetres?" in err and 'scale="0.001' in err, err


def test_surface_samples_are_bounded(capsys, home, tmp_path):
    yaml_path = scratch_hand(tmp_path / "hand", yaml_edit=lambda s: s.replace(
        "handprint: {", "handprint: {samples_per_cm2: 2000, ", 1) if "handprint: {" in s else s + "\nhandprint: {samples_per_cm2: 2000}\n")
    err = refused(capsys, "embodiment", "validate", str(yaml_path))
    assert "handprint.samples_per_cm2" in err and "more than 2000000" in err, err


# -- 3. malformed files that used to raise tracebacks ---------------------------------------
BAD_SPECS = {
    "python_tag": (lambda s: s.replace("version: ", "version: !!python/name:os.system ", 1),
                   "cannot read this value: could not determine a constructor for the tag"),
    "5000_digit_integer": (set_yaml_value("palm_clearance_m", "9" * 5000), "Exceeds the limit (4300 digits)"),
    "inf_min_height": (set_yaml_value("min_height_m", ".inf"), "pose_sampling.min_height_m  Input should be a finite number"),
    "nan_palm_direction": (lambda s: s.replace("palm_direction: [1, 0, 0]", "palm_direction: [.nan, 0, 0]"),
                           "palm_direction.0  Input should be a finite number"),
    "nan_half_space_offset": (set_yaml_value("offset_m", ".nan"), "offset_m  Input should be a finite number"),
    "huge_min_height": (set_yaml_value("min_height_m", "1000.0"), "less than or equal to 1"),
    "huge_energy_weight": (lambda s: s.replace("energy_weights: {", "energy_weights: {wrench: 1.0e+30, ", 1),
                           "energy_weights.wrench  Input should be less than or equal to 10000"),
}


@pytest.mark.parametrize("case", sorted(BAD_SPECS))
def test_bad_spec_values_are_refused_with_line_and_key(capsys, home, tmp_path, case):
    edit, fragment = BAD_SPECS[case]
    yaml_path = scratch_hand(tmp_path / "hand", yaml_edit=edit)
    err = refused(capsys, "embodiment", "validate", str(yaml_path))
    assert f"{yaml_path}:" in err and fragment in err, err


BAD_URDFS = {
    "two_roots": (lambda u: u.replace("</robot>", '<link name="stray"/></robot>'), "2 links have no parent joint (palm_link, stray)"),
    "kinematic_loop": (lambda u: u.replace("</robot>", '<joint name="loop" type="fixed"><parent link="link_3.0"/>'
                                                       '<child link="palm_link"/></joint></robot>'), "the joints form a loop"),
    "unknown_child": (lambda u: u.replace("</robot>", '<joint name="j" type="fixed"><parent link="palm_link"/>'
                                                      '<child link="nowhere"/></joint></robot>'), "names child link 'nowhere'"),
}


@pytest.mark.parametrize("case", sorted(BAD_URDFS))
def test_urdf_that_is_not_one_tree_is_refused(capsys, home, tmp_path, case):
    edit, fragment = BAD_URDFS[case]
    yaml_path = scratch_hand(tmp_path / "hand", urdf_edit=edit)
    err = refused(capsys, "embodiment", "validate", str(yaml_path))
    assert "allegro_hand_right.urdf" in err and fragment in err, err


@pytest.fixture(scope="module")
def shipped_checkpoint() -> Path:
    return get_registry().get("allegro").checkpoint_path


def _damaged_checkpoint(folder: Path, shipped: Path, weights=None, record=None, workspace=None) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    for name in ("model.safetensors", "model.json", "workspace.npy"):
        shutil.copy(shipped.with_name(name), folder / name)
    for name, damage in (("model.safetensors", weights), ("model.json", record), ("workspace.npy", workspace)):
        if damage is not None:
            (folder / name).write_bytes(damage((folder / name).read_bytes()))
    return folder / "model.safetensors"


def _unknown_config_key(raw: bytes) -> bytes:
    meta = json.loads(raw)
    meta["config"]["bogus"] = 1
    return json.dumps(meta).encode()


BAD_CHECKPOINTS = {
    "weights_truncated": ({"weights": lambda b: b[: len(b) // 2]}, "damaged or not made with its model.json"),
    "weights_tiny": ({"weights": lambda b: b"abc"}, "damaged or not made with its model.json"),
    "record_truncated": ({"record": lambda b: b[:300]}, "model.json: not valid JSON"),
    "record_unknown_key": ({"record": _unknown_config_key}, "unknown keys ['bogus']"),
    "workspace_garbage": ({"workspace": lambda b: b"\x93NUMPY garbage"}, "workspace.npy: not readable"),
}


@pytest.mark.parametrize("case", sorted(BAD_CHECKPOINTS))
def test_damaged_checkpoint_is_refused_before_synthesis(capsys, home, tmp_path, shipped_checkpoint, case):
    damage, fragment = BAD_CHECKPOINTS[case]
    weights = _damaged_checkpoint(tmp_path / "ckpt", shipped_checkpoint, **damage)
    err = refused(capsys, "grasp", "--hand", "allegro", "--topology", "M3", "--weights", str(weights),
                  "--out", str(tmp_path / "g.json"))
    assert fragment in err, err
    assert not (tmp_path / "g.json").exists()


def test_damaged_checkpoint_is_shown_not_raised(capsys, home, tmp_path, shipped_checkpoint):
    """`embodiment show` is how a user finds out what is wrong with a hand's checkpoint."""
    folder = tmp_path / "hand"
    yaml_path = scratch_hand(folder, yaml_edit=lambda s: s.replace("checkpoint: checkpoint/", "checkpoint: ckpt/", 1))
    _damaged_checkpoint(folder / "ckpt", shipped_checkpoint, record=lambda b: b'{"config": 3, "validation": "x"')
    assert run_cli(capsys, "embodiment", "add", str(yaml_path))[0] == 0
    code, out, err = run_cli(capsys, "embodiment", "show", "hostile")
    assert code == 0 and "unusable: checkpoint record" in out and "not valid JSON" in out, (out, err)


def test_damaged_training_state_is_refused_on_resume(capsys, home, tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "state.pt").write_bytes(b"PK\x03\x04 not a torch file")
    err = refused(capsys, "train", "--hand", "allegro", "--preset", "tiny", "--steps", "1", "--out", str(out), "--resume")
    assert "state.pt: cannot resume from it" in err, err


# -- 4. values that used to be let through -------------------------------------------------
BAD_FLAGS = [
    (("grasp", "--hand", "allegro", "--topology", "M3", "--size", "nan"), "target size (--size) nan is not valid"),
    (("grasp", "--hand", "allegro", "--topology", "M3", "--scale", "-1"), "scale (--scale) -1.0 is not valid"),
    (("grasp", "--hand", "allegro", "--topology", "M3", "--seed", "-1"), "--seed must be >= 0"),
    (("objects", "show", "default:mug", "--size", "inf"), "target size (--size) inf is not valid"),
    (("train", "--hand", "allegro", "--steps", "0"), "--steps must be at least 1"),
    (("train", "--hand", "allegro", "--beta", "nan"), "--beta must be a finite number"),
    (("train", "--hand", "allegro", "--max-minutes", "inf"), "--max-minutes must be a positive number"),
    (("dataset", "--hand", "allegro", "--objects", "default", "--limit", "0", "--out", "{tmp}/d"), "--limit must be at least 1"),
    (("dataset", "--hand", "allegro", "--objects", "default", "--seed", "-1", "--out", "{tmp}/d"), "--seed must be >= 0"),
    (("dataset", "--hand", "allegro", "--objects", "default", "--task-timeout", "inf", "--out", "{tmp}/d"),
     "unit timeout must be a finite positive number"),
    (("bench", "--hand", "allegro", "--objects", "default", "--limit", "0", "--out", "{tmp}/b"), "--limit must be at least 1"),
]


@pytest.mark.parametrize("argv,fragment", BAD_FLAGS, ids=[" ".join(a[0:1] + a[-2:]) for a, _ in BAD_FLAGS])
def test_bad_flag_values_are_refused(capsys, home, tmp_path, argv, fragment):
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    if argv[0] in ("grasp",):
        argv += ["--out", str(tmp_path / "g.json")]
    err = refused(capsys, *argv)
    assert fragment in err, err
    assert not (tmp_path / "g.json").exists() and not (tmp_path / "d" / "units").exists()


# -- 5. outputs ------------------------------------------------------------------------------
@pytest.mark.parametrize("command", ["dataset", "bench"])
def test_out_that_is_a_file_is_refused(capsys, home, tmp_path, command):
    out = tmp_path / "afile"
    out.write_text("mine")
    err = refused(capsys, command, "--hand", "allegro", "--objects", "default", "--per", "1", "--topologies", "M3",
                  "--out", str(out))
    assert f"--out {out} is a file, not a folder" in err
    assert out.read_text() == "mine"


def test_out_that_is_not_a_regular_file_is_refused(capsys, home, tmp_path):
    pipe = fifo(tmp_path / "pipe")
    err = refused(capsys, "grasp", "--hand", "allegro", "--topology", "M3", "--out", str(pipe))
    assert "not a regular file" in err
    assert not pipe.is_file() and pipe.exists()  # still the pipe: never renamed over


def test_a_write_that_fails_midway_is_one_message(tmp_path, home):
    """A file-size limit (the unprivileged stand-in for a full disk: the write itself fails with
    EFBIG instead of ENOSPC) makes the writer fail after the computation: one message, exit 1,
    no half-written file."""
    out = tmp_path / "g.json"

    def small_files() -> None:
        import signal

        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # get EFBIG from write(), not a kill
        resource.setrlimit(resource.RLIMIT_FSIZE, (2048, 2048))

    proc = subprocess.run([sys.executable, "-m", "cotograsp_cli.main", "grasp", "--hand", "allegro", "--topology", "M3",
                           "--out", str(out)], capture_output=True, text=True, timeout=600, preexec_fn=small_files,
                          env={**os.environ, "COTO_HOME": str(home)})
    assert proc.returncode == 1, proc.stderr
    assert "error: cannot write" in proc.stderr and "larger than this system allows" in proc.stderr, proc.stderr
    assert "Traceback" not in proc.stderr
    assert not out.exists() and not list(tmp_path.glob(".g.json.*"))
