"""Fuzz: randomly mutated embodiment YAMLs, grasp files and run manifests fed to their
loaders. Every case either loads or fails with one CotoError message (the CLI's exit 1),
never a traceback, and nothing is written outside the test's folder. Seeded, so a failure
names its case and reproduces."""

from __future__ import annotations

import copy
import json
import random
import time

import numpy as np
import pytest

from cotograsp_sdk.engine.execute import RESULT_FORMAT
from cotograsp_sdk.engine.manifest import Manifest, read_results
from cotograsp_sdk.engine.unit import WorkUnit
from cotograsp_sdk.errors import CotoError
from cotograsp_sdk.grasp_file import check_for_hand, read_grasp_file
from cotograsp_sdk.hand import load_hand
from helpers import run_cli
from hostile_files import scratch_hand, tree

#: Cases per loader: enough to reach every field kind, small enough for CI (about a minute in all).
YAML_CASES, GRASP_CASES, MANIFEST_CASES = 300, 1000, 500
#: Values a mutation puts in place of a scalar.
JUNK = [float("nan"), float("inf"), -float("inf"), 1e308, -1e308, 0, -1, 10**40, "", "x" * 300, None, True, [], {},
        [1, 2], {"a": 1}, "M99", -0.0]
JUNK_YAML = [".nan", ".inf", "-.inf", "1e400", "-1.0e+308", "0", "-1", "9" * 60, "''", "[]", "{}", "~", "true",
             "!!python/object:os.system x", "&a [*a]", "*nowhere", "\"\\x00\"", "[[[[[[[[[[]]]]]]]]]]"]


@pytest.fixture
def home(tmp_path, monkeypatch):
    monkeypatch.setenv("COTO_HOME", str(tmp_path / "home"))
    return tmp_path / "home"


def _mutate_text(text: str, rng: random.Random) -> str:
    lines = text.splitlines()
    for _ in range(rng.randint(1, 3)):
        kind = rng.randrange(6)
        i = rng.randrange(len(lines))
        if kind == 0:
            del lines[i]
        elif kind == 1:
            lines.insert(i, lines[rng.randrange(len(lines))])
        elif kind == 2 and ":" in lines[i]:
            key, _, _ = lines[i].partition(":")
            lines[i] = f"{key}: {rng.choice(JUNK_YAML)}"
        elif kind == 3:
            tokens = lines[i].split(" ")
            tokens[rng.randrange(len(tokens))] = rng.choice(JUNK_YAML)
            lines[i] = " ".join(tokens)
        elif kind == 4:
            j = rng.randrange(len(lines[i]) + 1)
            lines[i] = lines[i][:j] + "".join(rng.choice("{}[]:,&*!|>'\"#\t -") for _ in range(rng.randint(1, 4))) + lines[i][j:]
        else:
            lines = lines[:i]  # truncated
            break
    return "\n".join(lines) + "\n"


def _paths(data, prefix=()):
    yield prefix
    if isinstance(data, dict):
        for k, v in data.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            yield from _paths(v, prefix + (i,))


def _mutate_json(data, rng: random.Random):
    data = copy.deepcopy(data)
    for _ in range(rng.randint(1, 3)):
        path = rng.choice([p for p in _paths(data) if p])
        parent = data
        for k in path[:-1]:
            parent = parent[k]
        if rng.random() < 0.2 and isinstance(parent, dict):
            del parent[path[-1]]
        elif rng.random() < 0.1 and isinstance(parent, dict):
            parent[f"unexpected_{rng.randrange(9)}"] = copy.deepcopy(rng.choice(JUNK))
        else:
            parent[path[-1]] = copy.deepcopy(rng.choice(JUNK))  # a copy: never an object inside itself
    return data


def _text_of(data, rng: random.Random) -> str:
    text = json.dumps(data)  # NaN and Infinity as JSON's non-standard literals: the loaders see them too
    return text[: rng.randrange(len(text))] if rng.random() < 0.1 else text


