"""The training store: samples generated once, kept on disk in shards, reused by every run.

A sample's input cloud, labels and input geometry (kNN graph, projection neighbours) do not
depend on the weights, and computing them costs about as much as a CPU training step. So
they are built once per (hand spec, data config) into

    $COTO_HOME/cache/training/<hand>-<digest>/shard-00000.npz ... (+ store.json)

and every run (resumed, retrained, DDP rank) reads them. Shards are written atomically and
a missing one is built on the next run, so building is resumable; with N processes, rank r
builds shards r, r + N, ... Topologies are balanced: each shard cycles through every
topology valid on the hand. Inputs are corrupted (data.corrupt) unless augment is False; a
`realising_fraction` of the samples use configurations that realise their topology
(HandDataset.pick_configs).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from torch import Tensor

from cotograsp_sdk.errors import CotoError
from cotograsp_sdk.io import atomic_write_json, atomic_write_npz
from cotograsp_sdk.network.data import HandDataset
from cotograsp_sdk.network.model import InputGeometry, input_geometry
from cotograsp_sdk.paths import cache_dir

#: Layout of a shard; a change builds a new store rather than misreading an old one.
STORE_FORMAT = 1
#: Samples per shard (~22 MB at the cpu preset).
SHARD_SAMPLES = 512
#: Samples generated per FK/label batch while building.
BUILD_BATCH = 32
#: Config fields that change what a stored sample is.
DATA_FIELDS = ("num_input_points", "num_workspace_points", "graph_k", "projection_k", "projection_candidates",
               "aligned_gamma", "label_distance_m", "num_classes")


@dataclass
class Batch:
    """One training batch, float32/long, on `device`."""

    points: Tensor  # (B, N, 6) palm frame, metres + unit normals
    slots: Tensor  # (B,) template index
    labels: Tensor  # (B, W) class ids
    geometry: InputGeometry | None  # None: not stored, the model computes it


class TrainingStore:
    def __init__(self, data: HandDataset, num_samples: int, augment: bool = True, root: Path | None = None,
                 realising_fraction: float = 0.0, geometry: bool = True):
        """geometry: store each sample's input geometry too (for CPU training, where computing
        it costs as much as a step; on a GPU it is cheap and would multiply the store's size by
        8 at the paper preset)."""
        self.data, self.augment, self.realising_fraction, self.geometry = data, augment, realising_fraction, geometry
        self.num_shards = max(1, -(-num_samples // SHARD_SAMPLES))
        cfg = data.cfg
        key = {"format": STORE_FORMAT, "hand": data.hand.name, "spec": data.hand.embodiment.spec_hash,
               "workspace": hashlib.sha256(data.workspace.numpy().tobytes()).hexdigest()[:16],
               "configs": len(data.train_q), "seed": data.seed, "augment": augment,
               **({"realising_fraction": realising_fraction} if realising_fraction else {}),
               **({} if geometry else {"geometry": False}),
               **{f: getattr(cfg, f) for f in DATA_FIELDS}}
        digest = hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()[:16]
        self.folder = (root or cache_dir() / "training") / f"{data.hand.name}-{digest}"
        self.key = key

    def shard_path(self, i: int) -> Path:
        return self.folder / f"shard-{i:05d}.npz"

    def missing(self) -> list[int]:
        return [i for i in range(self.num_shards) if not self.shard_path(i).is_file()]

    def build(self, rank: int = 0, world: int = 1, progress=None) -> None:
        """Build this rank's missing shards; `progress(done, total)` after each."""
        if rank == 0:
            atomic_write_json(self.folder / "store.json", self.key)
        mine = [i for i in self.missing() if i % world == rank]
        for done, i in enumerate(mine, 1):
            self._build_shard(i)
            if progress:
                progress(done, len(mine))

    def _build_shard(self, i: int) -> None:
        d, cfg = self.data, self.data.cfg
        g = torch.Generator().manual_seed(d.seed * 1_000_033 + i)
        n_slots = len(d.valid_slots)
        slots = d.valid_slots[(torch.arange(SHARD_SAMPLES) + i * SHARD_SAMPLES) % n_slots]
        slots = slots[torch.randperm(SHARD_SAMPLES, generator=g)]
        qi = d.pick_configs(slots, g, self.realising_fraction)
        parts: dict[str, list[np.ndarray]] = {k: [] for k in ("points", "slots", "labels")}
        for s in range(0, SHARD_SAMPLES, BUILD_BATCH):
            points, sl, labels = d.make_batch(d.train_q[qi[s:s + BUILD_BATCH]], slots[s:s + BUILD_BATCH], g, self.augment)
            parts["points"].append(points.numpy().astype(np.float16))
            parts["slots"].append(sl.numpy().astype(np.int16))
            parts["labels"].append(labels.numpy().astype(np.uint8))
            if self.geometry:
                geo = input_geometry(points, d.workspace, cfg)
                parts.setdefault("graph", []).append(geo.graph.numpy().astype(np.int16))
                parts.setdefault("distances", []).append(geo.distances.numpy().astype(np.float16))
                parts.setdefault("neighbours", []).append(geo.neighbours.numpy().astype(np.int16))
        atomic_write_npz(self.shard_path(i), {k: np.concatenate(v) for k, v in parts.items()})

    def load(self) -> "StoredSamples":
        missing = self.missing()
        if missing:
            raise CotoError(f"training store {self.folder}: {len(missing)} shards missing (first {missing[0]}); build it first")
        arrays: dict[str, list[np.ndarray]] = {}
        for i in range(self.num_shards):
            path = self.shard_path(i)
            try:
                with np.load(path) as z:
                    for k in z.files:
                        arrays.setdefault(k, []).append(z[k])
            except (OSError, ValueError, KeyError) as err:
                raise CotoError(f"training store shard {path}: unreadable ({err}); delete it and it is rebuilt") from None
        return StoredSamples({k: torch.from_numpy(np.concatenate(v)) for k, v in arrays.items()})


class StoredSamples:
    """Every stored sample in memory (float16 / int16, ~43 KB each at the cpu preset);
    batches are converted to float32 / long on the way out."""

    def __init__(self, arrays: dict[str, Tensor]):
        self.arrays = arrays

    def __len__(self) -> int:
        return len(self.arrays["slots"])

    def batch(self, index: Tensor, device: str | torch.device = "cpu") -> Batch:
        a = {k: v[index] for k, v in self.arrays.items()}
        to = lambda t, dtype: t.to(device=device, dtype=dtype)  # noqa: E731
        geometry = InputGeometry(to(a["graph"], torch.long), to(a["distances"], torch.float32),
                                 to(a["neighbours"], torch.long)) if "graph" in a else None
        return Batch(to(a["points"], torch.float32), to(a["slots"], torch.long), to(a["labels"], torch.long), geometry)
