"""Object loading, geometry queries and object sets, on real meshes (trimesh primitives and
pybullet_data), plus every bad input of the objects issue."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch
import trimesh

from cotograsp_sdk.errors import CotoError
from cotograsp_sdk.objects.geometry import ObjectGeometry
from cotograsp_sdk.objects.loading import MAX_FACES, load_object
from cotograsp_sdk.objects.sets import object_ref, object_set, pybullet_data_dir, resolve_objects
from helpers import run_cli

#: Grid resolution for tests (coarser than the default 64, for speed).
TEST_RES = 40


@pytest.fixture
def sphere_file(tmp_path):
    m = trimesh.creation.icosphere(subdivisions=4, radius=0.04)
    m.apply_translation([0.5, -0.2, 0.1])  # off-centre: loading recentres it
    path = tmp_path / "ball.stl"
    m.export(path)
    return path


def test_load_recentres_and_keeps_original_frame(sphere_file):
    obj = load_object(sphere_file)
    assert np.allclose(obj.mesh.bounds.mean(0), 0, atol=1e-6)
    np.testing.assert_allclose(obj.T_original_centred[:3, 3], [0.5, -0.2, 0.1], atol=1e-4)
    np.testing.assert_allclose(obj.extents, 0.08, atol=1e-3)


def test_urdf_scale_is_applied():
    obj = load_object(pybullet_data_dir() / "random_urdfs" / "000" / "000.urdf")
    assert obj.scale == pytest.approx(0.015)
    assert 0.01 < obj.extents.max() < 0.2


def test_a_recorded_urdf_object_reloads_at_the_size_it_was_grasped_at():
    """Grasp files record the total scale (URDF scale included); the simulator's loader must
    not apply the URDF's scale a second time (it did: `coto simulate` failed on random_urdfs)."""
    from cotograsp_sdk.physics import batch

    path = pybullet_data_dir() / "random_urdfs" / "000" / "000.urdf"
    grasped = load_object(path, scale=2.0)
    assert grasped.scale == pytest.approx(0.03)
    again = load_object(path, total_scale=grasped.scale)
    np.testing.assert_allclose(again.extents, grasped.extents, rtol=1e-9)
    batch._init("allegro", str(path), grasped.scale)
    np.testing.assert_allclose(batch._WORKER["obj"].extents, grasped.extents, rtol=1e-9)


def test_sdf_matches_exact_sphere(sphere_file):
    geo = ObjectGeometry(load_object(sphere_file), resolution=TEST_RES, use_cache=False)
    rng = np.random.default_rng(0)
    q = torch.tensor(rng.uniform(-0.06, 0.06, (2000, 3)), dtype=torch.float32)
    exact = q.norm(dim=1) - 0.04
    err = (geo.signed_distance(q) - exact).abs()
    assert err.mean() < 0.001 and err.max() < 0.004  # metres
    d, g = geo.signed_distance_and_gradient(q[:100])
    radial = q[:100] / q[:100].norm(dim=1, keepdim=True)
    assert ((g / g.norm(dim=1, keepdim=True)) * radial).sum(1).mean() > 0.95  # gradient points outwards
    assert geo.signed_distance(torch.zeros(1, 3)) < -0.035  # the centre is inside


def test_nearest_surface_and_convexity(sphere_file, tmp_path):
    geo = ObjectGeometry(load_object(sphere_file), resolution=TEST_RES, use_cache=False)
    p, n, d = geo.nearest_surface(torch.tensor([[0.1, 0.0, 0.0]]))
    np.testing.assert_allclose(p[0].numpy(), [0.04, 0, 0], atol=2e-3)
    assert n[0, 0] > 0.95 and d[0] == pytest.approx(0.06, abs=2e-3)
    assert geo.convexity > 0.9
    torus = trimesh.creation.torus(major_radius=0.035, minor_radius=0.008)
    torus.export(tmp_path / "torus.obj")
    exact = torus.volume / torus.convex_hull.volume  # about 0.5
    c = ObjectGeometry(load_object(tmp_path / "torus.obj"), resolution=TEST_RES, use_cache=False).convexity
    assert c == pytest.approx(exact, abs=0.06)


