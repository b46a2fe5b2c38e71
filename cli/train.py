"""`coto train`: train the contact-topology network for a hand, or the universal network for
several (one process, or N with DDP); `--from` fine-tunes existing weights."""

from __future__ import annotations

from pathlib import Path

from cotograsp_sdk.errors import CotoError
from cotograsp_sdk.network.config import PRESETS
from cotograsp_cli.common import COMMAND_HELP, add_json_flag, print_json

#: Mirrors cotograsp_sdk.network.train.DEFAULT_STORE_SAMPLES (this module must not import torch).
DEFAULT_STORE_SAMPLES = 32_768
#: Store size when fine-tuning (--from): built in about a minute on 2 cores, so ten minutes of
#: fine-tuning are mostly training; ten minutes at ~90 samples/s see each sample ~13 times.
FINE_TUNE_STORE_SAMPLES = 4_096


def register(sub) -> None:
    p = sub.add_parser("train", help=COMMAND_HELP["train"])
    p.add_argument("--hand", required=True, help="a hand (name or YAML), or several comma-separated: the universal "
                   "network, trained across them in the canonical hand frame (docs/network.md)")
    p.add_argument("--variants", type=int, default=0, metavar="N",
                   help="also train on N procedurally varied copies of each named hand (other finger lengths, palm "
                        "size, joint ranges, finger count; made once under $COTO_HOME/cache/variants): the universal "
                        "network's extra hands")
    p.add_argument("--preset", default="cpu", choices=sorted(PRESETS))
    p.add_argument("--from", dest="init_from", metavar="WEIGHTS",
                   help="start from these weights and their config (fine-tuning): a checkpoint path, or 'universal'")
    p.add_argument("--out", help="output folder (default: ./runs/<hand>-<preset>, ./runs/universal-<preset>)")
    p.add_argument("--steps", type=int, default=2000, help="optimiser steps of one global batch (size from the preset)")
    p.add_argument("--eval-every", type=int, default=200)
    p.add_argument("--max-minutes", type=float, help="stop (resumable) after this much wall time")
    p.add_argument("--beta", type=float, help="KL weight (preset default: code 0.01; paper 0.1)")
    p.add_argument("--lr", type=float, help="peak learning rate of the cosine schedule (default: the preset's, or with "
                                           "--from the weights' own: 3e-4 for the shipped cpu preset)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--threads", type=int, help="torch CPU threads per process (default: cores / processes)")
    p.add_argument("--nproc", type=int, default=1,
                   help="data-parallel processes (torch DDP: gloo on CPU, NCCL on CUDA); under torchrun, leave at 1")
    p.add_argument("--device", default="cpu", help="cpu, cuda or cuda:N")
    p.add_argument("--store-samples", type=int,
                   help=f"training samples per hand, generated once and kept in $COTO_HOME/cache/training (default: "
                        f"{DEFAULT_STORE_SAMPLES}; with --from {FINE_TUNE_STORE_SAMPLES})")
    p.add_argument("--no-augment", action="store_true", help="train on clean handprints (no noise, density or visibility changes)")
    p.add_argument("--realising-fraction", type=float, default=0.0,
                   help="share of training samples whose hand configuration realises their topology (zones facing each other)")
    p.add_argument("--snapshots", action="store_true", help="keep every evaluated checkpoint under OUT/snapshots/")
    p.add_argument("--resume", action="store_true", help="continue from OUT/state.pt")
    add_json_flag(p)
    p.set_defaults(func=cmd_train)


def _check(args) -> None:
    from cotograsp_sdk.plugins.registry import embodiment_of

    for name in _hand_names(args):
        embodiment_of(name)  # a misnamed hand first: the device check below loads torch
    if args.store_samples is None:
        args.store_samples = FINE_TUNE_STORE_SAMPLES if args.init_from else DEFAULT_STORE_SAMPLES
    for flag, value, low in (("--steps", args.steps, 1), ("--eval-every", args.eval_every, 1), ("--nproc", args.nproc, 1),
                             ("--variants", args.variants, 0),
                             ("--store-samples", args.store_samples, 1), ("--seed", args.seed, 0)):
        if value < low:
            raise CotoError(f"{flag} must be at least {low}, got {value}")
    if args.max_minutes is not None and not (args.max_minutes > 0 and args.max_minutes < float("inf")):
        raise CotoError(f"--max-minutes must be a positive number, got {args.max_minutes}")
    if args.beta is not None and not 0.0 <= args.beta < float("inf"):
        raise CotoError(f"--beta must be a finite number >= 0, got {args.beta}")
    if args.lr is not None and not 0.0 < args.lr < 1.0:
        raise CotoError(f"--lr must be a number in (0, 1), got {args.lr}")
    if not 0.0 <= args.realising_fraction <= 1.0:
        raise CotoError(f"--realising-fraction must be in [0, 1], got {args.realising_fraction}")
    if args.threads is not None and args.threads < 1:
        raise CotoError(f"--threads must be at least 1, got {args.threads}")
    from cotograsp_sdk.device import check_device

    check_device(args.device)  # cpu, cuda or cuda:N, and that GPU exists


