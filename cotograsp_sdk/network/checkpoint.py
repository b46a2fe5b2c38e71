"""Checkpoints: weights as safetensors plus a JSON record of what they belong to.

    model.safetensors   weights only (no pickled code)
    model.json          config, hand name, spec hash, class count, workspace params,
                        validation metrics, training steps, commit

Loading for another hand or a changed spec is a CheckpointMismatchError, not garbage.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Callable

import torch
from safetensors import SafetensorError
from safetensors.torch import load_file, save_file

from cotograsp_sdk.errors import CheckpointMismatchError, CotoError
from cotograsp_sdk.handprint.workspace import WorkspaceParams
from cotograsp_sdk.io import atomic_write, atomic_write_json
from cotograsp_sdk.network.config import NetworkConfig
from cotograsp_sdk.network.model import ContactTopologyNet
from cotograsp_sdk.network.universal import UNIVERSAL

WEIGHTS_NAME = "model.safetensors"
META_NAME = "model.json"
#: The canonical workspace the network was trained on, (N_W, 3) float32 palm frame: shipped
#: with the weights so token i means the same basis point at inference.
WORKSPACE_NAME = "workspace.npy"


def save_workspace(folder: Path, points: torch.Tensor) -> None:
    import numpy as np

    def write(tmp: str) -> None:
        with open(tmp, "wb") as f:
            np.save(f, points.numpy().astype("float32"))

    atomic_write(folder / WORKSPACE_NAME, write)


def load_workspace(weights: Path) -> torch.Tensor | None:
    """The shipped workspace, (N_W, 3) float32 palm frame, or None when there is none."""
    import numpy as np

    path = weights.with_name(WORKSPACE_NAME)
    if not path.is_file():
        return None
    try:
        points = np.load(path, allow_pickle=False)
    except (OSError, ValueError, EOFError) as err:
        raise CotoError(f"checkpoint workspace {path}: not readable ({err}); re-copy it or retrain") from None
    if points.ndim != 2 or points.shape[1] != 3 or points.dtype != np.float32 or not np.isfinite(points).all():
        raise CotoError(f"checkpoint workspace {path}: expected finite (N, 3) float32 points, got {points.dtype} "
                        f"{points.shape}; re-copy it or retrain")
    return torch.from_numpy(points)


def workspace_params_of(meta: dict) -> WorkspaceParams:
    """The parameters of the workspace a checkpoint's network reads (its record's "workspace")."""
    w = meta["workspace"]
    return WorkspaceParams(num_points=w["num_points"], num_configs=w["num_configs"], seed=w["seed"])


def save_model(folder: Path, model: ContactTopologyNet, meta: dict) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    state = {k: v.detach().contiguous() for k, v in model.state_dict().items()}
    atomic_write(folder / WEIGHTS_NAME, lambda tmp: save_file(state, tmp))
    atomic_write_json(folder / META_NAME, {**meta, "config": model.cfg.to_dict()})
    return folder / WEIGHTS_NAME


def read_meta(weights: Path) -> dict:
    meta_path = weights.with_name(META_NAME)
    if not meta_path.is_file():
        raise CotoError(f"checkpoint {weights}: its record {meta_path.name} is missing next to it")
    try:
        meta = json.loads(meta_path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        raise CotoError(f"checkpoint record {meta_path}: not valid JSON ({err}); re-copy it or retrain") from None
    if not isinstance(meta, dict) or not isinstance(meta.get("config"), dict):
        raise CotoError(f"checkpoint record {meta_path}: no \"config\" object; re-copy it or retrain")
    return meta


def load_model(weights: Path, hand_name: str, spec_hash: str, num_classes: int | None = None,
               same_surface: Callable[[dict | None], bool] | None = None) -> tuple[ContactTopologyNet, dict]:
    """The network of `weights`, after checking it belongs to this hand and spec, or (when
    `same_surface` says so of the record's "surface" fingerprint) to a hand the network cannot
    tell from this one (handprint/fingerprint.py), or is the universal network (any hand:
    network/universal.py)."""
    if not weights.is_file():
        raise CotoError(f"checkpoint {weights} not found; train one with `coto train --hand {hand_name}`")
    meta = read_meta(weights)
    own = meta.get("hand") == hand_name and meta.get("spec_hash") == spec_hash
    universal = meta.get("hand") == UNIVERSAL and bool(meta["config"].get("canonical_frame"))
    if not (own or universal) and not (same_surface is not None and same_surface(meta.get("surface"))):
        raise CheckpointMismatchError(
            f"checkpoint {weights} was trained for hand {meta.get('hand')!r} (spec {meta.get('spec_hash')}), "
            f"not {hand_name!r} (spec {spec_hash}); retrain with `coto train --hand {hand_name}`")
    try:
        cfg = NetworkConfig.from_dict(meta["config"])
    except CheckpointMismatchError as err:
        raise CheckpointMismatchError(f"checkpoint {weights} was trained with {err}; retrain with "
                                      f"`coto train --hand {hand_name}`") from None
    except (CotoError, TypeError) as err:
        raise CotoError(f"checkpoint record {weights.with_name(META_NAME)}: {err}") from None
    if num_classes is not None and cfg.num_classes != num_classes:
        raise CheckpointMismatchError(f"checkpoint {weights} predicts {cfg.num_classes} classes, this SDK needs {num_classes}")
    try:
        model = ContactTopologyNet(cfg)
        model.load_state_dict(load_file(str(weights)))
    except (SafetensorError, RuntimeError, ValueError, TypeError, OSError) as err:  # truncated, tiny, other shapes
        first = str(err).strip().splitlines()[0][:200] if str(err).strip() else type(err).__name__
        raise CotoError(f"checkpoint {weights}: damaged or not made with its {META_NAME} ({first}); re-copy both files "
                        f"or retrain with `coto train --hand {hand_name}`") from None
    model.eval()
    return model, meta


def save_training_state(path: Path, model, optimizer, scheduler, step: int, history: list) -> None:
    """Everything to resume: tensors and plain numbers only, read back with weights_only=True."""
    state = {"model": model.state_dict(), "optimizer": optimizer.state_dict(), "scheduler": scheduler.state_dict(),
             "step": step, "history": history}
    atomic_write(path, lambda tmp: torch.save(state, tmp))


def load_training_state(path: Path) -> dict:
    return torch.load(path, weights_only=True)
