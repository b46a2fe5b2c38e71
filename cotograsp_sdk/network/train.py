"""`coto train`: ELBO training of the contact network for one hand (or, the universal network,
for several: network/universal.py), resumable, on one or more processes
(network/distributed.py), on CPU or CUDA.

Output folder:
    state.pt            resume state (weights, optimiser, schedule, history), weights_only
    model.safetensors   + model.json + workspace.npy: the latest checkpoint (what the SDK loads)
    train_log.jsonl     one line per evaluation: step, samples seen, samples/s, losses, validation
    loss_curve.png      training loss and validation metrics against samples seen
    snapshots/          with snapshots=True: every evaluated checkpoint, by samples seen

Training samples come from the training store (network/store.py), built on first use.
A step is one global batch of cfg.batch_size samples, split evenly over the processes, so
a schedule means the same thing on 1 or N processes.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import torch
from safetensors.torch import load_file
from tqdm import tqdm

from cotograsp_sdk import __version__
from cotograsp_sdk.errors import CotoError
from cotograsp_sdk.hand import Hand
from cotograsp_sdk.handprint.workspace import WorkspaceParams
from cotograsp_sdk.io import atomic_write_text, output_folder
from cotograsp_sdk.network.checkpoint import (load_training_state, read_meta, save_model, save_training_state,
                                              save_workspace)
from cotograsp_sdk.network.config import NetworkConfig
from cotograsp_sdk.network.data import HandDataset
from cotograsp_sdk.network.distributed import Distributed
from cotograsp_sdk.network.evaluate import evaluate
from cotograsp_sdk.network.model import ContactTopologyNet, elbo_loss
from cotograsp_sdk.network.store import StoredSamples, TrainingStore
from cotograsp_sdk.network.universal import UNIVERSAL, HandFrame, frame_for

#: Warm-up steps of the learning-rate schedule (then cosine decay to 5 %).
WARMUP_STEPS = 100
MIN_LR_FRACTION = 0.05
#: Stored training samples (~43 KB each at the cpu preset: 1.4 GB). At ~90 samples/s an
#: hour of training sees each about 10 times.
DEFAULT_STORE_SAMPLES = 32_768


def workspace_params(cfg: NetworkConfig, num_configs: int | None = None) -> WorkspaceParams:
    """The workspace a network of `cfg` is trained on; num_configs: hand configurations it is
    built from (None: WorkspaceParams' default; fewer builds faster, for tests)."""
    return WorkspaceParams(num_points=cfg.num_workspace_points,
                           **({"num_configs": num_configs} if num_configs is not None else {}))


def _commit() -> str:
    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                              cwd=Path(__file__).parent, timeout=5).stdout.strip() or "unknown"
    except Exception:  # noqa: BLE001
        return "unknown"


