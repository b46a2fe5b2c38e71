"""`coto train`: train the contact-topology network for a hand."""

from __future__ import annotations

from pathlib import Path

from cotograsp_sdk.errors import CotoError
from cotograsp_sdk.network.config import PRESETS
from cotograsp_cli.common import COMMAND_HELP, add_json_flag, print_json


def register(sub) -> None:
    p = sub.add_parser("train", help=COMMAND_HELP["train"])
    p.add_argument("--hand", required=True)
    p.add_argument("--preset", default="cpu", choices=sorted(PRESETS))
    p.add_argument("--out", help="output folder (default: ./runs/<hand>-<preset>)")
    p.add_argument("--steps", type=int, default=2000, help="optimiser steps (batch size from the preset)")
    p.add_argument("--eval-every", type=int, default=200)
    p.add_argument("--max-minutes", type=float, help="stop (resumable) after this much wall time")
    p.add_argument("--beta", type=float, help="KL weight (preset default: code 0.01; paper 0.1)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--threads", type=int, help="torch CPU threads")
    p.add_argument("--resume", action="store_true", help="continue from OUT/state.pt")
    add_json_flag(p)
    p.set_defaults(func=cmd_train)


def cmd_train(args) -> int:
    import torch

    from cotograsp_sdk.hand import load_hand
    from cotograsp_sdk.network.config import preset
    from cotograsp_sdk.network.train import train

    if args.steps < 1:
        raise CotoError(f"--steps must be at least 1, got {args.steps}")
    if args.eval_every < 1:
        raise CotoError(f"--eval-every must be at least 1, got {args.eval_every}")
    if args.max_minutes is not None and not args.max_minutes > 0:
        raise CotoError(f"--max-minutes must be a positive number, got {args.max_minutes}")
    if args.seed < 0:
        raise CotoError(f"--seed must be >= 0, got {args.seed}")
    if args.threads:
        torch.set_num_threads(args.threads)
    overrides = {"beta_kl": args.beta} if args.beta is not None else {}
    cfg = preset(args.preset, **overrides)
    hand = load_hand(args.hand)
    out = Path(args.out or f"runs/{args.hand}-{args.preset}")
    last = train(hand, cfg, out, args.steps, args.eval_every, seed=args.seed, resume=args.resume, max_minutes=args.max_minutes)
    if args.json:
        print_json({"checkpoint": str(out / "model.safetensors"), "validation": last})
        return 0
    print(f"checkpoint: {out / 'model.safetensors'}  validation: " + ", ".join(f"{k} {v:.3f}" for k, v in last.items()
                                                                              if k in ("point_accuracy", "mean_iou", "label_consistency")))
    return 0
