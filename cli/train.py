"""`coto train`: train the contact-topology network for a hand (one process, or N with DDP)."""

from __future__ import annotations

from pathlib import Path

from cotograsp_sdk.errors import CotoError
from cotograsp_sdk.network.config import PRESETS
from cotograsp_cli.common import COMMAND_HELP, add_json_flag, print_json

#: Mirrors cotograsp_sdk.network.train.DEFAULT_STORE_SAMPLES (this module must not import torch).
DEFAULT_STORE_SAMPLES = 32_768


def register(sub) -> None:
    p = sub.add_parser("train", help=COMMAND_HELP["train"])
    p.add_argument("--hand", required=True)
    p.add_argument("--preset", default="cpu", choices=sorted(PRESETS))
    p.add_argument("--out", help="output folder (default: ./runs/<hand>-<preset>)")
    p.add_argument("--steps", type=int, default=2000, help="optimiser steps of one global batch (size from the preset)")
    p.add_argument("--eval-every", type=int, default=200)
    p.add_argument("--max-minutes", type=float, help="stop (resumable) after this much wall time")
    p.add_argument("--beta", type=float, help="KL weight (preset default: code 0.01; paper 0.1)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--threads", type=int, help="torch CPU threads per process (default: cores / processes)")
    p.add_argument("--nproc", type=int, default=1,
                   help="data-parallel processes (torch DDP: gloo on CPU, NCCL on CUDA); under torchrun, leave at 1")
    p.add_argument("--device", default="cpu", help="cpu, cuda or cuda:N")
    p.add_argument("--store-samples", type=int, default=DEFAULT_STORE_SAMPLES,
                   help="training samples generated once and kept in $COTO_HOME/cache/training")
    p.add_argument("--no-augment", action="store_true", help="train on clean handprints (no noise, density or visibility changes)")
    p.add_argument("--realising-fraction", type=float, default=0.0,
                   help="share of training samples whose hand configuration realises their topology (zones facing each other)")
    p.add_argument("--snapshots", action="store_true", help="keep every evaluated checkpoint under OUT/snapshots/")
    p.add_argument("--resume", action="store_true", help="continue from OUT/state.pt")
    add_json_flag(p)
    p.set_defaults(func=cmd_train)


def _check(args) -> None:
    for flag, value, low in (("--steps", args.steps, 1), ("--eval-every", args.eval_every, 1), ("--nproc", args.nproc, 1),
                             ("--store-samples", args.store_samples, 1), ("--seed", args.seed, 0)):
        if value < low:
            raise CotoError(f"{flag} must be at least {low}, got {value}")
    if args.max_minutes is not None and not (args.max_minutes > 0 and args.max_minutes < float("inf")):
        raise CotoError(f"--max-minutes must be a positive number, got {args.max_minutes}")
    if args.beta is not None and not 0.0 <= args.beta < float("inf"):
        raise CotoError(f"--beta must be a finite number >= 0, got {args.beta}")
    if not 0.0 <= args.realising_fraction <= 1.0:
        raise CotoError(f"--realising-fraction must be in [0, 1], got {args.realising_fraction}")
    if args.threads is not None and args.threads < 1:
        raise CotoError(f"--threads must be at least 1, got {args.threads}")
    if args.device != "cpu" and not args.device.startswith("cuda"):
        raise CotoError(f"--device must be cpu, cuda or cuda:N, got {args.device!r}")


def cmd_train(args) -> int:
    _check(args)
    import torch

    if args.device.startswith("cuda") and not torch.cuda.is_available():
        raise CotoError(f"--device {args.device}: this torch build sees no CUDA GPU (torch {torch.__version__}); use --device cpu")
    from cotograsp_sdk.network.config import preset

    batch = preset(args.preset).batch_size
    if batch % args.nproc:
        raise CotoError(f"--nproc {args.nproc}: the {args.preset} preset's batch of {batch} does not split evenly; "
                        f"use a --nproc that divides {batch}")
    if args.nproc > 1:
        from cotograsp_sdk.network.distributed import launch

        launch(args.nproc, _run, args)
        out = Path(args.out or f"runs/{args.hand}-{args.preset}")
        return _report(args, out, _last_row(out))
    out, last = _run(args)
    return _report(args, out, last) if last is not None else 0


def _run(args):
    import os

    import torch

    from cotograsp_sdk.hand import load_hand
    from cotograsp_sdk.network.config import preset
    from cotograsp_sdk.network.distributed import from_environment
    from cotograsp_sdk.network.train import train

    ctx = from_environment(args.device)
    torch.set_num_threads(args.threads or max(1, (os.cpu_count() or 1) // ctx.world))
    overrides = {"beta_kl": args.beta} if args.beta is not None else {}
    cfg = preset(args.preset, **overrides)
    hand = load_hand(args.hand)
    out = Path(args.out or f"runs/{args.hand}-{args.preset}")
    last = train(hand, cfg, out, args.steps, args.eval_every, seed=args.seed, resume=args.resume, max_minutes=args.max_minutes,
                 store_samples=args.store_samples, augment=not args.no_augment, ctx=ctx,
                 realising_fraction=args.realising_fraction, snapshots=args.snapshots)
    return out, (last if ctx.is_main else None)


def _last_row(out: Path) -> dict:
    import json

    lines = (out / "train_log.jsonl").read_text().splitlines()
    return json.loads(lines[-1]) if lines else {}


def _report(args, out: Path, last: dict) -> int:
    if not (out / "model.safetensors").is_file():
        raise CotoError(f"training wrote no checkpoint to {out}")
    if args.json:
        print_json({"checkpoint": str(out / "model.safetensors"), "validation": last})
        return 0
    print(f"checkpoint: {out / 'model.safetensors'}  validation: " + ", ".join(
        f"{k} {last[k]:.3f}" for k in ("point_accuracy", "mean_iou", "label_consistency") if k in last))
    return 0
