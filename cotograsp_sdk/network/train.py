"""`coto train`: ELBO training of the contact network for one hand, resumable.

Output folder:
    state.pt            resume state (weights, optimiser, schedule, history), weights_only
    model.safetensors   + model.json: the latest checkpoint (what the SDK loads)
    train_log.jsonl     one line per evaluation
    loss_curve.png      training loss and validation metrics
"""

from __future__ import annotations

import json
import math
import subprocess
import time
from pathlib import Path

import torch
from tqdm import tqdm

from cotograsp_sdk import __version__
from cotograsp_sdk.hand import Hand
from cotograsp_sdk.handprint.workspace import WorkspaceParams
from cotograsp_sdk.io import atomic_write_text
from cotograsp_sdk.network.checkpoint import load_training_state, save_model, save_training_state, save_workspace
from cotograsp_sdk.network.config import NetworkConfig
from cotograsp_sdk.network.data import HandDataset
from cotograsp_sdk.network.evaluate import evaluate
from cotograsp_sdk.network.model import ContactTopologyNet, elbo_loss

#: Warm-up steps of the learning-rate schedule (then cosine decay to 5 %).
WARMUP_STEPS = 100
MIN_LR_FRACTION = 0.05


def workspace_params(cfg: NetworkConfig) -> WorkspaceParams:
    return WorkspaceParams(num_points=cfg.num_workspace_points)


def _commit() -> str:
    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                              cwd=Path(__file__).parent, timeout=5).stdout.strip() or "unknown"
    except Exception:  # noqa: BLE001
        return "unknown"


def train(hand: Hand, cfg: NetworkConfig, out: Path, steps: int, eval_every: int = 200, num_train_configs: int = 20_000,
          num_val_configs: int = 256, seed: int = 0, resume: bool = False, max_minutes: float | None = None,
          progress: bool = True) -> dict:
    torch.manual_seed(seed)
    out.mkdir(parents=True, exist_ok=True)
    ws = hand.workspace(workspace_params(cfg))
    data = HandDataset(hand, ws.points, cfg, num_train_configs, num_val_configs, seed)
    model = ContactTopologyNet(cfg)
    opt = torch.optim.AdamW(model.parameters(), lr=cfg.learning_rate, weight_decay=1e-4)

    def lr_at(step: int) -> float:
        if step < WARMUP_STEPS:
            return (step + 1) / WARMUP_STEPS
        t = (step - WARMUP_STEPS) / max(1, steps - WARMUP_STEPS)
        return MIN_LR_FRACTION + (1 - MIN_LR_FRACTION) * 0.5 * (1 + math.cos(math.pi * min(t, 1.0)))

    sched = torch.optim.lr_scheduler.LambdaLR(opt, lr_at)
    state_path = out / "state.pt"
    history: list[dict] = []
    start = 0
    if resume and state_path.is_file():
        st = load_training_state(state_path)
        model.load_state_dict(st["model"])
        opt.load_state_dict(st["optimizer"])
        sched.load_state_dict(st["scheduler"])
        start, history = int(st["step"]), list(st["history"])
    meta = {"hand": hand.name, "spec_hash": hand.embodiment.spec_hash, "num_classes": cfg.num_classes,
            "workspace": {"num_points": ws.params.num_points, "num_configs": ws.params.num_configs, "seed": ws.params.seed},
            "sdk_version": __version__, "commit": _commit(), "seed": seed, "num_train_configs": num_train_configs,
            "num_val_configs": num_val_configs}
    save_workspace(out, ws.points)
    t0 = time.time()
    bar = tqdm(range(start, steps), initial=start, total=steps, disable=not progress, desc=f"train {hand.name}")
    running = None
    step = start
    for step in bar:
        points, slots, labels = data.train_batch(step)
        logits, mu, logvar = model(points, slots, ws.points, labels)
        loss, info = elbo_loss(logits, labels, mu, logvar, cfg)
        opt.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(model.parameters(), 1.0)
        opt.step()
        sched.step()
        running = info["loss"] if running is None else 0.98 * running + 0.02 * info["loss"]
        bar.set_postfix(loss=f"{running:.3f}", ce=f"{info['ce']:.3f}", kl=f"{info['kl']:.2f}")
        done = step + 1
        out_of_time = max_minutes is not None and (time.time() - t0) / 60 > max_minutes
        if done % eval_every == 0 or done == steps or out_of_time:
            metrics = evaluate(model, data)
            row = {"step": done, "loss": running, "ce": info["ce"], "kl": info["kl"], "lr": sched.get_last_lr()[0],
                   "elapsed_s": round(time.time() - t0, 1), **metrics}
            history.append(row)
            bar.write(json.dumps(row))
            save_training_state(state_path, model, opt, sched, done, history)
            save_model(out, model, {**meta, "steps": done, "validation": metrics, "train_seconds_this_run": row["elapsed_s"]})
            atomic_write_text(out / "train_log.jsonl", "".join(json.dumps(h) + "\n" for h in history))
            _plot(out / "loss_curve.png", history, hand.name)
        if out_of_time:
            bar.write(f"stopped after {max_minutes} min at step {done}; resume with --resume")
            break
    return history[-1] if history else {}


def _plot(path: Path, history: list[dict], name: str) -> None:
    from cotograsp_sdk.viz import plt, save_figure

    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.8))
    s = [h["step"] for h in history]
    a.plot(s, [h["loss"] for h in history], label="loss (EMA)")
    a.plot(s, [h["ce"] for h in history], label="cross-entropy")
    a.set_xlabel("step")
    a.legend()
    a.set_title(f"{name}: training loss")
    for key in ("point_accuracy", "mean_iou", "label_consistency"):
        b.plot(s, [h[key] for h in history], label=key)
    b.set_ylim(0, 1)
    b.set_xlabel("step")
    b.legend()
    b.set_title("validation (held-out configurations)")
    fig.tight_layout()
    save_figure(fig, path)
