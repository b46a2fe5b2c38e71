"""The CLI's documentation and uniform conventions: docs/cli.md matches the parsers, the exit-code
table matches errors.py, flags are spelt one way, `coto --help` loads no heavy library, and bad names fail before torch loads."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from cotograsp_cli.main import COMMANDS, build_parser
from cotograsp_cli.reference import END, START, render
from cotograsp_sdk import errors

DOC = Path(__file__).resolve().parents[1] / "docs" / "cli.md"


def _leaf_parsers():
    import argparse

    top = build_parser(full=True)
    sub = next(a for a in top._actions if isinstance(a, argparse._SubParsersAction))
    for name, p in sub.choices.items():
        inner = next((a for a in p._actions if isinstance(a, argparse._SubParsersAction)), None)
        yield from ((f"{name} {n}", q) for n, q in inner.choices.items()) if inner else [(name, p)]


def test_reference_in_docs_matches_the_parsers():
    doc = DOC.read_text()
    block = doc.split(START, 1)[1].split(END, 1)[0].strip()
    assert block == render(build_parser(full=True)).strip(), \
        "docs/cli.md is out of date: run `python -m cotograsp_cli.reference --write docs/cli.md`"


def test_exit_code_table_matches_errors_module():
    doc = DOC.read_text()
    table = dict(re.findall(r"^\| (\d+) \| ([^|]+) \|$", doc, re.M))
    codes = {getattr(errors, n) for n in dir(errors) if n.startswith("EXIT_")}
    assert {int(k) for k in table} == codes


def test_zone_table_in_docs_matches_the_zones_module():
    from pathlib import Path

    from cotograsp_sdk.zones import ZONES

    doc = (Path(__file__).parent.parent / "docs" / "zones.md").read_text()
    rows = {int(z): (n, p) for z, n, p in re.findall(r"^\| (\d+) \| `([a-z_]+)` \| ([a-z]+) \|$", doc, re.M)}
    assert rows == ZONES


def test_flags_are_uniform():
    for name, p in _leaf_parsers():
        sim = [a for a in p._actions if "--sim" in a.option_strings]
        assert all(a.nargs == 0 for a in sim), name  # a switch at most: presets are chosen with --protocol everywhere
    reporting = {"embodiment list", "embodiment show", "embodiment validate", "embodiment add", "topology list",
                 "topology show", "classify", "objects list", "objects show", "train", "grasp", "simulate", "bench", "dataset"}
    for name, p in _leaf_parsers():
        if name in reporting:
            assert "--json" in {o for a in p._actions for o in a.option_strings}, name
    physics = {"grasp", "simulate", "bench", "dataset"}
    for name, p in _leaf_parsers():
        if name in physics:
            assert "--protocol" in {o for a in p._actions for o in a.option_strings}, name


def test_help_imports_no_heavy_library():
    code = ("import sys; from cotograsp_cli.main import build_parser; build_parser(['--help']);"
            "print(sorted(m for m in ('torch', 'trimesh', 'pybullet', 'scipy') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
    res = subprocess.run([sys.executable, "-m", "cotograsp_cli.main", "--help"], capture_output=True, text=True)
    assert res.returncode == 0 and all(c in res.stdout for c in COMMANDS)


@pytest.mark.parametrize("argv,fragment", [
    (["grasp", "--hand", "nohand", "--topology", "M3"], "unknown hand 'nohand'"),
    (["grasp", "--hand", "shadow", "--topology", "M42"], "unknown topology 'M42'"),
    (["grasp", "--hand", "allegro", "--topology", "M3", "--object", "nothere.obj"], "SET:NAME"),
    (["grasp", "--hand", "allegro", "--topology", "M3", "--object", "dev:nope"], "no object 'nope' in set 'dev'"),
    (["simulate", "nothere.json"], "grasp file nothere.json: not found"),
    (["classify", "nothere.json"], "grasp file nothere.json: not found"),
    (["view", "nothere.json"], "grasp file nothere.json: not found"),
    (["view", "--hand", "nohand"], "unknown hand 'nohand'"),
    (["train", "--hand", "allegro,nohand"], "unknown hand 'nohand'"),
    (["dataset", "--hand", "nohand", "--objects", "dev", "--out", "nowhere"], "unknown hand 'nohand'"),
])
def test_a_misnamed_hand_object_or_file_fails_before_torch_loads(argv, fragment, tmp_path):
    """It costs the user half a second, not the seconds torch, the hand and the network take to
    load: in a fresh interpreter, the command exits 1 with its message and never imports torch."""
    code = f"import sys; from cotograsp_cli.main import main; rc = main({argv!r}); print(rc, 'torch' in sys.modules)"
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert run.stdout.split() == ["1", "False"], run.stdout + run.stderr
    assert fragment in run.stderr, run.stderr


@pytest.mark.parametrize("argv,code", [
    (["grasp", "--hand", "allegro"], 2),  # a missing required flag: usage
    (["simulate", "g.json", "--protocol", "gentle"], 2),
    (["nosuchcommand"], 2),
])
def test_usage_errors_exit_2(argv, code, capsys):
    from cotograsp_cli.main import main

    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == code


def test_option_values_are_validated(capsys, tmp_path):
    from helpers import run_cli

    code, _, err = run_cli(capsys, "grasp", "--hand", "allegro", "--topology", "M3", "--pose-budget", "-1",
                           "--out", str(tmp_path / "g.json"))
    assert code == 1 and "--pose-budget: -1 is not valid: Input should be greater than or equal to 1" in err
    code, _, err = run_cli(capsys, "grasp", "--hand", "allegro", "--topology", "M3", "--seed", "-1",
                           "--out", str(tmp_path / "g.json"))
    assert code == 1 and "--seed must be >= 0, got -1" in err
    code, _, err = run_cli(capsys, "train", "--hand", "allegro", "--steps", "0")
    assert code == 1 and "--steps must be at least 1, got 0" in err
    code, _, err = run_cli(capsys, "train", "--hand", "allegro", "--nproc", "3")
    assert code == 1 and "batch of 16 does not split evenly" in err
    code, _, err = run_cli(capsys, "train", "--hand", "allegro", "--realising-fraction", "1.5")
    assert code == 1 and "--realising-fraction must be in [0, 1], got 1.5" in err
    code, _, err = run_cli(capsys, "train", "--hand", "allegro", "--lr", "0")
    assert code == 1 and "--lr must be a number in (0, 1), got 0.0" in err
    code, _, err = run_cli(capsys, "train", "--hand", "allegro", "--device", "tpu")
    assert code == 1 and "--device must be cpu, cuda or cuda:N" in err
    code, _, err = run_cli(capsys, "bench", "--out", str(tmp_path / "b"), "--limit", "0")
    assert code == 1 and "--limit must be at least 1, got 0" in err
    code, _, err = run_cli(capsys, "bench", "--hand", "allegro", "--out", str(tmp_path / "b"), "--per", "0")
    assert code == 1 and "--per must be at least 1, got 0" in err
    code, _, err = run_cli(capsys, "bench", "--hand", "allegro", "--limit", "1", "--out", str(tmp_path / "b"), "--retries", "-1")
    assert code == 1 and "retries must be >= 0, got -1" in err
    code, _, err = run_cli(capsys, "bench", "--hand", "allegro", "--limit", "1", "--out", str(tmp_path / "b"), "--cell-timeout", "0")
    assert code == 1 and "unit timeout must be a finite positive number of seconds, got 0.0" in err
    code, _, err = run_cli(capsys, "dataset", "--hand", "allegro", "--objects", "dev", "--out", str(tmp_path / "d"), "--per", "0")
    assert code == 1 and "--per must be at least 1, got 0" in err
    assert not (tmp_path / "b").exists() and not (tmp_path / "d").exists()  # refused before anything was written
    from cotograsp_sdk.errors import CotoError
    from cotograsp_sdk.network.config import NetworkConfig
    from cotograsp_sdk.synthesis.options import SynthesisOptions

    with pytest.raises(Exception, match="greater than or equal to 1"):
        SynthesisOptions(resample_budget=-1)
    with pytest.raises(CotoError, match=r"network config: unknown keys \['num_heads'\]"):
        NetworkConfig.from_dict({"architecture": 2, "num_heads": 4})
