"""The wheel holds every package of the tree (the pyproject lists them by hand)."""

from __future__ import annotations

import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_every_subpackage_is_in_the_pyproject():
    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    found = {".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "cotograsp_sdk").rglob("__init__.py")}
    assert found - listed == set(), "add these to [tool.setuptools] packages in pyproject.toml"
    assert {"cotograsp_cli", "cotograsp_templates"} <= listed


def test_checked_in_results_carry_no_machine_paths():
    """Results name the SDK's objects portably (pybullet_data:...) and files relative to the repo."""
    import re

    absolute = re.compile(r'"(/(?:work|root|home|tmp|usr|opt)/[^"]*)"')
    found = {str(p.relative_to(ROOT)): m.group(1) for p in (ROOT / "benchmarks" / "results").rglob("*.json")
             for m in [absolute.search(p.read_text())] if m}
    assert found == {}, found
