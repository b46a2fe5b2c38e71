"""Picture styles (light to import: the CLI's parsers read them)."""

from __future__ import annotations

from cotograsp_sdk.errors import CotoError

#: shaded: the hand's and the object's meshes (render/); points: the handprint's points (viz.py).
STYLES = ("shaded", "points")


def check_style(style: str) -> None:
    if style not in STYLES:
        raise CotoError(f"picture style {style!r}: use one of {', '.join(STYLES)}")
