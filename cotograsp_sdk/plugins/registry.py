"""Where embodiments come from: entry-point plugins and the local store of YAML-onboarded hands.

The built-in Shadow and Allegro hands are plugins like any third-party one: the core
never names a hand.
"""

from __future__ import annotations

import os
import shutil
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path

import pluggy
import yaml

from cotograsp_sdk.embodiment.loading import Embodiment, load_embodiment
from cotograsp_sdk.errors import CotoError, PluginConflictError, UnknownNameError
from cotograsp_sdk.paths import local_hands_dir
from cotograsp_sdk.plugins import ENTRY_POINT_GROUP, PROJECT_NAME, hookspecs

#: Comma-separated entry-point names to skip (e.g. to test without a broken plugin).
DISABLE_ENV_VAR = "COTO_DISABLE_PLUGINS"
LOCAL_SOURCE = "local"
LOCAL_SPEC_NAME = "embodiment.yaml"


@dataclass(frozen=True)
class Registration:
    name: str
    spec_path: Path
    provider: str  # "package cotograsp-allegro 0.1.0", "local", ...


class EmbodimentRegistry:
    """Name -> YAML path, filled by plugins; specs are parsed on first use and cached."""

    def __init__(self) -> None:
        self._entries: dict[str, Registration] = {}
        self._loaded: dict[str, Embodiment] = {}
        self._current_provider = "unknown"

    # -- called by plugins ---------------------------------------------------------
    def add_yaml(self, path: str | os.PathLike, name: str | None = None) -> None:
        path = Path(path).resolve()
        if name is None:
            name = _peek_name(path)
        if name in self._entries:
            other = self._entries[name]
            raise PluginConflictError(
                f"embodiment {name!r} is provided twice: by {other.provider} ({other.spec_path}) "
                f"and by {self._current_provider} ({path}); uninstall or rename one of them"
            )
        self._entries[name] = Registration(name, path, self._current_provider)

    # -- used by the SDK -----------------------------------------------------------
    def names(self) -> list[str]:
        return sorted(self._entries)

    def registration(self, name: str) -> Registration:
        if name not in self._entries:
            valid = ", ".join(self.names()) or "none installed"
            raise UnknownNameError(f"unknown hand {name!r}; valid hands: {valid} (add one with `coto embodiment add FILE.yaml`)")
        return self._entries[name]

    def get(self, name: str) -> Embodiment:
        if name not in self._loaded:
            reg = self.registration(name)
            self._loaded[name] = load_embodiment(reg.spec_path, source=reg.provider)
        return self._loaded[name]


def _peek_name(path: Path) -> str:
    try:
        data = yaml.safe_load(path.read_text())
        return str(data["name"])
    except Exception as err:  # noqa: BLE001 - any failure here is a broken plugin file
        raise CotoError(f"cannot read the hand name from {path}: {err}") from err


def _build_registry() -> EmbodimentRegistry:
    pm = pluggy.PluginManager(PROJECT_NAME)
    pm.add_hookspecs(hookspecs)
    disabled = {n.strip() for n in os.environ.get(DISABLE_ENV_VAR, "").split(",") if n.strip()}
    providers: list[tuple[str, object]] = []
    for ep in sorted(metadata.entry_points(group=ENTRY_POINT_GROUP), key=lambda e: e.name):
        if ep.name in disabled:
            continue
        try:
            module = ep.load()
        except Exception as err:  # noqa: BLE001 - a broken plugin must not take the SDK down
            warnings.warn(f"cotograsp plugin {ep.name!r} ({ep.value}) failed to import and is skipped: {err!r}", stacklevel=2)
            continue
        dist = ep.dist
        provider = f"package {dist.name} {dist.version}" if dist else f"entry point {ep.name}"
        pm.register(module, name=ep.name)
        providers.append((provider, module))
    pm.check_pending()  # a misspelled hook name fails loudly

    registry = EmbodimentRegistry()
    for provider, module in providers:
        registry._current_provider = provider
        hook = getattr(module, "cotograsp_register_embodiments", None)
        if hook is None:
            continue
        try:
            hook(registry=registry)
        except PluginConflictError:
            raise
        except Exception as err:  # noqa: BLE001
            warnings.warn(f"cotograsp plugin {provider} failed while registering: {err!r}", stacklevel=2)
    registry._current_provider = LOCAL_SOURCE
    store = local_hands_dir()
    if store.is_dir():
        for spec in sorted(store.glob(f"*/{LOCAL_SPEC_NAME}")):
            registry.add_yaml(spec)
    return registry


_REGISTRY: EmbodimentRegistry | None = None


def get_registry(refresh: bool = False) -> EmbodimentRegistry:
    """The process-wide registry, built on first use (this is when plugins are imported)."""
    global _REGISTRY
    if _REGISTRY is None or refresh:
        _REGISTRY = _build_registry()
    return _REGISTRY


def get_embodiment(name: str) -> Embodiment:
    return get_registry().get(name)


def embodiment_of(name_or_path: str) -> Embodiment:
    """A hand's embodiment by registered name, or from a YAML path (not registered); without
    loading torch, so a command can check a hand and a topology name before it does."""
    if name_or_path.endswith((".yaml", ".yml")):
        return load_embodiment(name_or_path)
    return get_embodiment(name_or_path)


def install_local(emb: Embodiment, files: list[Path], finish: Callable[[Path], object] | None = None) -> Path:
    """Copy a validated hand's YAML and the files it needs into the local store.

    `files` are absolute paths inside the YAML's folder (URDF, meshes); their
    relative layout is kept so the YAML's relative paths still resolve. The copy is
    made in a temporary folder and renamed into place, so a failure registers nothing.
    `finish(folder)` may change the copy before it is renamed (mesh conversion).
    """
    target = local_hands_dir() / emb.name
    if target.exists():
        raise CotoError(f"a local hand named {emb.name!r} exists already ({target}); `coto embodiment remove {emb.name}` first")
    tmp = target.with_name(f".{emb.name}.partial")
    if tmp.exists():
        shutil.rmtree(tmp)
    tmp.mkdir(parents=True)
    try:
        shutil.copy2(emb.spec_path, tmp / LOCAL_SPEC_NAME)
        for f in files:
            rel = f.relative_to(emb.folder)
            (tmp / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(f, tmp / rel)
        if finish is not None:
            finish(tmp)
        os.replace(tmp, target)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return target / LOCAL_SPEC_NAME


def remove_local(name: str) -> Path:
    reg = get_registry()
    registration = reg.registration(name)
    if registration.provider != LOCAL_SOURCE:
        raise CotoError(f"hand {name!r} comes from {registration.provider}, not the local store; uninstall that package instead")
    folder = registration.spec_path.parent
    shutil.rmtree(folder)
    return folder