def batch_indices(step: int, num_samples: int, batch_size: int, seed: int) -> torch.Tensor:
    """The global batch of `step`: epoch e is a seeded permutation of the stored samples, so
    any step is reproducible without replaying the ones before it (resume)."""
    per_epoch = max(1, num_samples // batch_size)
    epoch, j = divmod(step, per_epoch)
    perm = torch.randperm(num_samples, generator=torch.Generator().manual_seed(seed * 7919 + epoch))
    return perm[j * batch_size:(j + 1) * batch_size]


def _unresumable(path: Path, err: Exception) -> CotoError:
    return CotoError(f"{path}: cannot resume from it ({type(err).__name__}: {str(err).splitlines()[0][:120]}); "
                     "move it away to start over, or use a new --out")


def _read_state(path: Path) -> dict:
    try:
        st = load_training_state(path)
    except Exception as err:  # noqa: BLE001 - torch.load raises many kinds on a damaged file
        raise _unresumable(path, err) from None
    if not isinstance(st, dict) or not {"model", "optimizer", "scheduler", "step", "history"} <= set(st):
        raise CotoError(f"{path}: not a training state of `coto train`; move it away to start over, or use a new --out")
    return st


@dataclass
class Source:
    """One hand's training data: a per-hand network has one source, the universal network one
    per hand it learns from."""

    hand: Hand
    workspace_palm: torch.Tensor  # (W, 3) the hand's workspace, palm frame, metres
    data: HandDataset
    samples: StoredSamples
    frame: HandFrame | None  # None: the network reads the palm frame
    workspace: torch.Tensor  # (W, 3) on the device, in the frame the network reads

    def inputs(self, points: torch.Tensor) -> torch.Tensor:
        """(B, N, 6) palm-frame points ++ normals -> the frame the network reads."""
        return points if self.frame is None else self.frame.points(points)


def _sources(hands: list[Hand], cfg: NetworkConfig, num_train_configs: int, num_val_configs: int, seed: int,
             store_samples: int, augment: bool, ctx: Distributed, store_root: Path | None, realising_fraction: float,
             workspace_configs: int | None, log) -> list[Source]:
    out = []
    for hand in hands:
        ws = hand.workspace(workspace_params(cfg, workspace_configs))
        data = HandDataset(hand, ws.points, cfg, num_train_configs, num_val_configs, seed)
        # On CPU the input geometry costs as much as a step, so it is stored; a GPU computes it.
        store = TrainingStore(data, store_samples, augment, store_root, realising_fraction, geometry=ctx.device == "cpu")
        if store.missing():
            log(f"building the training store {store.folder} ({len(store.missing())} of {store.num_shards} shards, "
                f"{ctx.world} process(es)); later runs reuse it")
            store.build(ctx.rank, ctx.world, lambda d, n: log(f"  shard {d}/{n} (rank {ctx.rank})"))
        ctx.barrier()
        frame = frame_for(cfg, hand, ws.points)
        workspace = ws.points if frame is None else frame.positions(ws.points)
        out.append(Source(hand, ws.points, data, store.load(), frame, workspace.to(ctx.device)))
    return out


def _evaluate(model, sources: list[Source]) -> dict:
    """Validation metrics of one source, or for several their mean with each hand's own."""
    per_hand = {s.hand.name: evaluate(model, s.data, frame=s.frame) for s in sources}
    if len(sources) == 1:
        return next(iter(per_hand.values()))
    scalars = ("point_accuracy", "mean_iou", "label_consistency")
    return {**{k: sum(m[k] for m in per_hand.values()) / len(per_hand) for k in scalars},
            "samples": sum(m["samples"] for m in per_hand.values()), "per_hand": per_hand}


def train(hand: Hand | list[Hand], cfg: NetworkConfig, out: Path, steps: int, eval_every: int = 200,
          num_train_configs: int = 20_000, num_val_configs: int = 256, seed: int = 0, resume: bool = False,
          max_minutes: float | None = None, progress: bool = True, store_samples: int = DEFAULT_STORE_SAMPLES,
          augment: bool = True, ctx: Distributed = Distributed(), store_root: Path | None = None,
          realising_fraction: float = 0.0, snapshots: bool = False, init_from: Path | None = None,
          workspace_configs: int | None = None) -> dict:
    """Train (or resume) and return the last evaluation row.

    hand: one hand (its own network), or several (the universal network: cfg.canonical_frame
    must be set; steps take each hand's batches in turn). snapshots: also keep every evaluated
    checkpoint under OUT/snapshots/<samples seen>/ (for learning curves of probes). init_from:
    weights to start from (fine-tuning, e.g. the universal network's; cfg must be theirs).
    workspace_configs: see workspace_params."""
    hands = hand if isinstance(hand, list) else [hand]
    universal = len(hands) > 1
    if universal and not cfg.canonical_frame:
        raise CotoError(f"a network for {len(hands)} hands must read the canonical hand frame (canonical_frame)")
    if len({h.name for h in hands}) != len(hands):
        raise CotoError(f"hands named twice: {[h.name for h in hands]}")
    if cfg.batch_size % ctx.world:
        raise CotoError(f"batch size {cfg.batch_size} does not split over {ctx.world} processes; "
                        f"use --nproc dividing {cfg.batch_size}")
    torch.manual_seed(seed)
    output_folder(out)
    state_path = out / "state.pt"
    st = _read_state(state_path) if resume and state_path.is_file() else None  # fails before any work
    # Messages go to stderr with the bar, so `--json` keeps stdout for the result.
    log = (lambda msg: tqdm.write(msg, file=sys.stderr)) if (progress and ctx.is_main) else (lambda msg: None)
    sources = _sources(hands, cfg, num_train_configs, num_val_configs, seed, store_samples, augment, ctx, store_root,
                       realising_fraction, workspace_configs, log)

    model = ContactTopologyNet(cfg).to(ctx.device)
    if init_from is not None and st is None:
        try:
            model.load_state_dict(load_file(str(init_from)))
        except (RuntimeError, ValueError, OSError) as err:
            raise CotoError(f"{init_from}: cannot start from it ({str(err).splitlines()[0][:160]})") from None
    # fused: one kernel for every parameter (9 vs 22 ms per CPU step with the clip below)
    opt = torch.optim.AdamW(model.parameters(), lr=cfg.learning_rate, weight_decay=1e-4, fused=True)

    def lr_at(step: int) -> float:
        if step < WARMUP_STEPS:
            return (step + 1) / WARMUP_STEPS
        t = (step - WARMUP_STEPS) / max(1, steps - WARMUP_STEPS)
        return MIN_LR_FRACTION + (1 - MIN_LR_FRACTION) * 0.5 * (1 + math.cos(math.pi * min(t, 1.0)))

    sched = torch.optim.lr_scheduler.LambdaLR(opt, lr_at)
    history: list[dict] = []
    start = 0
    if st is not None:
        try:
            model.load_state_dict(st["model"])
            opt.load_state_dict(st["optimizer"])
            sched.load_state_dict(st["scheduler"])
            start, history = int(st["step"]), list(st["history"])
        except Exception as err:  # noqa: BLE001 - load_state_dict raises many kinds on another model's state
            raise _unresumable(state_path, err) from None
    net = torch.nn.parallel.DistributedDataParallel(model) if ctx.active else model
    ws = workspace_params(cfg, workspace_configs)
    meta = {"num_classes": cfg.num_classes,
            "workspace": {"num_points": ws.num_points, "num_configs": ws.num_configs, "seed": ws.seed},
            "sdk_version": __version__, "commit": _commit(), "seed": seed, "num_train_configs": num_train_configs,
            "num_val_configs": num_val_configs, "store_samples": len(sources[0].samples), "augment": augment,
            "realising_fraction": realising_fraction, "processes": ctx.world, "device": ctx.device}
    if universal:
        meta = {"hand": UNIVERSAL, "hands": {h.name: h.embodiment.spec_hash for h in hands}, **meta}
    else:
        meta = {"hand": hands[0].name, "spec_hash": hands[0].embodiment.spec_hash, "surface": hands[0].fingerprint, **meta}
    if init_from is not None:
        source_meta = read_meta(init_from)
        meta["initialised_from"] = {"checkpoint": str(init_from), "hand": source_meta.get("hand"),
                                    "commit": source_meta.get("commit"), "samples_seen": source_meta.get("samples_seen")}
    name = UNIVERSAL if universal else hands[0].name
    if ctx.is_main and not universal:  # the universal network reads each hand's own workspace
        save_workspace(out, sources[0].workspace_palm)
    t0 = time.time()
    seen_before = history[-1]["samples_seen"] if history and "samples_seen" in history[-1] else start * cfg.batch_size
    bar = tqdm(range(start, steps), initial=start, total=steps, disable=not (progress and ctx.is_main),
               desc=f"train {name}", unit="step")
    running = None
    eval_seconds = 0.0  # excluded from samples/s, which measures training alone
    for step in bar:
        # Hands take turns, so every process trains on the same hand at the same step.
        src = sources[step % len(sources)]
        index = batch_indices(step // len(sources), len(src.samples), cfg.batch_size, seed)[ctx.rank::ctx.world]
        b = src.samples.batch(index, ctx.device)
        logits, mu, logvar = net(src.inputs(b.points), b.slots, src.workspace, b.labels, b.geometry)
        loss, info = elbo_loss(logits, b.labels, mu, logvar, cfg)
        opt.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(model.parameters(), 1.0, foreach=True)
        opt.step()
        sched.step()
        running = info["loss"] if running is None else 0.98 * running + 0.02 * info["loss"]
        bar.set_postfix(loss=f"{running:.3f}", ce=f"{info['ce']:.3f}", kl=f"{info['kl']:.2f}")
        done = step + 1
        out_of_time = ctx.agree(max_minutes is not None and (time.time() - t0) / 60 > max_minutes)
        if done % eval_every == 0 or done == steps or out_of_time:
            t_eval = time.time()
            if ctx.is_main:
                elapsed = time.time() - t0
                metrics = _evaluate(model, sources)
                seen = seen_before + (done - start) * cfg.batch_size
                rate = (done - start) * cfg.batch_size / max(elapsed - eval_seconds, 1e-9)
                row = {"step": done, "samples_seen": seen, "samples_per_s": round(rate, 1),
                       "loss": running, "ce": info["ce"], "kl": info["kl"], "lr": sched.get_last_lr()[0],
                       "elapsed_s": round(elapsed, 1), **metrics}
                history.append(row)
                log(json.dumps(row))
                save_training_state(state_path, model, opt, sched, done, history)
                record = {**meta, "steps": done, "samples_seen": seen, "validation": metrics,
                          "train_seconds_this_run": row["elapsed_s"]}
                save_model(out, model, record)
                if snapshots:
                    save_model(out / "snapshots" / f"{seen:09d}", model, record)
                    if not universal:
                        save_workspace(out / "snapshots" / f"{seen:09d}", sources[0].workspace_palm)
                atomic_write_text(out / "train_log.jsonl", "".join(json.dumps(h) + "\n" for h in history))
                _plot(out / "loss_curve.png", history, name)
            ctx.barrier()
            eval_seconds += time.time() - t_eval
        if out_of_time:
            log(f"stopped after {max_minutes} min at step {done}; resume with --resume")
            break
    return history[-1] if history else {}


def _plot(path: Path, history: list[dict], name: str) -> None:
    from cotograsp_sdk.viz import plt, save_figure

    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.8))
    s = [h.get("samples_seen", h["step"]) for h in history]
    a.plot(s, [h["loss"] for h in history], label="loss (EMA)")
    a.plot(s, [h["ce"] for h in history], label="cross-entropy")
    a.set_xlabel("samples seen")
    a.legend()
    a.set_title(f"{name}: training loss")
    for key in ("point_accuracy", "mean_iou", "label_consistency"):
        b.plot(s, [h[key] for h in history], label=key)
    b.set_ylim(0, 1)
    b.set_xlabel("samples seen")
    b.legend()
    b.set_title("validation (held-out configurations)")
    fig.tight_layout()
    save_figure(fig, path)
