"""`coto dataset`: grasp datasets at scale, on a local process pool or on Ray.

Layout of DIR:
    manifest.json                  run parameters, versions, per-task status (see docs/dataset.md)
    tasks/<object>/<topology>.json one file per finished task

Fault tolerance: rerunning the same command resumes (a task counts as done only when its
file exists and matches the checksum in the manifest); a task that raises or times out
is retried up to `retries` times, then recorded as failed with its error; the manifest
is rewritten atomically after every task and on Ctrl-C.
"""

from __future__ import annotations

import os
import platform
import signal
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from pathlib import Path

from tqdm import tqdm

from cotograsp_sdk import __version__
from cotograsp_sdk.dataset.tasks import Task, TaskRunner, sha256_of
from cotograsp_sdk.errors import CotoError
from cotograsp_sdk.io import atomic_write_json
from cotograsp_sdk.objects.sets import resolve_objects
from cotograsp_sdk.plugins.registry import get_registry
from cotograsp_sdk.topology.templates import HandTopologies
from cotograsp_sdk.parallel import SPAWN

MANIFEST = "manifest.json"
DEFAULT_RETRIES = 2
DEFAULT_TASK_TIMEOUT_S = 600.0


def plan_tasks(hand: str, objects: str, topologies: str, per: int, sim: str | None, seed: int, limit=None) -> list[Task]:
    ht = HandTopologies(get_registry().get(hand).spec.zone_ids(), hand)
    ids = ht.ids() if topologies == "all" else [ht.get(t).id for t in topologies.split(",")]
    refs = resolve_objects(objects, limit)
    return [Task(hand, r.name, str(r.path), r.scale, r.target_size_m, t, per, seed + i * 100 + int(t[1:]), sim)
            for i, r in enumerate(refs) for t in ids]


def _params(hand, objects, topologies, per, sim, seed, limit) -> dict:
    return {"hand": hand, "objects": objects, "limit": limit, "topologies": topologies, "per": per, "sim": sim, "seed": seed}


class Manifest:
    def __init__(self, out: Path, params: dict, tasks: list[Task]):
        self.path = out / MANIFEST
        self.out = out
        if self.path.is_file():
            import json

            data = json.loads(self.path.read_text())
            if data["params"] != params:
                raise CotoError(f"{out} holds a dataset made with other parameters {data['params']}; use a new --out")
            self.data = data
        else:
            self.data = {"format": "cotograsp-dataset/1", "params": params, "tasks": {}}
        self.data["versions"] = {"sdk": __version__, "python": platform.python_version()}
        for t in tasks:
            self.data["tasks"].setdefault(t.key, {"status": "pending", "attempts": 0})

    def is_done(self, task: Task) -> bool:
        st = self.data["tasks"][task.key]
        f = self.out / task.relpath()
        return st["status"] == "done" and f.is_file() and sha256_of(f) == st.get("sha256")

    def update(self, task: Task, **fields) -> None:
        self.data["tasks"][task.key].update(fields)

    def save(self) -> None:
        counts: dict[str, int] = {}
        for st in self.data["tasks"].values():
            counts[st["status"]] = counts.get(st["status"], 0) + 1
        self.data["summary"] = counts
        atomic_write_json(self.path, self.data)


_RUNNER: TaskRunner | None = None


def _init_worker(hand: str, threads: int) -> None:
    global _RUNNER
    import torch

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is handled by the parent
    torch.set_num_threads(threads)  # one core's share per worker: no oversubscription (Ray does the same)
    _RUNNER = TaskRunner(hand)


def _run_local(task: Task, out: str, timeout_s: float) -> dict:
    return {**_RUNNER.run(task, out, timeout_s), "worker_pid": os.getpid()}


