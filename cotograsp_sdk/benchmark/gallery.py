"""The bench report's gallery: per hand and topology, the first held and the first failed grasp
under the report's first protocol, as a shaded sheet (gallery/HAND_TOPOLOGY_OUTCOME.png) and a
one-grasp file beside it that `coto view` opens.

The pictures are drawn in child processes, each replaced after PICTURES_PER_CHILD pictures:
PyBullet never frees the mesh visual shapes a DIRECT client made, even after disconnect or
resetSimulation (bullet3 issue 2898), about 60 MB per grasp sheet. Drawn in the bench's own
process, the 164 pictures of a dev run held 17 GB of this machine's 24 GB."""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from cotograsp_sdk.parallel import SPAWN
from cotograsp_sdk.record import GraspRecord

#: Pictures one child draws before a fresh one replaces it: 8 x ~60 MB of leaked visual shapes
#: keeps a child under about 1 GB with its imports.
PICTURES_PER_CHILD = 8


@dataclass(frozen=True)
class GalleryPicture:
    """One gallery entry: where it goes, what it shows."""

    stem: Path  # gallery/HAND_TOPOLOGY_OUTCOME, without suffix
    hand: str
    object_path: str  # as the unit stores it (portable)
    scale: float | None
    target_size_m: float | None
    record: GraspRecord
    title: str


def gallery_pictures(out: Path, cells, unit_of: dict, proto: str) -> list[GalleryPicture]:
    """The pictures a report shows that are not drawn yet (resume keeps the drawn ones).
    cells: metrics cells; unit_of: (hand, object, topology) -> the unit dict of the result."""
    chosen: dict[tuple[str, str, str], tuple] = {}
    for c in cells:
        for g in c.grasps:
            chosen.setdefault((c.hand, c.topology, "held" if g.held(proto) else "failed"), (c, g))
    pictures = []
    for (hand_name, topology, outcome), (c, g) in sorted(chosen.items()):
        stem = out / "gallery" / f"{hand_name}_{topology}_{outcome}"
        if stem.with_suffix(".png").is_file():
            continue
        u = unit_of[(c.hand, c.object, c.topology)]
        pictures.append(GalleryPicture(stem, c.hand, u["object_path"], u["scale"], u["target_size_m"], g,
                                       f"{outcome} ({proto}): {c.hand} {c.topology} on {c.object}"))
    return pictures


def write_gallery(pictures: list[GalleryPicture], workers: int | None = None) -> None:
    """Draw `pictures` (each a grasp file and a sheet) in child processes."""
    if not pictures:
        return
    workers = max(1, min(workers or os.cpu_count() or 1, len(pictures)))
    # multiprocessing's Pool, not concurrent.futures: Python 3.11's ProcessPoolExecutor with
    # max_tasks_per_child hung here once its first child was replaced (no child left, no error).
    with SPAWN.Pool(workers, maxtasksperchild=PICTURES_PER_CHILD) as pool:
        for _ in pool.imap_unordered(draw_picture, pictures):
            pass


_HANDS: dict = {}  # per child process: hand name -> loaded hand


def draw_picture(picture: GalleryPicture) -> Path:
    """Write one entry's grasp file and sheet; returns the sheet's path."""
    from cotograsp_sdk.grasp_file import write_grasp_file
    from cotograsp_sdk.hand import load_hand
    from cotograsp_sdk.objects.loading import load_object
    from cotograsp_sdk.objects.sets import local_path, portable_path
    from cotograsp_sdk.record import GraspedObject, GraspFile
    from cotograsp_sdk.render.pictures import save_grasp_picture

    if picture.hand not in _HANDS:
        _HANDS[picture.hand] = load_hand(picture.hand)
    hand = _HANDS[picture.hand]
    obj = load_object(local_path(picture.object_path), scale=picture.scale, target_size_m=picture.target_size_m)
    write_grasp_file(picture.stem.with_suffix(".json"), GraspFile(
        hand=hand.name, object=GraspedObject(path=portable_path(obj.path), scale=obj.scale), grasps=[picture.record]))
    return save_grasp_picture(picture.stem.with_suffix(".png"), hand, obj, picture.record, title=picture.title)
