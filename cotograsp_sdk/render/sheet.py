"""Pictures made of rendered views: a multi-view sheet with a title, notes and a zone legend
(PNG), and a turntable (animated GIF)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

from cotograsp_sdk.io import atomic_write  # noqa: E402
from cotograsp_sdk.render.colours import ZONE_RGB  # noqa: E402
from cotograsp_sdk.render.scene import Scene  # noqa: E402
from cotograsp_sdk.render.tiny import SHEET_VIEWS, View, render_views  # noqa: E402
from cotograsp_sdk.zones import ZONES  # noqa: E402

#: Pixels per rendered view (square): 480 shows a fingertip contact about 10 pixels wide.
VIEW_PIXELS = 480
#: Sheet layout (inches at 100 dpi): a view's side, the legend's width, a line of the title
#: and of the legend (7-point type).
VIEW_IN, LEGEND_WIDTH_IN, TITLE_LINE_IN, LEGEND_LINE_IN = 3.2, 2.6, 0.25, 0.16
#: Turntable: frames per turn and milliseconds per frame (36 frames: 10 degrees apart, 3.6 s a turn).
TURNTABLE_FRAMES, TURNTABLE_FRAME_MS = 36, 100


def save_sheet(path, scene: Scene, views=SHEET_VIEWS, pixels: int = VIEW_PIXELS) -> Path:
    """The scene from `views` side by side, its title and notes above, the legend of its zones
    at the right. Written atomically; returns the path."""
    images = render_views(scene, views, pixels, pixels)
    legend_w = LEGEND_WIDTH_IN if scene.legend_zones else 0.0
    title_h = TITLE_LINE_IN * (1 + len(scene.notes))
    height = max(VIEW_IN + title_h, LEGEND_LINE_IN * len(scene.legend_zones) + 2 * TITLE_LINE_IN)
    fig = plt.figure(figsize=(VIEW_IN * len(images) + legend_w, height))
    width = VIEW_IN * len(images) / (VIEW_IN * len(images) + legend_w)
    for k, im in enumerate(images):
        ax = fig.add_axes([k * width / len(images), 0.0, width / len(images), VIEW_IN / height])
        ax.imshow(im)
        ax.axis("off")
    if scene.legend_zones:
        handles = [Patch(color=ZONE_RGB[z], label=f"{z} {ZONES[z][0]}") for z in scene.legend_zones]
        fig.legend(handles=handles, loc="lower right", fontsize=7, frameon=False,
                   title="zones in contact" if scene.points is not None else "zones", title_fontsize=8)
    fig.suptitle("\n".join([scene.title, *scene.notes]), fontsize=9, y=0.99, va="top")
    return _save(fig, path)


def save_turntable(path, scene: Scene, frames: int = TURNTABLE_FRAMES, pixels: int = 320,
                   elevation_deg: float = 20.0) -> Path:
    """An animated GIF of the scene turning once about its `up` axis."""
    from PIL import Image

    views = [View(360.0 * k / frames, elevation_deg) for k in range(frames)]
    images = [Image.fromarray(im) for im in render_views(scene, views, pixels, pixels)]

    def write(tmp: str) -> None:
        images[0].save(tmp, format="GIF", save_all=True, append_images=images[1:], duration=TURNTABLE_FRAME_MS, loop=0)

    return atomic_write(path, write)


def _save(fig, path) -> Path:
    try:
        return atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=100, format="png", facecolor="white"))
    finally:
        plt.close(fig)
