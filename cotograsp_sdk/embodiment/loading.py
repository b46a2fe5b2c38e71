"""Read an embodiment YAML into an `Embodiment`, with errors as `file:line  key.path  message`."""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import pydantic
import yaml

from cotograsp_sdk.embodiment.schema import SCHEMA_VERSION, EmbodimentSpec
from cotograsp_sdk.errors import SpecError

#: The physics URDF `coto embodiment add` writes next to a hand's URDF (embodiment/pybullet_meshes.py):
#: `hand.urdf` -> `hand.pybullet.urdf`.
PHYSICS_URDF_SUFFIX = ".pybullet.urdf"
#: Spec fields left out of spec_hash (see Embodiment.spec_hash).
SYNTHESIS_ONLY_FIELDS = {"version", "description", "checkpoint", "energy_weights", "pose_sampling", "squeeze"}

KeyPath = tuple[Any, ...]

#: Largest spec or template file read (bytes): the shipped hand YAMLs are about 10 kB; a
#: bigger file is not a hand description.
MAX_SPEC_BYTES = 1_000_000
#: Most values (mappings, lists and scalars, aliases counted each time they are used) a spec
#: may expand to: the shipped ones have about 2,000; nested anchors ("billion laughs") grow
#: exponentially and are cut off here, before they are built.
MAX_SPEC_VALUES = 100_000


def load_yaml_with_lines(path: Path) -> tuple[Any, dict[KeyPath, int]]:
    """Parse YAML; also return the 1-based line of every key path (('zones', 3, 'id') -> 57).

    Only plain YAML values are built (SafeLoader tags); size and alias expansion are bounded
    (MAX_SPEC_BYTES, MAX_SPEC_VALUES)."""
    try:
        size = path.stat().st_size
        if size > MAX_SPEC_BYTES:
            raise SpecError(str(path), [(None, "", f"{size} bytes is too large for a spec (at most {MAX_SPEC_BYTES})")])
        text = path.read_text()
    except FileNotFoundError:
        raise SpecError(str(path), [(None, "", "file not found")]) from None
    except (OSError, UnicodeDecodeError) as err:
        raise SpecError(str(path), [(None, "", f"cannot read: {err}")]) from None
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        line = mark.line + 1 if mark else None
        problem = getattr(err, "problem", None) or str(err)
        raise SpecError(str(path), [(line, "", f"malformed YAML: {problem}")]) from None
    lines: dict[KeyPath, int] = {}
    built = 0

    def build(node: yaml.Node, key: KeyPath) -> Any:
        nonlocal built
        built += 1
        if built > MAX_SPEC_VALUES:
            raise SpecError(str(path), [(node.start_mark.line + 1, ".".join(map(str, key)),
                                         f"the file expands to more than {MAX_SPEC_VALUES} values (nested aliases?); "
                                         "write the values out")])
        lines.setdefault(key, node.start_mark.line + 1)
        if isinstance(node, yaml.MappingNode):
            out = {}
            for k_node, v_node in node.value:
                k = k_node.value
                lines[key + (k,)] = k_node.start_mark.line + 1
                if k in out:
                    raise SpecError(str(path), [(k_node.start_mark.line + 1, ".".join(map(str, key + (k,))), "key given twice")])
                out[k] = build(v_node, key + (k,))
            return out
        if isinstance(node, yaml.SequenceNode):
            return [build(v, key + (i,)) for i, v in enumerate(node.value)]
        try:
            return _scalar(node)
        except (yaml.YAMLError, ValueError) as err:  # an unknown tag, an integer too long to convert
            problem = getattr(err, "problem", None) or str(err)
            raise SpecError(str(path), [(node.start_mark.line + 1, ".".join(map(str, key)),
                                         f"cannot read this value: {problem.split(';')[0]} "
                                         "(plain numbers, strings, lists and mappings only)")]) from None

    try:
        return (build(root, ()) if root is not None else None), lines
    except RecursionError:
        raise SpecError(str(path), [(None, "", "nested too deeply to be a spec")]) from None


def _scalar(node: yaml.ScalarNode) -> Any:
    loader = yaml.SafeLoader("")
    try:
        return loader.construct_object(node, deep=True)
    finally:
        loader.dispose()


def _line_for(lines: dict[KeyPath, int], loc: KeyPath) -> int | None:
    for n in range(len(loc), -1, -1):
        if loc[:n] in lines:
            return lines[loc[:n]]
    return None


