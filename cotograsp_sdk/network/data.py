"""Training data from the hand alone (method.md section 4): input = the handprint H(Q),
target = per-workspace-point zone of the nearest active handprint point (aligned distance),
0 where none is close. Deterministic by seed; train and validation configurations come
from separate random streams."""

from __future__ import annotations

import torch
from torch import Tensor

from cotograsp_sdk.hand import Hand
from cotograsp_sdk.handprint.workspace import sample_collision_free
from cotograsp_sdk.network.config import NetworkConfig
from cotograsp_sdk.ops.aligned_distance import aligned_distance
from cotograsp_sdk.topology.templates import HandTopologies
from cotograsp_sdk.zones import NUM_TEMPLATES

#: Seeds offsets of the train and validation configuration streams.
TRAIN_STREAM, VALIDATION_STREAM = 0, 1_000_003


def topology_index(template_number: int) -> int:
    """Embedding row of template M<n> (shared by every hand, so ids mean the same thing)."""
    return template_number - 1


def zone_masks(topologies: HandTopologies, num_classes: int) -> Tensor:
    """(NUM_TEMPLATES, classes) bool: which classes each template slot activates on this hand."""
    masks = torch.zeros(NUM_TEMPLATES, num_classes, dtype=torch.bool)
    for t in topologies.valid:
        masks[topology_index(t.template.number), sorted(t.zones)] = True
    return masks


def labels_for(handprint: Tensor, zone: Tensor, active: Tensor, workspace: Tensor, gate_m: float) -> Tensor:
    """Zone label of each workspace point.

    Args:
        handprint: (B, N, 6) H(Q), palm frame; zone: (N,) zone ids; active: (B, N) bool
            (zone in the topology); workspace: (W, 3); gate_m: aligned-distance label gate
            (NetworkConfig.label_distance_m).
    Returns:
        (B, W) long, 0 = background.
    """
    out = torch.zeros(handprint.shape[0], workspace.shape[0], dtype=torch.long)
    for b in range(handprint.shape[0]):
        src = handprint[b, active[b]]
        if len(src) == 0:
            continue
        D = aligned_distance(src[:, :3], src[:, 3:], workspace)  # (n, W)
        d, i = D.min(0)
        lab = zone[active[b]][i]
        out[b] = torch.where(d < gate_m, lab, torch.zeros_like(lab))
    return out


class HandDataset:
    """Batches of (input points, topology index, labels) for one hand."""

    def __init__(self, hand: Hand, workspace: Tensor, cfg: NetworkConfig, num_train: int, num_val: int, seed: int = 0):
        self.hand, self.workspace, self.cfg = hand, workspace, cfg
        self.topologies = hand.topologies
        self.masks = zone_masks(self.topologies, cfg.num_classes)
        self.valid_slots = torch.tensor([topology_index(t.template.number) for t in self.topologies.valid])
        g_train = torch.Generator().manual_seed(seed + TRAIN_STREAM)
        g_val = torch.Generator().manual_seed(seed + VALIDATION_STREAM)
        self.train_q, _ = sample_collision_free(hand.model, hand.collision, num_train, g_train)
        self.val_q, _ = sample_collision_free(hand.model, hand.collision, num_val, g_val)
        self.seed = seed

    def make_batch(self, q: Tensor, slots: Tensor, generator: torch.Generator) -> tuple[Tensor, Tensor, Tensor]:
        """q (B, D), slots (B,) template indices -> points (B, N_in, 6), slots, labels (B, W)."""
        with torch.no_grad():
            H = self.hand.handprint.at(self.hand.model, q)
            zone = self.hand.handprint.zone
            active = self.masks[slots][:, zone]  # (B, N_H)
            labels = labels_for(H, zone, active, self.workspace, self.cfg.label_distance_m)
            n = self.cfg.num_input_points
            pick = torch.stack([torch.randperm(H.shape[1], generator=generator)[:n] for _ in range(len(q))])
            points = torch.gather(H, 1, pick[..., None].expand(-1, -1, 6))
        return points, slots, labels

    def train_batch(self, step: int) -> tuple[Tensor, Tensor, Tensor]:
        g = torch.Generator().manual_seed(self.seed * 7919 + step)
        B = self.cfg.batch_size
        qi = torch.randint(len(self.train_q), (B,), generator=g)
        slots = self.valid_slots[torch.randint(len(self.valid_slots), (B,), generator=g)]
        return self.make_batch(self.train_q[qi], slots, g)

    def validation_batches(self, batch_size: int):
        """Every validation configuration once, topologies cycling through the valid ones."""
        g = torch.Generator().manual_seed(self.seed + 17)
        for start in range(0, len(self.val_q), batch_size):
            q = self.val_q[start:start + batch_size]
            slots = self.valid_slots[(torch.arange(start, start + len(q))) % len(self.valid_slots)]
            yield self.make_batch(q, slots, g)
