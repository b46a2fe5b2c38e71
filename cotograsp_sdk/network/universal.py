"""One contact network for every hand: the canonical hand frame it reads, and where it ships.

A per-hand network learns one hand's workspace, point by point (its tokens carry their index
along that workspace's Hilbert order). The universal network (NetworkConfig.canonical_frame)
has no index positions: each workspace point is a query known by its coordinates only, so
any hand's own workspace can be plugged in, and its classes are the canonical zones every
hand shares (zones.py). Hands write their palm frames differently (Allegro: palm face +x;
Shadow: -y), so its inputs and workspace are given in the canonical hand frame:

    x  out of the palm face (the spec's palm_direction)
    z  from the palm towards the fingertips (pose_sampling.finger_direction, made orthogonal to x)
    y  = z cross x: the thumb's (radial) side of a right hand
    origin: the centroid of the hand's workspace points

A rigid change of frame keeps every distance, so the stored training geometry (kNN graphs,
aligned distances) holds in either frame: only points, normals and the workspace are turned.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from torch import Tensor

#: The shipped universal checkpoint (weights, record; no workspace: every hand brings its own).
UNIVERSAL_DIR = Path(__file__).resolve().parent.parent / "checkpoints" / "universal"
UNIVERSAL_WEIGHTS = UNIVERSAL_DIR / "model.safetensors"
#: The name `--weights` / `--from` accept for it, and the record's "hand".
UNIVERSAL = "universal"


def weights_path(weights: str | Path) -> Path:
    """A checkpoint named on the command line: "universal" is the shipped universal network."""
    return UNIVERSAL_WEIGHTS if str(weights) == UNIVERSAL else Path(weights)


@dataclass(frozen=True)
class HandFrame:
    """Palm frame -> canonical hand frame: p_canonical = R (p_palm - origin)."""

    R: Tensor  # (3, 3) float32, rows: the canonical x, y, z axes written in the palm frame
    origin: Tensor  # (3,) float32, palm frame, metres

    @classmethod
    def of(cls, palm_direction, finger_direction, workspace: Tensor) -> "HandFrame":
        """palm_direction, finger_direction: (3,) palm frame (the spec's); workspace (W, 3) palm frame."""
        x = np.asarray(palm_direction, dtype=float)
        x = x / np.linalg.norm(x)
        z = np.asarray(finger_direction, dtype=float)
        z = z - x * (z @ x)
        if np.linalg.norm(z) < 1e-6:
            raise ValueError(f"finger_direction {list(finger_direction)} is parallel to palm_direction {list(palm_direction)}")
        z = z / np.linalg.norm(z)
        R = np.stack([x, np.cross(z, x), z])
        return cls(torch.tensor(R, dtype=torch.float32), workspace.float().mean(0))

    @classmethod
    def of_hand(cls, hand, workspace: Tensor) -> "HandFrame":
        return cls.of(hand.spec.palm_direction, hand.spec.pose_sampling.finger_direction, workspace)

    def positions(self, p: Tensor) -> Tensor:
        """(..., 3) palm-frame points -> canonical frame."""
        R, o = self.R.to(p.device, p.dtype), self.origin.to(p.device, p.dtype)
        return (p - o) @ R.T

    def points(self, p: Tensor) -> Tensor:
        """(..., 6) palm-frame points ++ unit normals -> canonical frame."""
        R = self.R.to(p.device, p.dtype)
        return torch.cat([self.positions(p[..., :3]), p[..., 3:] @ R.T], dim=-1)


def frame_for(cfg, hand, workspace: Tensor) -> HandFrame | None:
    """The frame a network of config `cfg` reads this hand in: None (the palm frame) for a
    per-hand network."""
    return HandFrame.of_hand(hand, workspace) if cfg.canonical_frame else None