def test_non_watertight_mesh_and_point_cloud(tmp_path):
    mug = ObjectGeometry(load_object(pybullet_data_dir() / "objects" / "mug.obj"), resolution=TEST_RES, use_cache=False)
    assert not mug.obj.mesh.is_watertight and 0.1 < mug.convexity < 0.7
    pts = trimesh.creation.icosphere(4, 0.03).sample(3000)
    np.save(tmp_path / "cloud.npy", pts)
    cloud = load_object(tmp_path / "cloud.npy")  # normals estimated
    assert cloud.mesh is None and cloud.normals.shape == (3000, 3)
    outward = (cloud.normals * cloud.points).sum(1) > 0
    assert outward.mean() > 0.99
    geo = ObjectGeometry(cloud, resolution=TEST_RES, use_cache=False)
    assert geo.signed_distance(torch.zeros(1, 3)) < -0.02


def test_the_sdf_sign_is_the_winding_number_everywhere_in_the_grid():
    """The winding number is evaluated only inside the mesh's bounding box; its naive twin, the
    winding number of every node, gives the same signs (the open mug, whose winding number is
    fractional near its rim)."""
    import igl

    mug = ObjectGeometry(load_object(pybullet_data_dir() / "objects" / "mug.obj"), resolution=TEST_RES, use_cache=False)
    lo, hi = mug.sdf.origin.numpy(), mug.sdf.origin.numpy() + mug.sdf.spacing * (TEST_RES - 1)
    pts = np.random.default_rng(0).uniform(lo, hi, (20_000, 3))
    mesh = mug.obj.mesh
    naive = igl.fast_winding_number(np.asarray(mesh.vertices, dtype=np.float64),
                                    np.asarray(mesh.faces, dtype=np.int64), pts) > 0.5
    assert 0.02 < naive.mean() < 0.5  # the test sees both signs
    assert np.array_equal(mug.signed_distance_without_grid(pts) < 0, naive)


def test_preprocessing_is_cached_on_disk(sphere_file, monkeypatch, tmp_path):
    monkeypatch.setenv("COTO_HOME", str(tmp_path / "home"))
    first = ObjectGeometry(load_object(sphere_file), resolution=TEST_RES)
    assert (first.cache_path / "sdf.npz").is_file()
    second = ObjectGeometry(load_object(sphere_file), resolution=TEST_RES)
    assert second.cache_path == first.cache_path
    torch.testing.assert_close(second.sdf.values, first.sdf.values)
    vhacd = first.convex_decomposition()
    assert vhacd.is_file() and len(trimesh.load(vhacd, force="mesh").faces) > 0


def test_an_unreadable_cache_file_is_built_again(sphere_file, monkeypatch, tmp_path):
    """A cache file cut short (a full disk, a copy interrupted) costs a rebuild and a warning,
    not the command: the SDF is built again, equal to the first, and the file replaced."""
    monkeypatch.setenv("COTO_HOME", str(tmp_path / "home"))
    first = ObjectGeometry(load_object(sphere_file), resolution=TEST_RES)
    cache = first.cache_path / "sdf.npz"
    cache.write_bytes(cache.read_bytes()[:100])
    with pytest.warns(UserWarning, match=r"sdf\.npz does not read back"):
        second = ObjectGeometry(load_object(sphere_file), resolution=TEST_RES)
        values = second.sdf.values
    torch.testing.assert_close(values, first.sdf.values)
    with np.load(cache) as d:  # replaced by a whole file
        assert np.array_equal(d["values"], first.sdf.values.numpy())


