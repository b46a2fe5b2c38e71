"""Run work units on a local process pool or on Ray, with a manifest, per-unit timeout,
retries, checksum-verified resume and Ctrl-C handling.

    summary = run_units(units, out, kind="dataset", params={...}, backend="local", workers=2)

A unit that raises or exceeds `timeout_s` is retried up to `retries` times, then recorded as
failed with its error; the run goes on. Ctrl-C puts running units back to pending, sets
`interrupted` and re-raises KeyboardInterrupt. Workers die with the main process.
"""

from __future__ import annotations

import os
import signal
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass
from pathlib import Path

from cotograsp_sdk.engine.execute import UnitExecutor, describe_exception
from cotograsp_sdk.engine.manifest import Manifest
from cotograsp_sdk.engine.unit import WorkUnit
from cotograsp_sdk.errors import CotoError
from cotograsp_sdk.io import output_folder
from cotograsp_sdk.parallel import SPAWN

DEFAULT_RETRIES = 2
DEFAULT_UNIT_TIMEOUT_S = 600.0
BACKENDS = ("local", "ray")
#: Units queued per local worker: enough to keep it busy, few enough to stop promptly.
QUEUED_PER_WORKER = 2


@dataclass
class RunSummary:
    units: int
    finished: int  # done or object_failed, this run or earlier
    failed: int  # gave up after the retries
    ran_now: int
    grasps_now: int
    wall_s: float
    manifest: Manifest


def run_units(units: list[WorkUnit], out: Path, kind: str, params: dict, backend: str = "local",
              workers: int | None = None, retries: int = DEFAULT_RETRIES, timeout_s: float = DEFAULT_UNIT_TIMEOUT_S,
              resume: bool = True, address: str | None = None, progress: bool = True, describe: str = "",
              device: str = "cpu") -> RunSummary:
    """device: where each worker's synthesis runs (cpu, cuda, cuda:N; SynthesisOptions.device).
    Not a run parameter: a run started on one device resumes on another."""
    from tqdm import tqdm

    from cotograsp_sdk.device import torch_device  # imports torch: not at `coto --help`

    if backend not in BACKENDS:
        raise CotoError(f"unknown backend {backend!r}; valid: {', '.join(BACKENDS)}")
    if retries < 0:
        raise CotoError(f"retries must be >= 0, got {retries}")
    if not 0 < timeout_s < float("inf"):
        raise CotoError(f"unit timeout must be a finite positive number of seconds, got {timeout_s}")
    if workers is not None and workers < 1:
        raise CotoError(f"workers must be at least 1, got {workers}")
    if backend == "ray" and device.startswith("cuda:"):
        raise CotoError(f"--device {device}: with --backend ray name --device cuda; Ray gives each worker its "
                        "share of a GPU, which it sees as cuda:0")
    torch_device(device)  # cpu, cuda or cuda:N that this machine has: refused here, not in every unit
    output_folder(out)
    manifest = Manifest(out, kind, params, units)
    todo = [u for u in units if not manifest.is_finished(u)]
    if len(todo) < len(units) and not resume:
        raise CotoError(f"{out} already holds {len(units) - len(todo)} finished units; add --resume to continue it, "
                        "or choose a new --out")
    manifest.data["run_started"] = time.strftime("%Y-%m-%dT%H:%M:%S")
    manifest.save()
    workers = max(1, min(workers or os.cpu_count() or 1, len(todo) or 1))
    bar = tqdm(total=len(units), initial=len(units) - len(todo), desc=describe or kind, unit="unit", disable=not progress)
    t0 = time.perf_counter()
    grasps_now = 0

    def finished(unit: WorkUnit, result: dict | None, error: str | None) -> bool:
        """Record one outcome; True when the unit should be queued again."""
        nonlocal grasps_now
        st = manifest.entry(unit)
        st["attempts"] = st.get("attempts", 0) + 1
        again = False
        if result is not None:
            manifest.update(unit, **result, error=None)
            grasps_now += result["grasps"]
            bar.update()
        elif st["attempts"] > retries:
            manifest.update(unit, status="failed", error=error)
            bar.update()
        else:
            manifest.update(unit, status="retrying", error=error)
            again = True
        bar.set_postfix(grasps_per_s=f"{grasps_now / max(1e-9, time.perf_counter() - t0):.2f}")
        manifest.save()
        return again

    try:
        if backend == "local":
            _local(todo, out, workers, timeout_s, manifest, finished, device)
        else:
            _ray(todo, out, workers, timeout_s, manifest, finished, address, device)
    except KeyboardInterrupt:
        for u in todo:
            if manifest.entry(u)["status"] in ("running", "retrying"):
                manifest.update(u, status="pending")
        manifest.data["interrupted"] = True
        manifest.save()
        bar.close()
        raise
    bar.close()
    elapsed = time.perf_counter() - t0
    manifest.data["interrupted"] = False
    manifest.data["last_run"] = {"backend": backend, "workers": workers, "device": device, "units_run": len(todo),
                                 "wall_s": round(elapsed, 2),
                                 "grasps": grasps_now, "grasps_per_s": round(grasps_now / max(elapsed, 1e-9), 4)}
    manifest.save()
    counts = manifest.counts()
    return RunSummary(len(units), counts.get("done", 0) + counts.get("object_failed", 0), counts.get("failed", 0),
                      len(todo), grasps_now, elapsed, manifest)


