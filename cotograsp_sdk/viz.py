"""Pictures (matplotlib, headless): handprints coloured by zone, workspaces."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from cotograsp_sdk.io import atomic_write  # noqa: E402

ZONE_CMAP = "tab20"


def zone_colours(zone: np.ndarray) -> np.ndarray:
    cmap = plt.get_cmap(ZONE_CMAP)
    return cmap((np.asarray(zone) - 1) % 20 / 19.0)


def _equal_axes(ax, pts: np.ndarray) -> None:
    c = (pts.max(0) + pts.min(0)) / 2
    r = (pts.max(0) - pts.min(0)).max() / 2
    ax.set_xlim(c[0] - r, c[0] + r)
    ax.set_ylim(c[1] - r, c[1] + r)
    ax.set_zlim(c[2] - r, c[2] + r)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")


def save_figure(fig, path) -> None:
    atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=110, format="png"))
    plt.close(fig)


def render_handprint(path, title: str, points: np.ndarray, zone: np.ndarray, workspace: np.ndarray | None = None,
                     highlight: set[int] | None = None, views=((20, -60), (20, 30), (80, -90))) -> None:
    """Handprint points (N, 3) coloured by zone id from a few viewpoints; zones outside
    `highlight` are drawn grey. Optionally the workspace (M, 3) in a last panel."""
    panels = len(views) + (workspace is not None)
    fig = plt.figure(figsize=(4.2 * panels, 4.6))
    colours = zone_colours(zone)
    if highlight is not None:
        grey = np.array([0.8, 0.8, 0.8, 0.35])
        colours[~np.isin(zone, sorted(highlight))] = grey
    for k, (elev, azim) in enumerate(views):
        ax = fig.add_subplot(1, panels, k + 1, projection="3d")
        ax.scatter(points[:, 0], points[:, 1], points[:, 2], c=colours, s=3, depthshade=False)
        ax.view_init(elev=elev, azim=azim)
        _equal_axes(ax, points)
        ax.set_title(f"view elev {elev} azim {azim}", fontsize=8)
        if k == 0:
            for z in np.unique(zone):
                if highlight is None or z in highlight:
                    c = points[zone == z].mean(0)
                    ax.text(c[0], c[1], c[2], str(int(z)), fontsize=7)
    if workspace is not None:
        ax = fig.add_subplot(1, panels, panels, projection="3d")
        order = np.linspace(0, 1, len(workspace))
        ax.scatter(workspace[:, 0], workspace[:, 1], workspace[:, 2], c=order, cmap="viridis", s=1)
        _equal_axes(ax, workspace)
        ax.set_title(f"workspace, {len(workspace)} points (colour = Hilbert index)", fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    save_figure(fig, path)


def render_grasp(path, title: str, hand_points: np.ndarray, zone: np.ndarray, object_points: np.ndarray,
                 contacts: np.ndarray | None = None, views=((20, -60), (20, 30), (80, -90))) -> None:
    """Hand handprint (N, 3) coloured by zone, the object's surface samples (M, 3) in grey and
    optional predicted contact points (K, 3) in black, all in the palm frame."""
    fig = plt.figure(figsize=(4.2 * len(views), 4.6))
    colours = zone_colours(zone)
    both = np.concatenate([hand_points, object_points])
    for k, (elev, azim) in enumerate(views):
        ax = fig.add_subplot(1, len(views), k + 1, projection="3d")
        ax.scatter(object_points[:, 0], object_points[:, 1], object_points[:, 2], c="0.55", s=1, alpha=0.25, depthshade=False)
        ax.scatter(hand_points[:, 0], hand_points[:, 1], hand_points[:, 2], c=colours, s=3, depthshade=False)
        if contacts is not None and len(contacts):
            ax.scatter(contacts[:, 0], contacts[:, 1], contacts[:, 2], c="k", s=6, marker="x")
        ax.view_init(elev=elev, azim=azim)
        _equal_axes(ax, both)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    save_figure(fig, path)


#: Object surface samples drawn in a grasp picture.
RENDER_OBJECT_POINTS = 3000


def render_record(path, title: str, hand, obj, record) -> None:
    """A grasp record (record.py) of `obj`: the hand's handprint at its joints and the object's
    surface, both in the palm frame."""
    H = hand.handprint_at(record.q(hand))[0].numpy()
    pts, _ = obj.surface_samples(RENDER_OBJECT_POINTS)
    T = record.T_palm_objectcentred(obj)
    render_grasp(path, title, H, hand.handprint.zone.numpy(), pts @ T[:3, :3].T + T[:3, 3])