def test_object_sets():
    dev, held = object_set("dev"), object_set("heldout")
    assert len(dev) == 507 and len(held) == 500
    assert dev[-1].name == "random_499" and held[0].name == "random_500"
    assert not {r.path for r in dev} & {r.path for r in held}
    assert [r.name for r in object_set("primitives")] == ["box", "cylinder", "sphere", "capsule", "plate", "torus"]
    assert object_set("default")[0].load().extents.max() < 0.2
    assert len(resolve_objects("dev", limit=3)) == 3


# -- bad inputs: each a clear error naming the file and the problem ------------------------
def _bad(tmp_path, name, content: bytes | None = None, mesh=None):
    path = tmp_path / name
    if mesh is not None:
        mesh.export(path)
    elif content is not None:
        path.write_bytes(content)
    return path


BAD = {
    "missing": (lambda t: t / "nothere.obj", "file not found"),
    "unknown_format": (lambda t: _bad(t, "thing.xyz", b"1 2 3\n"), "unknown format '.xyz'"),
    "empty": (lambda t: _bad(t, "empty.obj", b"# nothing\n"), "empty"),
    "nan": (lambda t: _bad(t, "nan.obj", b"v 0 0 0\nv nan 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\nf 1 2 4\n"), "NaN or infinite"),
    "flat": (lambda t: _bad(t, "flat.obj", b"v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0.1 0.1 0\nf 1 2 3\nf 2 4 3\n"), "it is flat"),
    "too_big": (lambda t: _bad(t, "big.stl", mesh=trimesh.creation.box(extents=(1.6, 0.5, 0.5))), "try --scale"),
    "millimetres": (lambda t: _bad(t, "mm.stl", mesh=trimesh.creation.box(extents=(60, 50, 80))), "wrong units?"),
    "few_points": (lambda t: (np.save(t / "few.npy", np.random.default_rng(0).normal(size=(20, 3))), t / "few.npy")[1], "at least 100"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_object_input(tmp_path, case, capsys):
    make, fragment = BAD[case]
    path = make(tmp_path)
    with pytest.raises(CotoError) as exc:
        load_object(path)
    assert str(path) in str(exc.value) and fragment in str(exc.value)
    code, _, err = run_cli(capsys, "objects", "show", str(path))
    assert code == 1 and fragment in err


def test_rescale_to_target_size_instead_of_refusing(tmp_path):
    path = _bad(tmp_path, "mm.stl", mesh=trimesh.creation.box(extents=(60, 50, 80)))
    assert load_object(path, target_size_m=0.1).extents.max() == pytest.approx(0.1)
    assert load_object(path, scale=0.001).extents.max() == pytest.approx(0.08)


def test_huge_mesh_is_decimated_not_hung(tmp_path):
    m = trimesh.creation.icosphere(subdivisions=7, radius=0.05)  # 327,680 faces
    assert len(m.faces) > MAX_FACES
    m.export(tmp_path / "huge.stl")
    obj = load_object(tmp_path / "huge.stl")
    assert len(obj.mesh.faces) <= MAX_FACES * 1.01


def test_one_object_by_set_name_portable_path_or_file(tmp_path):
    duck = object_ref("dev:duck")
    assert duck.name == "duck" and duck.target_size_m == 0.1 and duck.path.is_file()
    mug = object_ref("pybullet_data:objects/mug.obj")
    assert mug.path == pybullet_data_dir() / "objects" / "mug.obj"
    assert resolve_objects("dev:mug") == [object_set("dev")[0]]  # the set's own entry, with its scale
    with pytest.raises(CotoError, match="file not found; give .*SET:NAME"):
        object_ref(str(tmp_path / "cup.obj"))
    with pytest.raises(CotoError, match="not a file"):
        object_ref(str(tmp_path))
    with pytest.raises(CotoError, match="no object 'cup' in set 'dev'"):
        object_ref("dev:cup")
    # the bench's and the dataset's --objects: the same forms, and what else they take
    with pytest.raises(CotoError, match=r"objects 'cup': not a set \(dev, .*a folder, a .txt list of paths, or .*SET:NAME"):
        resolve_objects("cup")
    with pytest.raises(CotoError, match="no object 'cup' in set 'dev'"):
        resolve_objects("dev:cup")


def test_objects_cli(capsys):
    code, out, _ = run_cli(capsys, "objects", "list", "--json")
    assert code == 0 and {r["set"]: r["objects"] for r in json.loads(out)}["heldout"] == 500
    code, out, _ = run_cli(capsys, "objects", "show", "primitives:sphere", "--json")
    info = json.loads(out)
    assert code == 0 and info["watertight"] and info["convexity"] > 0.9 and info["sdf_grid"] == [64, 64, 64]
    code, _, err = run_cli(capsys, "objects", "show", "dev:nope")
    assert code == 1 and "no object 'nope' in set 'dev'" in err


def test_physics_penetration_sees_what_the_convex_parts_fill(tmp_path):
    """Depth inside the convex decomposition PyBullet collides with: a cup's cavity is outside
    the mesh (SDF > 0) but may be inside the parts; a solid box is the same either way."""
    box = trimesh.creation.box(extents=[0.06, 0.04, 0.02])
    box.export(tmp_path / "box.obj")
    geo = ObjectGeometry(load_object(tmp_path / "box.obj"), resolution=TEST_RES, use_cache=False)
    pts = torch.tensor([[0.0, 0.0, 0.0], [0.025, 0.0, 0.0], [0.0, 0.0, 0.03], [0.05, 0.05, 0.05]])
    depth = geo.physics_penetration(pts)
    np.testing.assert_allclose(depth.numpy(), [0.01, 0.005, 0.0, 0.0], atol=1.5e-3)  # VHACD keeps a box a box
    grid = geo.physics_depth_grid.query(pts)
    np.testing.assert_allclose(grid.numpy(), depth.numpy(), atol=2e-3)  # the baked grid agrees
    x = pts[:2].clone().requires_grad_(True)
    geo.physics_penetration(x).sum().backward()
    assert x.grad[1, 0] < 0  # deeper towards the centre: the gradient points out


def test_flat_convex_parts_are_dropped():
    """VHACD can emit a flat sliver (all points in one plane): it has no facet planes to test."""
    import numpy as np

    from cotograsp_sdk.objects.geometry import _facet_planes

    flat = np.array([[0.0, 0, 0], [0, 1, 0], [0, 0, 1], [0, 1, 1], [0, 0.5, 0.2]])
    assert _facet_planes(flat) is None
    cube = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], dtype=float)
    assert _facet_planes(cube).shape[1] == 4


