"""Where the tensor work runs: `cpu`, `cuda` or `cuda:N`, checked once, and copies of the
SDK's tensor holders on another device.

    device = torch_device("cuda")        # a CotoError when this torch build sees no GPU
    handprint_gpu = on_device(hand.handprint, device)

Synthesis runs its network and its optimiser (FK, energy, SDF lookups) on the device; what
reads numpy, kd-trees or PyBullet (pose sampling, force closure, recognition, the final check)
stays on the CPU, and tensors cross once per batch (synthesis/pipeline.py).
"""

from __future__ import annotations

import copy
import re
from typing import TYPE_CHECKING

from cotograsp_sdk.errors import CotoError

if TYPE_CHECKING:
    import torch

#: What a device name may be: the CPU or a CUDA GPU, optionally by index.
DEVICE_PATTERN = r"^(cpu|cuda(:\d+)?)$"


def check_device(name: str, flag: str = "--device") -> None:
    """A CotoError naming `flag` when `name` is not one of cpu, cuda, cuda:N or this torch build
    sees no such GPU. The CPU needs no check, and no torch: a command checks its --device among
    its other flags, before anything heavy loads."""
    if not isinstance(name, str) or not re.match(DEVICE_PATTERN, name):
        raise CotoError(f"{flag} must be cpu, cuda or cuda:N, got {name!r}")
    if name == "cpu":
        return
    import torch

    if not torch.cuda.is_available():
        raise CotoError(f"{flag} {name}: this torch build sees no CUDA GPU (torch {torch.__version__}); "
                        f"use {flag} cpu")
    index = torch.device(name).index
    if index is not None and index >= torch.cuda.device_count():
        raise CotoError(f"{flag} {name}: this machine has {torch.cuda.device_count()} CUDA GPU(s), "
                        f"cuda:0 to cuda:{torch.cuda.device_count() - 1}")


def torch_device(name: str, flag: str = "--device") -> torch.device:
    """The torch.device `name` names, after check_device."""
    check_device(name, flag)
    import torch

    return torch.device(name)


def on_device(holder, device: torch.device):
    """A shallow copy of `holder` whose tensors (attributes, cached properties, and tensors in
    tuples, lists and dicts among them) are on `device`; everything else is shared. `holder`
    itself is left as it was, so the CPU pipeline keeps using it."""
    out = copy.copy(holder)
    for name, value in vars(holder).items():
        setattr(out, name, _moved(value, device))
    return out


def _moved(value, device: torch.device):
    import torch

    if torch.is_tensor(value):
        return value.to(device)
    if isinstance(value, tuple):
        return type(value)(*map(lambda v: _moved(v, device), value)) if hasattr(value, "_fields") else \
            tuple(_moved(v, device) for v in value)
    if isinstance(value, list):
        return [_moved(v, device) for v in value]
    if isinstance(value, dict):
        return {k: _moved(v, device) for k, v in value.items()}
    return value