def _run_cases(n: int, one, tmp_path, home) -> None:
    """Run `one(case, rng)` n times; anything but a CotoError fails with the case number."""
    before_home = tree(home)
    t0 = time.perf_counter()
    outcomes = {"loaded": 0, "refused": 0}
    for case in range(n):
        rng = random.Random(case)
        try:
            one(case, rng)
            outcomes["loaded"] += 1
        except CotoError:
            outcomes["refused"] += 1
        except Exception as err:  # noqa: BLE001 - this is what the test is for
            raise AssertionError(f"case {case}: {type(err).__name__}: {err}") from err
    print(f"{one.__name__}: {n} cases in {time.perf_counter() - t0:.1f} s: {outcomes}")
    assert outcomes["refused"] > n // 4  # the mutations do break things: the test is not vacuous
    assert tree(home) - before_home <= {p for p in tree(home) if p.startswith("cache")}  # only caches, inside home


def test_fuzz_embodiment_yaml(capsys, tmp_path, home):
    base = scratch_hand(tmp_path / "base", name="fuzzhand")
    text = base.read_text()

    def embodiment_yaml(case, rng):
        folder = tmp_path / f"c{case}"
        spec = scratch_hand(folder, name="fuzzhand")
        spec.write_text(_mutate_text(text, rng))
        before = tree(tmp_path)
        code, out, err = run_cli(capsys, "embodiment", "validate", str(spec))
        assert code in (0, 1), (case, code, err)
        assert "Traceback" not in err and (code == 0 or err.startswith("error: ")), (case, err)
        written = tree(tmp_path) - before  # validate writes nothing but caches (the handprint), under home
        assert all(p == "home" or p.startswith("home/cache") for p in written), (case, written)
        if code == 1:
            raise CotoError(err)

    _run_cases(YAML_CASES, embodiment_yaml, tmp_path, home)


@pytest.fixture(scope="module")
def allegro():
    return load_hand("allegro")


def test_fuzz_grasp_files(tmp_path, home, allegro):
    T = np.eye(4)
    T[:3, 3] = [0.1, 0.02, 0.03]
    g = {"requested_topology": "M3", "T_palm_objectfile": T.tolist(),
         "joints": allegro.model.joint_dict(allegro.model.pose("canonical")),
         "squeezed_joints": allegro.model.joint_dict(allegro.model.pose("canonical")),
         "energy": {"dist": 0.1}, "max_penetration_mm": 1.0}
    base = {"format": "cotograsp-grasps", "format_version": 2, "hand": "allegro",
            "object": {"path": "mug.obj", "scale": 1.0}, "grasps": [g, copy.deepcopy(g)]}
    path = tmp_path / "g.json"

    def grasp_file(case, rng):
        path.write_text(_text_of(_mutate_json(base, rng), rng))
        f = read_grasp_file(path)
        check_for_hand(f, allegro, f"grasp file {path}")

    _run_cases(GRASP_CASES, grasp_file, tmp_path, home)


def test_fuzz_manifests(tmp_path, home):
    units = [WorkUnit("allegro", f"obj{i}", f"obj{i}.stl", None, None, "M3", 1, 0, ("strict",)) for i in range(3)]
    out = tmp_path / "run"
    for u in units:
        (out / u.relpath).parent.mkdir(parents=True, exist_ok=True)
        (out / u.relpath).write_text(json.dumps({"format": RESULT_FORMAT, "unit": u.to_dict(), "status": "done", "grasps": []}))
    m = Manifest(out, "dataset", {"per": 1}, units)
    for u in units:
        m.update(u, status="done", sha256=__import__("hashlib").sha256((out / u.relpath).read_bytes()).hexdigest())
    m.save()
    base = json.loads((out / "manifest.json").read_text())

    def manifest(case, rng):
        (out / "manifest.json").write_text(_text_of(_mutate_json(base, rng), rng))
        try:
            read_results(out, units)  # the loader: read-only
        finally:
            rebuilt = Manifest(out, "dataset", {"per": 1}, units)  # a resume: reads or rebuilds
            assert all(rebuilt.is_finished(u) for u in units) or rebuilt.recovered is None, case
            (out / "manifest.json.damaged").unlink(missing_ok=True)

    _run_cases(MANIFEST_CASES, manifest, tmp_path, home)
