"""Inference API: an object surface in the palm frame + topologies -> per-workspace-point zones.

    predictor = ContactPredictor(load_hand("allegro"))          # the hand's shipped checkpoint
    ContactPredictor(load_hand("allegro"), "universal")          # the universal network
    pred = predictor.predict(points, normals, ["M3", "M21"], num_samples=8)
    pred.labels   # (T, S, W) zone id per workspace point (0 = no contact)
    pred.probs    # (T, S, W, C) class probabilities
    draws = predictor.draws(points, normals, "M3", num_samples=20)  # decoded when read
    draws.labels(0)   # (W,) = pred.labels[0, 0] for the same generator
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import torch
from torch import Tensor

from cotograsp_sdk.errors import CotoError
from cotograsp_sdk.hand import Hand
from cotograsp_sdk.handprint.fingerprint import same_surface
from cotograsp_sdk.network.checkpoint import load_model, load_workspace, read_meta, workspace_params_of
from cotograsp_sdk.network.data import topology_index
from cotograsp_sdk.network import universal
from cotograsp_sdk.network.universal import UNIVERSAL, frame_for
from cotograsp_sdk.zones import NUM_CLASSES


@dataclass
class Prediction:
    topologies: list[str]
    labels: Tensor  # (T, S, W) long
    probs: Tensor  # (T, S, W, C)
    workspace: Tensor  # (W, 3) palm frame, metres

    def contacts(self, t: int, s: int) -> dict[int, Tensor]:
        """zone id -> (n, 3) predicted contact workspace points of topology t, sample s."""
        return contact_points(self.labels[t, s], self.workspace)


def contact_points(labels: Tensor, workspace: Tensor) -> dict[int, Tensor]:
    """zone id -> (n, 3) the workspace points (W, 3) that labels (W,) give that zone (0: none)."""
    return {int(z): workspace[labels == z] for z in torch.unique(labels) if int(z) != 0}


def shared_checkpoint(hand: Hand) -> Path | None:
    """The checkpoint of another installed hand that the network cannot tell from `hand`
    (same zone centres and joint limits: handprint/fingerprint.py), or None. For a hand
    without its own checkpoint: a renamed copy of a shipped hand uses the shipped network."""
    from cotograsp_sdk.plugins.registry import get_registry

    reg = get_registry()
    for name in reg.names():
        other = reg.get(name)
        path = other.checkpoint_path
        if name == hand.name or path is None or not path.is_file():
            continue
        try:
            theirs = read_meta(path).get("surface")
        except CotoError:
            continue
        if same_surface(hand.fingerprint, theirs):
            return path
    return None


def checkpoint_for(hand: Hand, weights: str | Path | None = None) -> Path:
    """The checkpoint a hand's grasps use: `weights` if given ("universal": the universal
    network), else the hand's own, else one it shares with an installed hand, else the
    universal network."""
    if weights:
        path = universal.weights_path(weights)
    else:
        path = hand.embodiment.checkpoint_path or shared_checkpoint(hand) or universal.UNIVERSAL_WEIGHTS
    if path == universal.UNIVERSAL_WEIGHTS and not path.is_file():
        asked = weights is not None and str(weights) == UNIVERSAL
        raise CotoError(f"the universal network is not installed ({path}); "
                        + ("use the hand's own network (--network hand)" if asked else
                           f"hand {hand.name!r} has no checkpoint of its own and shares none: train one with "
                           f"`coto train --hand {hand.name}` and set `checkpoint:` in its YAML, or use the no-network "
                           "mode (`coto grasp --no-network`)"))
    return path


class ContactPredictor:
    def __init__(self, hand: Hand, weights: str | Path | None = None, device: torch.device | str = "cpu"):
        """device: where the network runs (device.py); inputs and outputs stay on the CPU, and
        the generator's draws are made there, so a seed picks the same points and z anywhere."""
        path = checkpoint_for(hand, weights)
        self.device = torch.device(device)
        self.model, self.meta = load_model(path, hand.name, hand.embodiment.spec_hash, NUM_CLASSES,
                                           same_surface=lambda theirs: same_surface(hand.fingerprint, theirs))
        self.model.to(self.device)
        self.cfg = self.model.cfg
        params = workspace_params_of(self.meta)
        # The universal network reads the hand's own workspace; a hand's network ships its own.
        shipped = load_workspace(path)
        self.workspace = shipped if shipped is not None else hand.workspace(params).points
        if self.workspace.shape != (params.num_points, 3):
            raise CotoError(f"checkpoint {path}: workspace has shape {tuple(self.workspace.shape)}, expected ({params.num_points}, 3)")
        self.frame = frame_for(self.cfg, hand, self.workspace)
        # What the network reads: the workspace in its frame (the palm frame but for the universal network).
        self._network_workspace = (self.workspace if self.frame is None else
                                   self.frame.positions(self.workspace)).to(self.device)
        self.topologies = hand.topologies
        self.weights_path = path
        self.hand_classes = torch.zeros(NUM_CLASSES, dtype=torch.bool)
        self.hand_classes[[0, *hand.spec.zone_ids()]] = True
        self.hand_classes = self.hand_classes.to(self.device)

    @torch.no_grad()
    def predict(self, points: Tensor, outward_normals: Tensor, topologies: list[str], num_samples: int = 1,
                generator: torch.Generator | None = None) -> Prediction:
        """Args:
            points: (N, 3) object surface points in the palm frame, metres.
            outward_normals: (N, 3) the object's outward unit normals; inverted here (the
                network sees a negative mould of the hand, method.md section 4).
            topologies: names ("M3", "F24", ...); num_samples: z draws per topology.
        """
        ids = [self.topologies.get(t).id for t in topologies]
        T, S = len(ids), num_samples
        encoding, z = self._encode(points, outward_normals, ids, S, generator)
        probs = self._probs(encoding.repeat(S), z).view(T, S, -1, self.cfg.num_classes).cpu()
        return Prediction(ids, probs.argmax(-1), probs, self.workspace)

    @torch.no_grad()
    def draws(self, points: Tensor, outward_normals: Tensor, topology: str, num_samples: int,
              generator: torch.Generator | None = None) -> "Draws":
        """`predict` for one topology, its draws decoded only as they are read (Draws): the same
        labels, the same generator draws. Arguments as in predict."""
        tid = self.topologies.get(topology).id
        encoding, z = self._encode(points, outward_normals, [tid], num_samples, generator)
        return Draws(self, encoding, z)

    def _encode(self, points, outward_normals, ids, S, generator):
        """The encoding of the cloud per topology (T rows) and the T*S z draws (row-major)."""
        n = self.cfg.num_input_points
        # The tokens depend on the cloud and the topology only: encode once per topology,
        # then decode S draws of z.
        pick = torch.randperm(len(points), generator=generator)[:n] if len(points) >= n else \
            torch.randint(len(points), (n,), generator=generator)
        cloud = torch.cat([points, -outward_normals], dim=-1).float()[pick][None].expand(len(ids), -1, -1)
        cloud = cloud.to(self.device)
        if self.frame is not None:
            cloud = self.frame.points(cloud)
        slots = torch.tensor([topology_index(int(i[1:])) for i in ids], device=self.device)
        encoding = self.model.encode(cloud, slots, self._network_workspace)
        z = torch.randn(len(ids) * S, self.cfg.latent_dim, generator=generator).to(self.device)
        return encoding, z

    def _probs(self, encoding, z: Tensor) -> Tensor:
        """(B, W, C) class probabilities of B = len(z) draws (encoding: one row per draw)."""
        logits = self.model.decode(encoding, z)
        # Zones the hand does not have cannot be predicted (the topology's zones are not
        # imposed: whether the network respects them is what the label check tests).
        logits[..., ~self.hand_classes] = float("-inf")
        return logits.softmax(-1)


