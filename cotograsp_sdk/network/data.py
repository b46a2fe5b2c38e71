"""Training data from the hand alone (method.md section 4): input = the handprint H(Q),
target = per-workspace-point zone of the nearest active handprint point (aligned distance),
0 where none is close. Deterministic by seed; train and validation configurations come
from separate random streams.

Training inputs are corrupted the way an object cloud differs from a clean handprint
(`augment`): sensor noise, uneven density, one-sided visibility. The labels stay those of
the clean handprint: the network must still say where each zone would be.
"""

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

# Input corruption (`augment`), per sample:
#: Position noise sigma, drawn uniformly up to this (metres): about a depth camera's noise.
NOISE_MAX_M = 0.002
#: Normal noise sigma before renormalising (unit-vector units, ~6 degrees).
NORMAL_NOISE = 0.1
#: Share of samples seen from one side: a point is kept when its normal is within ~100
#: degrees of a random view direction (cos > VISIBLE_COS), as a single camera sees a mesh.
PARTIAL_FRACTION = 0.5
VISIBLE_COS = -0.2
#: Share of samples with uneven density: sampling weight exp(g x.a) along a random axis a,
#: g uniform up to this (1/m): over a 0.1 m hand that is up to e^3 = 20x denser on one side.
DENSITY_FRACTION = 0.5
DENSITY_GRADIENT_PER_M = 30.0

# Configurations that realise a topology (`HandDataset.realising`): the contact zones of a
# grasp face a common object, so their surfaces face each other. A random q mostly leaves the
# fingers open, unlike the hand shapes an object's surface looks like at inference.
#: Share of the pool of training configurations kept per topology, best `opposition` first.
REALISING_TOP_FRACTION = 0.1
#: Configurations per FK batch while scoring the pool (memory ~ batch x N_H x 6 floats).
SCORE_BATCH = 1024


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


def _unit(generator: torch.Generator) -> Tensor:
    return torch.nn.functional.normalize(torch.randn(3, generator=generator), dim=0)


def corrupt(h: Tensor, n: int, generator: torch.Generator) -> Tensor:
    """n points drawn from one clean handprint h (N_H, 6) as a sensor would see the surface:
    maybe one side only, maybe unevenly dense, always a little noisy. (n, 6)."""
    weight = torch.ones(len(h))
    if torch.rand((), generator=generator) < PARTIAL_FRACTION:
        seen = (h[:, 3:] @ _unit(generator) > VISIBLE_COS).float()
        if seen.sum() >= n // 4:  # keep enough of the surface to say something
            weight = weight * seen
    if torch.rand((), generator=generator) < DENSITY_FRACTION:
        g = float(torch.rand((), generator=generator)) * DENSITY_GRADIENT_PER_M
        along = h[:, :3] @ _unit(generator)
        weight = weight * torch.exp(g * (along - along.max()))
    pick = torch.multinomial(weight, n, replacement=bool((weight > 0).sum() < n), generator=generator)
    p = h[pick].clone()
    sigma = float(torch.rand((), generator=generator)) * NOISE_MAX_M
    p[:, :3] += sigma * torch.randn(n, 3, generator=generator)
    p[:, 3:] = torch.nn.functional.normalize(p[:, 3:] + NORMAL_NOISE * torch.randn(n, 3, generator=generator), dim=-1)
    return p


def opposition(H: Tensor, zone: Tensor, topologies: list[frozenset[int]], num_classes: int) -> Tensor:
    """How much each topology's zones face one another, per configuration: the mean over its
    zones of (zone's mean outward normal) . (direction from the zone's centroid to the mean
    of the zones' centroids). 1 = every zone faces the common centre; 0 for one-zone topologies.

    Args:
        H: (B, N_H, 6) handprints; zone: (N_H,) zone ids; topologies: zone sets.
    Returns:
        (B, T) scores in [-1, 1].
    """
    onehot = torch.nn.functional.one_hot(zone, num_classes).to(H.dtype)  # (N_H, C)
    count = onehot.sum(0).clamp_min(1)
    centroid = torch.einsum("bnk,nc->bck", H[..., :3], onehot) / count[:, None]  # (B, C, 3)
    normal = torch.nn.functional.normalize(torch.einsum("bnk,nc->bck", H[..., 3:], onehot), dim=-1)
    out = torch.zeros(H.shape[0], len(topologies))
    for t, zs in enumerate(topologies):
        if len(zs) < 2:
            continue
        idx = torch.tensor(sorted(zs))
        c = centroid[:, idx]
        towards = torch.nn.functional.normalize(c.mean(1, keepdim=True) - c, dim=-1)
        out[:, t] = (normal[:, idx] * towards).sum(-1).mean(1)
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
        self._realising: Tensor | None = None

    def realising(self) -> Tensor:
        """(NUM_TEMPLATES, K) indices into train_q of the K configurations whose zones best
        face one another for each template slot (`opposition`); computed once (~10 s)."""
        if self._realising is None:
            zone = self.hand.handprint.zone
            sets = [frozenset(self.masks[slot].nonzero().flatten().tolist()) for slot in range(NUM_TEMPLATES)]
            with torch.no_grad():
                scores = torch.cat([opposition(self.hand.handprint.at(self.hand.model, q), zone, sets, self.cfg.num_classes)
                                    for q in torch.split(self.train_q, SCORE_BATCH)])
            k = max(1, int(len(self.train_q) * REALISING_TOP_FRACTION))
            self._realising = scores.topk(k, dim=0).indices.T.contiguous()
        return self._realising

    def pick_configs(self, slots: Tensor, generator: torch.Generator, realising_fraction: float) -> Tensor:
        """(B,) indices into train_q for samples of these template slots: with probability
        `realising_fraction` a configuration that realises the slot's topology, else any."""
        qi = torch.randint(len(self.train_q), (len(slots),), generator=generator)
        if realising_fraction > 0:
            best = self.realising()
            use = torch.rand(len(slots), generator=generator) < realising_fraction
            pick = best[slots, torch.randint(best.shape[1], (len(slots),), generator=generator)]
            qi = torch.where(use, pick, qi)
        return qi

    def make_batch(self, q: Tensor, slots: Tensor, generator: torch.Generator, augment: bool = False) -> tuple[Tensor, Tensor, Tensor]:
        """q (B, D), slots (B,) template indices -> points (B, N_in, 6), slots, labels (B, W)."""
        with torch.no_grad():
            H = self.hand.handprint.at(self.hand.model, q)
            zone = self.hand.handprint.zone
            active = self.masks[slots][:, zone]  # (B, N_H)
            labels = labels_for(H, zone, active, self.workspace, self.cfg.label_distance_m)
            n = self.cfg.num_input_points
            if augment:
                points = torch.stack([corrupt(h, n, generator) for h in H])
            else:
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
