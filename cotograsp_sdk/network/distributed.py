"""Data-parallel training on torch.distributed: gloo on CPU, NCCL on CUDA.

Two ways in, the same code path after:
- `coto train --nproc N` spawns N local processes (`launch`);
- `torchrun --nproc-per-node N -m cotograsp_cli.main train ...` sets RANK / WORLD_SIZE /
  MASTER_ADDR / MASTER_PORT itself, and `from_environment` joins that group.
"""

from __future__ import annotations

import os
import socket
from dataclasses import dataclass
from typing import Callable

import torch
import torch.distributed as dist

from cotograsp_sdk.errors import CotoError


@dataclass(frozen=True)
class Distributed:
    rank: int = 0
    world: int = 1
    device: str = "cpu"

    @property
    def is_main(self) -> bool:
        return self.rank == 0

    @property
    def active(self) -> bool:
        return self.world > 1

    def barrier(self) -> None:
        if self.active:
            dist.barrier()

    def agree(self, flag: bool) -> bool:
        """Rank 0's flag, on every rank (e.g. 'out of time', decided by one clock)."""
        if not self.active:
            return flag
        t = torch.tensor([1.0 if flag else 0.0], device=self.device)
        dist.broadcast(t, 0)
        return bool(t.item())


def backend_for(device: str) -> str:
    return "nccl" if device.startswith("cuda") else "gloo"


def from_environment(device: str) -> Distributed:
    """The process group torchrun (or `launch`) described in the environment, joined; a
    single process without those variables."""
    world = int(os.environ.get("WORLD_SIZE", "1"))
    if world <= 1:
        return Distributed(0, 1, device)
    rank = int(os.environ["RANK"])
    local = int(os.environ.get("LOCAL_RANK", rank))
    if device.startswith("cuda"):
        device = f"cuda:{local}"
        torch.cuda.set_device(local)
    if not dist.is_initialized():
        dist.init_process_group(backend_for(device), rank=rank, world_size=world)
    return Distributed(rank, world, device)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _child(local_rank: int, world: int, port: int, parent: int, fn: Callable, args: tuple) -> None:
    from cotograsp_sdk.engine.lifecycle import die_with_parent

    die_with_parent(parent)  # a killed `coto train` must not leave ranks training on
    os.environ.update({"RANK": str(local_rank), "LOCAL_RANK": str(local_rank), "WORLD_SIZE": str(world),
                       "MASTER_ADDR": "127.0.0.1", "MASTER_PORT": str(port)})
    try:
        fn(*args)
    finally:
        if dist.is_initialized():
            dist.destroy_process_group()


def launch(nproc: int, fn: Callable, *args) -> None:
    """Run fn(*args) in nproc processes that form one group (fn calls `from_environment`).
    A failing rank fails the launch: its last traceback line becomes a CotoError here."""
    import torch.multiprocessing as mp

    try:
        mp.spawn(_child, args=(nproc, _free_port(), os.getpid(), fn, args), nprocs=nproc, join=True)
    except mp.ProcessRaisedException as err:
        last = [line for line in str(err).strip().splitlines() if line.strip()][-1]
        raise CotoError(f"training process failed: {last.split(': ', 1)[-1]}") from None
    except mp.ProcessExitedException as err:
        raise CotoError(f"a training process died ({err}); see its output above") from None
