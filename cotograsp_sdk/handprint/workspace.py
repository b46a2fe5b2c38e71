"""The canonical workspace W (method.md section 3): N_W basis points in the palm frame.

Superimpose the handprints of many random self-collision-free configurations, thin
them on a voxel grid (FPS over ~20 M points would take hours), farthest-point-sample
to N_W and order the result along a Hilbert curve so that token index follows space.
Cached on disk, keyed by the embodiment's spec hash and the build parameters.
"""

from __future__ import annotations

from collections.abc import Callable

import hashlib
import json
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import torch
from torch import Tensor

from cotograsp_sdk.errors import CotoError
from cotograsp_sdk.handprint.handprint import Handprint
from cotograsp_sdk.io import cached_arrays
from cotograsp_sdk.kinematics.hand_model import HandModel
from cotograsp_sdk.kinematics.surface import SelfCollision
from cotograsp_sdk.ops.hilbert import hilbert_order
from cotograsp_sdk.ops.sampling import farthest_point_sampling, voxel_downsample
from cotograsp_sdk.paths import cache_dir

#: Random configurations tried per collision-free one before giving up (a hand whose
#: random poses collide this often has wrong geometry or missing ignore_pairs).
MAX_TRIES_PER_CONFIG = 20
#: Handprints computed per FK batch while building (memory ~ 1024 x N_H x 6 floats).
BUILD_BATCH = 1024


@dataclass(frozen=True)
class WorkspaceParams:
    num_points: int = 8192  # N_W
    num_configs: int = 10_000
    voxel_m: float = 0.002  # pre-thinning grid, well below the ~5 mm spacing of N_W = 8192
    seed: int = 0


@dataclass
class Workspace:
    points: Tensor  # (N_W, 3) metres, palm frame, Hilbert-ordered
    params: WorkspaceParams
    cache_path: Path | None = None
    build_seconds: float | None = None
    collision_free_fraction: float | None = None


def sample_collision_free(hand: HandModel, collision: SelfCollision, n: int, generator: torch.Generator) -> tuple[Tensor, float]:
    """(n, D) random configurations without self-collision, and the accepted fraction."""
    kept, tried = [], 0
    while sum(len(k) for k in kept) < n:
        if tried > n * MAX_TRIES_PER_CONFIG:
            raise CotoError(
                f"{hand.spec.name}: only {sum(len(k) for k in kept)} of {tried} random configurations are free of "
                "self-collision; check the collision geometry or add self_collision.ignore_pairs"
            )
        q = hand.random_q(BUILD_BATCH, generator)
        tried += len(q)
        kept.append(q[~collision.collides(q)])
    q = torch.cat(kept)[:n]
    return q, n / tried if tried else 1.0


def workspace_cache_path(hand: HandModel, handprint: Handprint, params: WorkspaceParams) -> Path:
    key = json.dumps({"spec": hand.embodiment.spec_hash, "n_h": handprint.num_points, **asdict(params)}, sort_keys=True)
    digest = hashlib.sha256(key.encode()).hexdigest()[:16]
    return cache_dir() / "workspaces" / f"{hand.spec.name}-{digest}.npz"


def build_workspace(hand: HandModel, handprint: Handprint, collision: SelfCollision, params: WorkspaceParams = WorkspaceParams(),
                    progress: Callable[[int, int], None] | None = None) -> Workspace:
    """The workspace of `hand` (see Workspace). `progress(done, total)` is told after the
    configurations are sampled and after each batch of them is placed."""
    t0 = time.perf_counter()
    gen = torch.Generator().manual_seed(params.seed)
    q, accepted = sample_collision_free(hand, collision, params.num_configs, gen)
    chunks = torch.split(q, BUILD_BATCH)
    if progress is not None:
        progress(1, len(chunks) + 1)
    thinned = []
    with torch.no_grad():
        for k, chunk in enumerate(chunks):
            pts = handprint.at(hand, chunk, normals=False).reshape(-1, 3)
            thinned.append(voxel_downsample(pts, params.voxel_m))
            if progress is not None:
                progress(k + 2, len(chunks) + 1)
    cloud = voxel_downsample(torch.cat(thinned), params.voxel_m)
    if len(cloud) < params.num_points:
        raise CotoError(f"{hand.spec.name}: the workspace has only {len(cloud)} distinct points; ask for fewer than {params.num_points}")
    picked = cloud[farthest_point_sampling(cloud, params.num_points)]
    order = hilbert_order(picked.numpy())
    return Workspace(points=picked[order].contiguous(), params=params,
                     build_seconds=time.perf_counter() - t0, collision_free_fraction=accepted)


def load_or_build_workspace(hand: HandModel, handprint: Handprint, collision: SelfCollision, params: WorkspaceParams = WorkspaceParams(),
                            progress: Callable[[int, int], None] | None = None) -> Workspace:
    """The cached workspace when present, otherwise build it (telling `progress`, see
    build_workspace) and cache it atomically."""
    def build() -> dict[str, np.ndarray]:
        ws = build_workspace(hand, handprint, collision, params, progress)
        return {"points": ws.points.numpy(), "build_seconds": np.asarray(ws.build_seconds),
                "collision_free_fraction": np.asarray(ws.collision_free_fraction)}

    path = workspace_cache_path(hand, handprint, params)
    d = cached_arrays(path, build)
    return Workspace(points=torch.from_numpy(d["points"]), params=params, cache_path=path,
                     build_seconds=float(d["build_seconds"]), collision_free_fraction=float(d["collision_free_fraction"]))
