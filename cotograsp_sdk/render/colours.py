"""One colour per canonical zone (zones.py), a hue family per part, so a picture tells which
finger touches: palm purple, index blue, middle green, ring orange, little pink, thumb red.
Within a part, shades from proximal (lighter) to distal (darker)."""

from __future__ import annotations

import numpy as np
from matplotlib import colormaps

from cotograsp_sdk.zones import ZONES

#: Part -> matplotlib sequential colormap.
PART_COLOURMAPS = {"palm": "Purples", "index": "Blues", "middle": "Greens", "ring": "Oranges",
                   "little": "RdPu", "thumb": "Reds"}
#: Shade range within a colormap: below 0.4 the shades are too pale to see on white.
SHADES = (0.45, 0.9)
#: Neutral colours (RGBA, 0..1): the hand's links and the object.
HAND_RGBA = (0.78, 0.80, 0.84, 1.0)
OBJECT_RGBA = (0.93, 0.76, 0.42, 1.0)


def _palette() -> dict[int, tuple[float, float, float]]:
    by_part: dict[str, list[int]] = {}
    for zone_id, (_, part) in ZONES.items():
        by_part.setdefault(part, []).append(zone_id)
    palette = {}
    for part, ids in by_part.items():
        cmap = colormaps[PART_COLOURMAPS[part]]
        for zone_id, shade in zip(ids, np.linspace(*SHADES, len(ids))):
            palette[zone_id] = tuple(float(c) for c in cmap(shade)[:3])
    return palette


#: zone id -> (r, g, b) in 0..1
ZONE_RGB: dict[int, tuple[float, float, float]] = _palette()


def zone_rgb(zone: np.ndarray) -> np.ndarray:
    """(N,) zone ids -> (N, 3) RGB in 0..1."""
    return np.array([ZONE_RGB[int(z)] for z in np.asarray(zone).reshape(-1)]).reshape(-1, 3)
