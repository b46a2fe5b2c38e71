"""Adam for the grasp optimiser's few small tensors: torch.optim.Adam's update (its defaults,
single-tensor path), written out.

Why not torch.optim.Adam: its first construction in a process imports torch._dynamo (1.2 s on
this project's CPU machine, paid by every `coto grasp`), and its step wraps the same seven
tensor ops per parameter in hooks and bookkeeping (~0.5 ms of a 12 ms optimiser step). The
update here is the same arithmetic in the same order, so the iterates are equal bit for bit
(tests/test_synthesis_units.py checks it against torch.optim.Adam).
"""

from __future__ import annotations

import torch
from torch import Tensor

#: torch.optim.Adam's defaults, which the optimiser has always run with.
BETA1, BETA2, EPS = 0.9, 0.999, 1e-8


class Adam:
    """Adam over `params` (tensors updated in place), each with its own learning rate."""

    def __init__(self, params: list[Tensor], lrs: list[float]):
        if len(params) != len(lrs):
            raise ValueError(f"{len(params)} parameters but {len(lrs)} learning rates")
        self.params, self.lrs = params, lrs
        self.exp_avg = [torch.zeros_like(p) for p in params]
        self.exp_avg_sq = [torch.zeros_like(p) for p in params]
        self.steps = 0

    @torch.no_grad()
    def step(self, grads: list[Tensor]) -> None:
        """One update from the gradients of the parameters, in `params` order."""
        self.steps += 1
        # torch keeps the step count in a float tensor and reads it back with .item().
        step = float(self.steps)
        bias1, bias2_sqrt = 1 - BETA1 ** step, (1 - BETA2 ** step) ** 0.5
        for p, g, m, v, lr in zip(self.params, grads, self.exp_avg, self.exp_avg_sq, self.lrs):
            m.lerp_(g, 1 - BETA1)
            v.mul_(BETA2).addcmul_(g, g, value=1 - BETA2)
            p.addcdiv_(m, (v.sqrt() / bias2_sqrt).add_(EPS), value=-(lr / bias1))
