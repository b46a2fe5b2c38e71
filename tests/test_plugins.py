"""The plugin system: entry points, conflicts, broken plugins, documented hooks."""

from __future__ import annotations

import inspect
import sys
import textwrap
from importlib import metadata

import pytest

from cotograsp_sdk.errors import PluginConflictError
from cotograsp_sdk.plugins import hookspecs, registry


def _fake_entry_points(extra):
    real = list(metadata.entry_points(group="cotograsp"))

    def entry_points(group):
        assert group == "cotograsp"
        return real + extra

    return entry_points


def test_builtin_hands_come_from_entry_points():
    names = {ep.name: ep.value for ep in metadata.entry_points(group="cotograsp")}
    assert names["allegro"] == "cotograsp_allegro" and names["shadow"] == "cotograsp_shadow"
    reg = registry.get_registry(refresh=True)
    assert reg.registration("allegro").provider.startswith("package cotograsp-allegro")


def test_broken_plugin_warns_and_others_keep_working(monkeypatch):
    broken = metadata.EntryPoint(name="broken", value="no_such_module_for_coto", group="cotograsp")
    monkeypatch.setattr(registry.metadata, "entry_points", _fake_entry_points([broken]))
    with pytest.warns(UserWarning, match="'broken'.*failed to import"):
        reg = registry.get_registry(refresh=True)
    assert {"allegro", "shadow"} <= set(reg.names())
    monkeypatch.undo()
    registry.get_registry(refresh=True)


def test_two_providers_of_one_name_is_an_error_naming_both(monkeypatch, tmp_path):
    spec = registry.get_registry(refresh=True).get("allegro").spec_path
    (tmp_path / "dup_allegro_plugin.py").write_text(textwrap.dedent(f"""
        from cotograsp_sdk.plugins import hookimpl
        @hookimpl
        def cotograsp_register_embodiments(registry):
            registry.add_yaml({str(spec)!r})
    """))
    monkeypatch.syspath_prepend(str(tmp_path))
    dup = metadata.EntryPoint(name="zz-dup", value="dup_allegro_plugin", group="cotograsp")
    monkeypatch.setattr(registry.metadata, "entry_points", _fake_entry_points([dup]))
    with pytest.raises(PluginConflictError, match=r"'allegro' is provided twice: by package cotograsp-allegro .* and by entry point zz-dup"):
        registry.get_registry(refresh=True)
    monkeypatch.undo()
    sys.modules.pop("dup_allegro_plugin", None)
    registry.get_registry(refresh=True)


def test_disable_env_var_skips_a_plugin(monkeypatch):
    monkeypatch.setenv(registry.DISABLE_ENV_VAR, "shadow")
    assert "shadow" not in registry.get_registry(refresh=True).names()
    monkeypatch.delenv(registry.DISABLE_ENV_VAR)
    registry.get_registry(refresh=True)


def test_every_hook_is_documented():
    hooks = [f for name, f in inspect.getmembers(hookspecs, inspect.isfunction) if name.startswith("cotograsp_")]
    assert hooks
    for hook in hooks:
        doc = inspect.getdoc(hook) or ""
        assert "Called" in doc and "Args:" in doc and "Returns:" in doc, hook.__name__


def test_default_energy_weights_are_the_ones_the_shipped_hands_use():
    """A YAML-onboarded hand that sets no energy_weights gets the measured-better weights."""
    from cotograsp_sdk.embodiment.schema import EnergyWeights

    for name in ("allegro", "shadow"):
        assert registry.get_registry().get(name).spec.energy_weights == EnergyWeights(), name
