"""Named object sets (evaluation.md): `dev`, `heldout`, `primitives`, and the bundled `default`.

dev and heldout come from the pybullet wheel's pybullet_data; the held-out objects are for
final reported numbers only. Primitives are generated with trimesh into the cache.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from cotograsp_sdk.errors import CotoError, UnknownNameError
from cotograsp_sdk.io import atomic_write
from cotograsp_sdk.paths import cache_dir

#: Dev meshes that come in arbitrary units: rescaled so their largest extent is this (metres).
DEV_RESCALED_SIZE_M = 0.10
#: The bundled default object (pybullet_data's mug, about 12 cm; already in metres).
DEFAULT_OBJECT = "objects/mug.obj"


@dataclass(frozen=True)
class ObjectRef:
    name: str
    path: Path
    scale: float | None = None  # None: the file's own (URDF) scale
    target_size_m: float | None = None

    def load(self):
        from cotograsp_sdk.objects.loading import load_object

        return load_object(self.path, scale=self.scale, target_size_m=self.target_size_m)


def pybullet_data_dir() -> Path:
    import pybullet_data

    return Path(pybullet_data.getDataPath())


def _random_urdfs(lo: int, hi: int) -> list[ObjectRef]:
    root = pybullet_data_dir() / "random_urdfs"
    return [ObjectRef(f"random_{i:03d}", root / f"{i:03d}" / f"{i:03d}.urdf") for i in range(lo, hi)]


def _primitives() -> list[ObjectRef]:
    import trimesh  # here: naming an object (object_ref) should not wait for it

    folder = cache_dir() / "primitives"
    shapes = {
        "box": lambda: trimesh.creation.box(extents=(0.06, 0.05, 0.08)),
        "cylinder": lambda: trimesh.creation.cylinder(radius=0.03, height=0.10, sections=48),
        "sphere": lambda: trimesh.creation.icosphere(subdivisions=4, radius=0.035),
        "capsule": lambda: trimesh.creation.capsule(height=0.08, radius=0.02),
        "plate": lambda: trimesh.creation.box(extents=(0.12, 0.09, 0.006)),
        "torus": lambda: trimesh.creation.torus(major_radius=0.035, minor_radius=0.012),
    }
    refs = []
    for name, make in shapes.items():
        path = folder / f"{name}.obj"
        if not path.is_file():
            mesh = make()
            atomic_write(path, lambda tmp, m=mesh: m.export(tmp, file_type="obj"))
        refs.append(ObjectRef(name, path, scale=1.0))
    return refs


def _dev() -> list[ObjectRef]:
    d = pybullet_data_dir()
    named = [ObjectRef("mug", d / "objects" / "mug.obj", scale=1.0)]
    named += [ObjectRef(f"toy_{n}", d / "toys" / f"{n}.obj", scale=1.0) for n in ("cube", "cylinder", "prism")]
    named += [ObjectRef(n, d / f, target_size_m=DEV_RESCALED_SIZE_M)
              for n, f in (("duck", "duck_vhacd.obj"), ("teddy", "teddy2_VHACD_CHs.obj"), ("bunny", "bunny.obj"))]
    return named + _random_urdfs(0, 500)


SETS = {
    "dev": ("random_urdfs 000-499 + mug, toys, duck, teddy, bunny (development and tuning)", _dev),
    "heldout": ("random_urdfs 500-999 (final numbers only; never tune on it)", lambda: _random_urdfs(500, 1000)),
    "primitives": ("box, cylinder, sphere, capsule, thin plate, torus (made with trimesh)", _primitives),
    "default": ("the bundled demo object: pybullet_data's mug", lambda: [ObjectRef("mug", pybullet_data_dir() / DEFAULT_OBJECT, scale=1.0)]),
}


def object_set(name: str) -> list[ObjectRef]:
    if name not in SETS:
        raise UnknownNameError(f"unknown object set {name!r}; valid sets: {', '.join(SETS)}")
    return SETS[name][1]()


#: How to name one object, for messages that say what would be valid.
OBJECT_FORMS = ("a mesh, object URDF or point-cloud file, SET:NAME for an object of a named set (e.g. dev:duck; "
                "`coto objects list SET`), or pybullet_data:PATH inside the pybullet wheel's data")


def object_ref(spec: str) -> ObjectRef:
    """One object named as OBJECT_FORMS says: SET:NAME (with the set's scale), a portable
    pybullet_data:/coto_cache: path, or a file. Only the name is checked (the set's member or
    the file's existence), so a command fails on a bad name before loading anything heavy."""
    set_name, sep, name = spec.partition(":")
    if sep and set_name in SETS:
        ref = next((r for r in object_set(set_name) if r.name == name), None)
        if ref is None:
            raise UnknownNameError(f"object {spec!r}: no object {name!r} in set {set_name!r}; "
                                   f"see `coto objects list {set_name}`")
        return ref
    path = local_path(spec)
    if not path.is_file():
        raise CotoError(f"object {spec!r}: {'not a file' if path.exists() else 'file not found'}; give {OBJECT_FORMS}")
    return ObjectRef(path.stem, path)


def resolve_objects(spec: str, limit: int | None = None) -> list[ObjectRef]:
    """A set name, a folder of meshes, a text file of paths (one per line), or one object
    (object_ref)."""
    p = local_path(spec)
    if spec in SETS:
        refs = object_set(spec)
    elif p.is_dir():
        refs = [ObjectRef(f.stem, f) for f in sorted(p.iterdir()) if f.suffix.lower() in
                {".obj", ".stl", ".ply", ".off", ".glb", ".gltf", ".urdf", ".npy", ".npz"}]
    elif p.suffix == ".txt" and p.is_file():
        lines = [ln.strip() for ln in p.read_text().splitlines() if ln.strip() and not ln.startswith("#")]
        refs = [ObjectRef(Path(ln).stem, (p.parent / ln).resolve()) for ln in lines]
    elif p.is_file() or spec.partition(":")[0] in SETS:  # one file, or SET:NAME
        refs = [object_ref(spec)]
    else:
        raise CotoError(f"objects {spec!r}: not a set ({', '.join(SETS)}), a folder, a .txt list of paths, "
                        f"or {OBJECT_FORMS}")
    if limit is not None and limit < 1:
        raise CotoError(f"limit must be at least 1, got {limit}")
    return refs[:limit] if limit else refs


#: Prefixes of portable object paths: results written on one machine name the SDK's own
#: objects this way, not by the absolute path of that machine's pybullet wheel or cache.
PORTABLE_ROOTS = {"pybullet_data:": pybullet_data_dir, "coto_cache:": cache_dir}


def portable_path(path: str | Path) -> str:
    """`pybullet_data:objects/mug.obj` for the SDK's own objects; any other path as given."""
    p = Path(path)
    for prefix, root in PORTABLE_ROOTS.items():
        try:
            return prefix + p.resolve().relative_to(root().resolve()).as_posix()
        except ValueError:
            continue
    return str(path)


def local_path(text: str) -> Path:
    """The file a portable path names on this machine."""
    for prefix, root in PORTABLE_ROOTS.items():
        if text.startswith(prefix):
            return root() / text[len(prefix):]
    return Path(text)