def parse_model(path: Path, model: type[pydantic.BaseModel], schema_version: int):
    """Validate the YAML at `path` against a pydantic `model` with a `schema_version` field.

    Returns (validated model, line of every key path)."""
    data, lines = load_yaml_with_lines(path)
    if not isinstance(data, dict):
        raise SpecError(str(path), [(1, "", "expected a mapping of keys at the top level")])
    version = data.get("schema_version")
    if version != schema_version:
        raise SpecError(
            str(path),
            [(lines.get(("schema_version",), 1), "schema_version", f"got {version!r}; this SDK reads schema_version: {schema_version}")],
        )
    try:
        return model.model_validate(data), lines
    except pydantic.ValidationError as err:
        problems = []
        for e in err.errors():
            loc = tuple(e["loc"])
            msg = e["msg"].removeprefix("Value error, ")
            if e["type"] == "extra_forbidden":
                allowed = _allowed_keys(model, loc[:-1])
                msg = f"unknown key; allowed here: {', '.join(allowed)}" if allowed else "unknown key"
            elif e["type"] == "missing":
                msg = "required field is missing"
            elif "input" in e and e["type"] != "value_error":
                msg = f"{msg} (got {e['input']!r})"
            problems.append((_line_for(lines, loc), ".".join(map(str, loc)), msg))
        raise SpecError(str(path), problems) from None


def parse_spec(path: Path) -> tuple[EmbodimentSpec, dict[KeyPath, int]]:
    """Validate an embodiment YAML against the schema (no URDF checks yet); also its key lines."""
    return parse_model(path, EmbodimentSpec, SCHEMA_VERSION)


def _allowed_keys(root: type[pydantic.BaseModel], loc: KeyPath) -> list[str]:
    """Field names of the model that sits at `loc` under `root` (for 'unknown key' hints)."""
    model: Any = root
    for part in loc:
        if isinstance(part, int):
            continue
        field_info = getattr(model, "model_fields", {}).get(part)
        if field_info is None:
            return []
        model = _model_of(field_info.annotation)
        if model is None:
            return []
    return list(getattr(model, "model_fields", {}))


def _model_of(annotation: Any) -> Any:
    if isinstance(annotation, type) and issubclass(annotation, pydantic.BaseModel):
        return annotation
    for arg in getattr(annotation, "__args__", ()) or ():
        found = _model_of(arg)
        if found is not None:
            return found
    return None


@dataclass(frozen=True)
class Embodiment:
    """A validated spec plus where it came from."""

    spec: EmbodimentSpec
    spec_path: Path
    source: str = field(default="file")  # "package <dist> <version>" or "local"
    lines: dict = field(default_factory=dict, compare=False, repr=False)

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def folder(self) -> Path:
        return self.spec_path.parent

    @property
    def urdf_path(self) -> Path:
        return (self.folder / self.spec.urdf).resolve()

    @property
    def physics_urdf_path(self) -> Path:
        """The URDF the physics check loads: the physics URDF where `add` wrote one, else the URDF."""
        derived = self.urdf_path.with_name(self.urdf_path.stem + PHYSICS_URDF_SUFFIX)
        return derived if derived.is_file() else self.urdf_path

    @property
    def checkpoint_path(self) -> Path | None:
        return (self.folder / self.spec.checkpoint).resolve() if self.spec.checkpoint else None

    def line_of(self, *key: Any) -> int | None:
        return _line_for(self.lines, tuple(key))

    @cached_property
    def spec_hash(self) -> str:
        """sha256 of the spec content and the URDF bytes: keys caches and checkpoints.

        Version, description and checkpoint path are excluded so that releasing or
        re-describing a hand does not invalidate its workspace or weights; so are the
        settings only grasp synthesis reads (energy weights, pose sampling, squeeze), which
        neither the workspace nor the network depends on.
        """
        content = self.spec.model_dump(exclude=SYNTHESIS_ONLY_FIELDS)
        h = hashlib.sha256(json.dumps(content, sort_keys=True).encode())
        h.update(self.urdf_path.read_bytes())
        return h.hexdigest()[:16]


def load_embodiment(path: str | Path, source: str = "file") -> Embodiment:
    """Parse and schema-check one YAML; also check that its URDF path is inside its folder and exists."""
    path = Path(path).resolve()
    spec, lines = parse_spec(path)
    emb = Embodiment(spec=spec, spec_path=path, source=source, lines=lines)
    urdf = emb.urdf_path
    if not urdf.is_relative_to(emb.folder):
        raise SpecError(
            str(path),
            [(emb.line_of("urdf"), "urdf", f"{spec.urdf!r} leaves the YAML's folder {emb.folder}; put the URDF inside it")],
        )
    if not urdf.is_file():
        raise SpecError(str(path), [(emb.line_of("urdf"), "urdf", f"URDF file not found: {urdf}")])
    ckpt = emb.checkpoint_path
    if ckpt is not None and not ckpt.is_relative_to(emb.folder):
        raise SpecError(str(path), [(emb.line_of("checkpoint"), "checkpoint",
                                     f"{spec.checkpoint!r} leaves the YAML's folder {emb.folder}; put the checkpoint inside it")])
    return emb