def cmd_train(args) -> int:
    _check(args)
    _hands(args), _init_from(args)  # fail (and make the variants) before any process starts
    from cotograsp_sdk.network.config import preset

    batch = preset(args.preset).batch_size
    if batch % args.nproc:
        raise CotoError(f"--nproc {args.nproc}: the {args.preset} preset's batch of {batch} does not split evenly; "
                        f"use a --nproc that divides {batch}")
    if args.nproc > 1:
        from cotograsp_sdk.network.distributed import launch

        launch(args.nproc, _run, args)
        out = _out(args)
        return _report(args, out, _last_row(out))
    out, last = _run(args)
    return _report(args, out, last) if last is not None else 0


def _run(args):
    import os

    import torch

    from dataclasses import replace

    from cotograsp_sdk.hand import load_hand
    from cotograsp_sdk.network.checkpoint import read_meta
    from cotograsp_sdk.network.config import NetworkConfig, preset
    from cotograsp_sdk.network.distributed import from_environment
    from cotograsp_sdk.network.train import train

    ctx = from_environment(args.device)
    torch.set_num_threads(args.threads or max(1, (os.cpu_count() or 1) // ctx.world))
    overrides = {"beta_kl": args.beta} if args.beta is not None else {}
    if args.lr is not None:
        overrides["learning_rate"] = args.lr
    hands = [load_hand(str(h)) for h in _hands(args)]
    init_from = _init_from(args)
    if init_from is not None:  # fine-tuning keeps the architecture of the weights it starts from
        cfg = replace(NetworkConfig.from_dict(read_meta(init_from)["config"]), **overrides)
    else:
        cfg = preset(args.preset, **overrides, **({"canonical_frame": True} if len(hands) > 1 else {}))
    out = _out(args)
    last = train(hands if len(hands) > 1 else hands[0], cfg, out, args.steps, args.eval_every, seed=args.seed,
                 resume=args.resume, max_minutes=args.max_minutes, store_samples=args.store_samples,
                 augment=not args.no_augment, ctx=ctx, realising_fraction=args.realising_fraction,
                 snapshots=args.snapshots, init_from=init_from)
    return out, (last if ctx.is_main else None)


def _hand_names(args) -> list[str]:
    names = [h.strip() for h in args.hand.split(",") if h.strip()]
    if not names:
        raise CotoError(f"--hand {args.hand!r}: name a hand, or several separated by commas")
    if args.variants and any(n.endswith((".yaml", ".yml")) for n in names):
        raise CotoError("--variants: name installed hands in --hand (variants are made of registered hands)")
    return names


def _hands(args) -> list:
    """The named hands, then their variants (made on first use): names and YAML paths."""
    names = _hand_names(args)
    if not args.variants:
        return names
    from cotograsp_sdk.embodiment.variants import variant_hands
    from cotograsp_sdk.paths import cache_dir

    return [*names, *variant_hands(names, args.variants, cache_dir() / "variants", args.seed)]


def _out(args) -> Path:
    several = len(_hand_names(args)) > 1 or args.variants > 0
    name = "universal" if several else _hand_names(args)[0]
    return Path(args.out or f"runs/{name}-{args.preset}")


def _init_from(args):
    """The weights --from names, checked, or None."""
    from cotograsp_sdk.network.universal import UNIVERSAL, weights_path

    if args.init_from is None:
        return None
    path = weights_path(args.init_from)
    if not path.is_file():
        raise CotoError(f"--from {args.init_from}: no checkpoint at {path}"
                        + ("" if args.init_from == UNIVERSAL else "; give a model.safetensors path, or 'universal'"))
    return path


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