def test_a_mesh_of_closed_convex_pieces_collides_as_those_pieces(tmp_path):
    """As pybullet_data's random_urdfs and *_vhacd meshes: no VHACD, the pieces themselves."""
    from cotograsp_sdk.objects.geometry import _convex_pieces

    a = trimesh.creation.box(extents=[0.04, 0.02, 0.02])
    b = trimesh.creation.box(extents=[0.02, 0.02, 0.05])
    b.apply_translation([0.03, 0.0, 0.0])  # an L of two boxes that overlap: not convex as a whole
    path = tmp_path / "ell.obj"
    trimesh.util.concatenate([a, b]).export(path)
    geo = ObjectGeometry(load_object(path), resolution=TEST_RES, use_cache=False)
    assert geo.convexity < 0.95
    parts = trimesh.load(geo.convex_decomposition(), force="mesh", process=False).split(only_watertight=False)
    assert sorted(len(p.vertices) for p in parts) == [8, 8]
    volumes = sorted(round(float(p.convex_hull.volume) * 1e6, 3) for p in parts)
    assert volumes == sorted([16.0, 20.0])  # cm^3: the two boxes, exactly
    # Not convex pieces: VHACD decides (a torus is one piece, far from convex; an open box is not closed).
    assert _convex_pieces(trimesh.creation.torus(0.04, 0.01)) == []
    box = trimesh.creation.box(extents=[0.04, 0.04, 0.04])
    assert _convex_pieces(trimesh.Trimesh(box.vertices, box.faces[2:], process=False)) == []
