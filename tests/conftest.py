"""Per-embodiment parametrisation: `pytest --embodiment=shadow,allegro` (default: all installed)."""

from __future__ import annotations

import os
import tempfile

import pytest

# Keep the user's store and caches out of the tests; one shared cache per session.
if "COTO_HOME" not in os.environ:
    os.environ["COTO_HOME"] = tempfile.mkdtemp(prefix="coto-test-home-")


def pytest_addoption(parser):
    parser.addoption("--embodiment", default="all", help="comma-separated hand names, or 'all' (installed hands)")


def _selected(config) -> list[str]:
    from cotograsp_sdk.plugins.registry import get_registry

    value = config.getoption("--embodiment")
    names = get_registry().names()
    if value == "all":
        return names
    chosen = [v.strip() for v in value.split(",") if v.strip()]
    unknown = [c for c in chosen if c not in names]
    if unknown:
        raise pytest.UsageError(f"--embodiment: unknown {unknown}; installed: {names}")
    return chosen


def pytest_generate_tests(metafunc):
    if "embodiment_name" in metafunc.fixturenames:
        metafunc.parametrize("embodiment_name", _selected(metafunc.config), scope="session")


@pytest.fixture(scope="module")
def ball(tmp_path_factory):
    """A 3 cm icosphere and its ObjectGeometry (a coarse 40^3 grid, uncached): (GraspObject, ObjectGeometry)."""
    import trimesh

    from cotograsp_sdk.objects.geometry import ObjectGeometry
    from cotograsp_sdk.objects.loading import load_object

    path = tmp_path_factory.mktemp("ball") / "ball.stl"
    trimesh.creation.icosphere(subdivisions=4, radius=0.03).export(path)
    obj = load_object(path)
    return obj, ObjectGeometry(obj, resolution=40, use_cache=False)
