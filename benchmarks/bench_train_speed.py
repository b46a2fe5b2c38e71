"""Training throughput of the contact network on this machine, per stage.

    .venv/bin/python benchmarks/bench_train_speed.py [--hand allegro] [--preset cpu] [--out ...]

Per global batch of the preset, median of `--steps` timed steps after a warm-up:
- data: handprint FK, labels, input corruption (what the training store does once);
- geometry: the input kNN graph and the projection neighbours (also stored);
- forward, backward + optimiser step: what remains per step;
- store batch: gathering a batch from the in-memory store.
Then samples/s for generating every step (no store) and with the store, in float32 and
in bfloat16 autocast, and the samples/s `coto train` logs with 1 and 2 processes (DDP),
each run `--repeats` times (this machine is a shared VM: the same step measured 0.16-0.26 s
within minutes, so one run says little). Run it on an otherwise idle machine: every number
is wall time.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import torch

ROOT = Path(__file__).resolve().parents[1]


def _median_s(fn, steps: int) -> float:
    fn()
    ts = []
    for _ in range(steps):
        t = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t)
    return statistics.median(ts)


def stages(hand_name: str, preset_name: str, steps: int, threads: int) -> dict:
    from cotograsp_sdk.hand import load_hand
    from cotograsp_sdk.network.config import preset
    from cotograsp_sdk.network.data import HandDataset
    from cotograsp_sdk.network.model import ContactTopologyNet, elbo_loss, input_geometry
    from cotograsp_sdk.network.store import SHARD_SAMPLES, TrainingStore
    from cotograsp_sdk.network.train import workspace_params

    torch.set_num_threads(threads)
    hand = load_hand(hand_name)
    cfg = preset(preset_name)
    ws = hand.workspace(workspace_params(cfg)).points
    data = HandDataset(hand, ws, cfg, 2000, 16, 0)
    model = ContactTopologyNet(cfg)
    opt = torch.optim.AdamW(model.parameters(), lr=1e-6, fused=True)  # as network/train.py
    g = torch.Generator().manual_seed(0)
    B = cfg.batch_size
    q, slots = data.train_q[:B], data.valid_slots[torch.arange(B) % len(data.valid_slots)]
    batch = {}

    def make():
        batch["points"], batch["slots"], batch["labels"] = data.make_batch(q, slots, g, augment=True)

    def geometry():
        batch["geometry"] = input_geometry(batch["points"], ws, cfg)

    out = {"threads": threads, "batch_size": B}
    out["data_s"] = _median_s(make, steps)
    out["geometry_s"] = _median_s(geometry, steps)
    for precision in ("float32", "bfloat16"):
        def forward():
            with torch.autocast("cpu", dtype=torch.bfloat16, enabled=precision == "bfloat16"):
                logits, mu, lv = model(batch["points"], batch["slots"], ws, batch["labels"], batch["geometry"])
            return elbo_loss(logits.float(), batch["labels"], mu.float(), lv.float(), cfg)[0]

        def step():
            loss = forward()
            opt.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(model.parameters(), 1.0, foreach=True)
            opt.step()

        fwd = _median_s(forward, steps)
        full = _median_s(step, steps)
        out[precision] = {"forward_s": fwd, "backward_and_step_s": full - fwd, "step_s": full}
    with tempfile.TemporaryDirectory() as tmp:
        store = TrainingStore(data, SHARD_SAMPLES, root=Path(tmp))
        t = time.perf_counter()
        store.build()
        out["store_build_s_per_sample"] = (time.perf_counter() - t) / SHARD_SAMPLES
        samples = store.load()
        out["store_batch_s"] = _median_s(lambda: samples.batch(torch.randperm(len(samples))[:B]), steps)
    for precision in ("float32", "bfloat16"):
        p = out[precision]
        p["samples_per_s_generating_every_step"] = B / (out["data_s"] + out["geometry_s"] + p["step_s"])
        p["samples_per_s_with_store"] = B / (out["store_batch_s"] + p["step_s"])
    return out


def coto_train(hand: str, preset_name: str, nproc: int, steps: int, repeats: int) -> dict:
    """samples/s as `coto train` logs it (training time, evaluation excluded), per run."""
    rates, walls = [], []
    for _ in range(repeats):
        with tempfile.TemporaryDirectory() as tmp:
            cmd = [sys.executable, "-m", "cotograsp_cli.main", "train", "--hand", hand, "--preset", preset_name,
                   "--steps", str(steps), "--eval-every", str(steps), "--nproc", str(nproc), "--out", tmp, "--json"]
            t = time.perf_counter()
            subprocess.run(cmd, check=True, capture_output=True, text=True)
            rates.append(json.loads((Path(tmp) / "train_log.jsonl").read_text().splitlines()[-1])["samples_per_s"])
            walls.append(round(time.perf_counter() - t, 1))
    return {"nproc": nproc, "steps": steps, "samples_per_s": statistics.median(rates), "samples_per_s_runs": rates,
            "wall_s_runs": walls}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--hand", default="allegro")
    ap.add_argument("--preset", default="cpu")
    ap.add_argument("--steps", type=int, default=10, help="timed steps per stage")
    ap.add_argument("--train-steps", type=int, default=300, help="steps of each `coto train` run")
    ap.add_argument("--repeats", type=int, default=3, help="runs of each `coto train` configuration")
    ap.add_argument("--out", default="benchmarks/results/train_speed.json")
    args = ap.parse_args()
    from cotograsp_sdk.io import atomic_write_json

    cores = os.cpu_count() or 1
    result = {"benchmark": "train_speed", "hand": args.hand, "preset": args.preset,
              "machine": {"cpu_count": cores, "platform": platform.platform(), "torch": torch.__version__},
              "commit": subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, cwd=ROOT).stdout.strip(),
              "stages": [stages(args.hand, args.preset, args.steps, t) for t in sorted({1, cores})],
              "coto_train": [coto_train(args.hand, args.preset, n, args.train_steps, args.repeats)
                             for n in sorted({1, min(2, cores)})]}
    print(json.dumps(result, indent=1))
    atomic_write_json(ROOT / args.out if not Path(args.out).is_absolute() else Path(args.out), result)


if __name__ == "__main__":
    main()
