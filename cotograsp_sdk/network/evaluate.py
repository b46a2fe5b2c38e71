"""Validation metrics of a contact network on held-out hand configurations."""

from __future__ import annotations

import torch

#: Label-consistency tolerance of Eq. 14: at most this many zones may differ.
LABEL_CONSISTENCY_TOLERANCE = 1


def zone_set(labels) -> set[int]:
    return set(int(z) for z in torch.unique(labels)) - {0}


def label_consistent(predicted: set[int], template: set[int]) -> bool:
    """Eq. 14: |template sym-diff predicted| <= 1."""
    return len(predicted ^ template) <= LABEL_CONSISTENCY_TOLERANCE


@torch.no_grad()
def evaluate(model, dataset, batch_size: int = 16, frame=None) -> dict:
    """Per-point accuracy, mean IoU over zones (background excluded), label-consistency pass
    rate (predicted zone set vs the template's zone set), with z ~ N(0, I) as at inference.
    frame: the network/universal.HandFrame the network reads this hand in (None: palm frame)."""
    model.eval()
    device = next(model.parameters()).device
    workspace = dataset.workspace.to(device)
    if frame is not None:
        workspace = frame.positions(workspace)
    correct = total = 0
    inter = torch.zeros(model.cfg.num_classes)
    union = torch.zeros(model.cfg.num_classes)
    consistent = samples = 0
    per_slot: dict[int, list[int]] = {}
    for points, slots, labels in dataset.validation_batches(batch_size):
        points = points.to(device) if frame is None else frame.points(points.to(device))
        pred = model(points, slots.to(device), workspace).argmax(-1).cpu()
        correct += int((pred == labels).sum())
        total += labels.numel()
        for c in range(1, model.cfg.num_classes):
            p, t = pred == c, labels == c
            inter[c] += float((p & t).sum())
            union[c] += float((p | t).sum())
        for b in range(len(pred)):
            template = set(torch.nonzero(dataset.masks[slots[b]]).flatten().tolist())
            ok = label_consistent(zone_set(pred[b]), template)
            consistent += ok
            samples += 1
            per_slot.setdefault(int(slots[b]), []).append(ok)
    present = union > 0
    model.train()
    return {
        "point_accuracy": correct / max(total, 1),
        "mean_iou": float((inter[present] / union[present]).mean()) if present.any() else 0.0,
        "label_consistency": consistent / max(samples, 1),
        "samples": samples,
        # template slot index -> pass rate (M1 is slot 0), for per-topology and per-group views
        "label_consistency_per_slot": {k: sum(v) / len(v) for k, v in sorted(per_slot.items())},
    }