#: z draws decoded together when synthesis reads them one by one. 90 % of the dev run's found
#: grasps (791 of 880) came from the first draw of their pose, and the encoding (about 19 ms on
#: one core) costs what decoding 4 draws does, 20 draws 37 ms.
DECODE_CHUNK = 4


class Draws:
    """One topology's z draws on one object pose (ContactPredictor.draws), decoded DECODE_CHUNK
    at a time when first read. Draw s has the labels predict(...).labels[0, s] has."""

    def __init__(self, predictor: ContactPredictor, encoding, z: Tensor):
        self._predictor, self._encoding, self._z = predictor, encoding, z  # z (S, latent)
        self._labels: list[Tensor] = []  # (W,) long per decoded draw

    def __len__(self) -> int:
        return len(self._z)

    @torch.no_grad()
    def labels(self, s: int) -> Tensor:
        """(W,) zone id per workspace point of draw s (0 = no contact), on the CPU."""
        while len(self._labels) <= s:
            chunk = self._z[len(self._labels):len(self._labels) + DECODE_CHUNK]
            self._labels.extend(self._predictor._probs(self._encoding.repeat(len(chunk)), chunk).argmax(-1).cpu())
        return self._labels[s]

    def contacts(self, s: int) -> dict[int, Tensor]:
        """zone id -> (n, 3) predicted contact workspace points of draw s, palm frame."""
        return contact_points(self.labels(s), self._predictor.workspace)