def run_dataset(hand: str, objects: str, topologies: str, per: int, out: Path, sim: str | None = None,
                backend: str = "local", address: str | None = None, workers: int | None = None, seed: int = 0,
                limit: int | None = None, retries: int = DEFAULT_RETRIES, timeout_s: float = DEFAULT_TASK_TIMEOUT_S,
                progress: bool = True) -> dict:
    tasks = plan_tasks(hand, objects, topologies, per, sim, seed, limit)
    out.mkdir(parents=True, exist_ok=True)
    manifest = Manifest(out, _params(hand, objects, topologies, per, sim, seed, limit), tasks)
    todo = [t for t in tasks if not manifest.is_done(t)]
    for t in tasks:
        if t not in todo and manifest.data["tasks"][t.key]["status"] != "done":
            manifest.update(t, status="done")
    manifest.data["run_started"] = time.strftime("%Y-%m-%dT%H:%M:%S")
    manifest.save()
    workers = max(1, workers or os.cpu_count() or 1)
    bar = tqdm(total=len(tasks), initial=len(tasks) - len(todo), desc=f"dataset {hand}", unit="task", disable=not progress)
    t0 = time.perf_counter()
    grasps_now = 0

    def finished(task: Task, result: dict | None, error: str | None) -> None:
        nonlocal grasps_now
        st = manifest.data["tasks"][task.key]
        st["attempts"] = st.get("attempts", 0) + 1
        if result is not None:
            manifest.update(task, status="done", sha256=result["sha256"], grasps=result["grasps"], held=result["held"],
                            wall_s=round(result["wall_s"], 3), error=None)
            grasps_now += result["grasps"]
            bar.update()
        elif st["attempts"] > retries:
            manifest.update(task, status="failed", error=error)
            bar.update()
        else:
            manifest.update(task, status="retrying", error=error)
        rate = grasps_now / max(1e-9, time.perf_counter() - t0)
        bar.set_postfix(grasps_per_s=f"{rate:.2f}")
        manifest.save()

    try:
        if backend == "local":
            _local(todo, out, workers, timeout_s, retries, manifest, finished, hand)
        elif backend == "ray":
            _ray(todo, out, workers, timeout_s, retries, manifest, finished, hand, address)
        else:
            raise CotoError(f"unknown backend {backend!r}; use local or ray")
    except KeyboardInterrupt:
        for t in todo:
            if manifest.data["tasks"][t.key]["status"] in ("running", "retrying"):
                manifest.update(t, status="pending")
        manifest.data["interrupted"] = True
        manifest.save()
        bar.close()
        raise
    bar.close()
    manifest.data["interrupted"] = False
    elapsed = time.perf_counter() - t0
    manifest.data["last_run"] = {"backend": backend, "workers": workers, "tasks_run": len(todo), "wall_s": round(elapsed, 2),
                                 "grasps": grasps_now, "grasps_per_s": round(grasps_now / max(elapsed, 1e-9), 4)}
    manifest.save()
    tasks_state = manifest.data["tasks"].values()
    done = [s for s in tasks_state if s["status"] == "done"]
    return {"tasks": len(tasks), "done": len(done), "failed": sum(s["status"] == "failed" for s in tasks_state),
            "grasps": sum(s.get("grasps", 0) for s in done), "held": sum(s.get("held", 0) for s in done),
            "ran_now": len(todo), "wall_s": elapsed, "grasps_now": grasps_now}


def _local(todo, out, workers, timeout_s, retries, manifest, finished, hand) -> None:
    pending = list(todo)
    threads = max(1, (os.cpu_count() or 1) // workers)
    pool = ProcessPoolExecutor(workers, mp_context=SPAWN, initializer=_init_worker, initargs=(hand, threads))
    try:
        running = {}
        while pending or running:
            while pending and len(running) < workers * 2:
                t = pending.pop(0)
                manifest.update(t, status="running")
                running[pool.submit(_run_local, t, str(out), timeout_s)] = t
            done, _ = wait(running, return_when=FIRST_COMPLETED)
            for f in done:
                t = running.pop(f)
                try:
                    finished(t, f.result(), None)
                except Exception as err:  # noqa: BLE001 - recorded, retried
                    finished(t, None, repr(err))
                    if manifest.data["tasks"][t.key]["status"] == "retrying":
                        pending.append(t)
    except KeyboardInterrupt:
        # Stop now: queued tasks are cancelled, running ones killed (their files, if any,
        # are redone on resume since the manifest has no checksum for them).
        for proc in list(getattr(pool, "_processes", {}).values()):
            proc.terminate()
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


def _ray(todo, out, workers, timeout_s, retries, manifest, finished, hand, address) -> None:
    try:
        import ray
    except ImportError:
        raise CotoError("--backend ray needs Ray: pip install 'cotograsp-sdk[ray]'") from None
    started_here = not ray.is_initialized()
    if started_here:
        ray.init(address=address, num_cpus=None if address else workers, include_dashboard=False,
                 log_to_driver=False, ignore_reinit_error=True)
    Worker = ray.remote(num_cpus=1)(_RayWorker)
    actors = [Worker.remote(hand) for _ in range(workers)]
    pending = list(todo)
    running = {}  # ref -> (task, actor, started)
    idle = list(actors)
    try:
        while pending or running:
            while pending and idle:
                a = idle.pop()
                t = pending.pop(0)
                manifest.update(t, status="running")
                running[a.run.remote(t, str(out), timeout_s)] = (t, a, time.perf_counter())
            ready, _ = ray.wait(list(running), num_returns=1, timeout=1.0)
            for ref in ready:
                t, a, _ = running.pop(ref)
                try:
                    finished(t, ray.get(ref), None)
                    idle.append(a)
                except Exception as err:  # noqa: BLE001 - the actor may have died: replace it
                    finished(t, None, repr(err))
                    try:
                        ray.kill(a)
                    except Exception:  # noqa: BLE001
                        pass
                    idle.append(Worker.remote(hand))
                    if manifest.data["tasks"][t.key]["status"] == "retrying":
                        pending.append(t)
    finally:
        for a in actors + idle:
            try:
                ray.kill(a)
            except Exception:  # noqa: BLE001
                pass
        if started_here:
            ray.shutdown()


class _RayWorker:
    """A Ray actor: loads the hand, network and simulator once, then runs tasks."""

    def __init__(self, hand: str):
        self.runner = TaskRunner(hand)

    def run(self, task: Task, out: str, timeout_s: float) -> dict:
        return {**self.runner.run(task, out, timeout_s), "worker_pid": os.getpid()}