# -- local process pool ------------------------------------------------------------------
_EXECUTOR: UnitExecutor | None = None


def _init_local_worker(threads: int, parent: int, device: str) -> None:
    global _EXECUTOR
    import torch

    from cotograsp_sdk.engine.lifecycle import die_with_parent

    die_with_parent(parent)  # the pid it was started by: it may have died while this worker imported
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is handled by the parent
    torch.set_num_threads(threads)  # one core's share per worker: no oversubscription
    _EXECUTOR = UnitExecutor(device)


def _run_local(unit: WorkUnit, out: str, timeout_s: float) -> dict:
    return _EXECUTOR.run(unit, out, timeout_s)


def _local(todo, out, workers, timeout_s, manifest, finished, device) -> None:
    pending = list(todo)
    threads = max(1, (os.cpu_count() or 1) // workers)
    pool = ProcessPoolExecutor(workers, mp_context=SPAWN, initializer=_init_local_worker, initargs=(threads, os.getpid(), device))
    try:
        running = {}
        while pending or running:
            while pending and len(running) < workers * QUEUED_PER_WORKER:
                u = pending.pop(0)
                manifest.update(u, status="running")
                running[pool.submit(_run_local, u, str(out), timeout_s)] = u
            done, _ = wait(running, return_when=FIRST_COMPLETED)
            for f in done:
                u = running.pop(f)
                try:
                    again = finished(u, f.result(), None)
                except Exception as err:  # noqa: BLE001 - recorded, retried
                    again = finished(u, None, describe_exception(err))
                if again:
                    pending.append(u)
    except KeyboardInterrupt:
        # Stop now: queued units are cancelled, running ones killed (their files, if any, are
        # redone on resume since the manifest has no checksum for them).
        for proc in list(getattr(pool, "_processes", {}).values()):
            proc.terminate()
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


# -- Ray -----------------------------------------------------------------------------------
class _RayWorker:
    """A Ray actor with its own UnitExecutor (hands, networks, simulators loaded once)."""

    def __init__(self, driver_pid: int | None, device: str):
        import torch

        from cotograsp_sdk.engine.lifecycle import die_with_process

        if driver_pid is not None:
            die_with_process(driver_pid)
        torch.set_num_threads(1)  # one CPU per actor (num_cpus=1)
        self.executor = UnitExecutor(device)

    def run(self, unit: WorkUnit, out: str, timeout_s: float) -> dict:
        return self.executor.run(unit, out, timeout_s)


def _ray(todo, out, workers, timeout_s, manifest, finished, address, device) -> None:
    try:
        import ray
    except ImportError:
        raise CotoError("--backend ray needs Ray: pip install 'cotograsp-sdk[ray]'") from None
    started_here = not ray.is_initialized()
    if started_here:
        ray.init(address=address, num_cpus=None if address else workers, include_dashboard=False,
                 log_to_driver=False, ignore_reinit_error=True)
    try:
        gpu_share = _ray_gpu_share(ray, workers, device)
    except CotoError:
        if started_here:
            ray.shutdown()
        raise
    Worker = ray.remote(num_cpus=1, num_gpus=gpu_share)(_RayWorker)
    driver = None if address else os.getpid()  # a local cluster: actors share this machine
    idle = [Worker.remote(driver, device) for _ in range(workers)]
    every = list(idle)
    pending = list(todo)
    running = {}  # ref -> (unit, actor)
    try:
        while pending or running:
            while pending and idle:
                a = idle.pop()
                u = pending.pop(0)
                manifest.update(u, status="running")
                running[a.run.remote(u, str(out), timeout_s)] = (u, a)
            ready, _ = ray.wait(list(running), num_returns=1, timeout=1.0)
            for ref in ready:
                u, a = running.pop(ref)
                try:
                    again = finished(u, ray.get(ref), None)
                    idle.append(a)
                except Exception as err:  # noqa: BLE001 - the actor may have died: replace it
                    again = finished(u, None, describe_exception(err))
                    try:
                        ray.kill(a)
                    except Exception:  # noqa: BLE001
                        pass
                    fresh = Worker.remote(driver, device)
                    every.append(fresh)
                    idle.append(fresh)
                if again:
                    pending.append(u)
    finally:
        for a in every:
            try:
                ray.kill(a)
            except Exception:  # noqa: BLE001
                pass
        if started_here:
            ray.shutdown()


def _ray_gpu_share(ray, workers: int, device: str) -> float:
    """The GPU fraction each actor asks Ray for: 0 on the CPU; with --device cuda the cluster's
    GPUs shared evenly among the actors (at most one each). An actor that asks for none is
    given no GPU at all (Ray empties its CUDA_VISIBLE_DEVICES)."""
    if device == "cpu":
        return 0.0
    gpus = ray.cluster_resources().get("GPU", 0)
    if gpus <= 0:
        raise CotoError(f"--device {device}: the Ray cluster has no GPU; use --device cpu")
    return min(1.0, gpus / workers)
