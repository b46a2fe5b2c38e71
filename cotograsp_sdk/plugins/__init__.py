"""Embodiment plugins. A plugin is a module with `@hookimpl` functions, found through
the `cotograsp` entry-point group (see hookspecs.py for the hooks)."""

import pluggy

PROJECT_NAME = "cotograsp"
ENTRY_POINT_GROUP = "cotograsp"

hookspec = pluggy.HookspecMarker(PROJECT_NAME)
hookimpl = pluggy.HookimplMarker(PROJECT_NAME)
