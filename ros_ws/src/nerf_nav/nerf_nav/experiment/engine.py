"""A sweep of independent tasks on Dask distributed (no rclpy).

`open_client(None, n)` starts a LocalCluster of n single-threaded worker processes
(each a nanny-supervised process: a worker that dies is restarted); `open_client(addr)`
joins a running scheduler (`dask scheduler` + `dask worker ADDR --nthreads 1` on the
hosts). Either way the scheduler re-runs a task whose worker died once
(`allowed_failures = 1`); a second death raises KilledWorker, which `run_sweep`
turns into a failed result: no task is dropped.

`run_sweep` submits map tasks first, then each run once its map is there (a run
whose map failed fails with it), never more tasks than the cluster has threads, and
hands every finished task to `on_result` in completion order.
"""
from __future__ import annotations

import contextlib
import time
from collections import deque
import traceback
import uuid
from dataclasses import dataclass
from typing import Any, Callable

#: A task whose worker died is re-run once, then reported as failed.
ALLOWED_FAILURES = 1


@dataclass
class TaskResult:
    kind: str  # "map" or "run"
    key: str  # MapJob.key or RunJob.name
    job: Any
    ok: bool
    value: Any = None  # the task's return value when ok
    error: str = ""  # why it failed
    killed: bool = False  # its worker died twice
    wall_s: float = 0.0  # submit -> done, on the driver


@contextlib.contextmanager
def open_client(scheduler: str | None = None, n_workers: int = 2):
    """A Client of a new LocalCluster (scheduler None) or of the scheduler at `scheduler`."""
    import dask
    from distributed import Client, LocalCluster

    with dask.config.set({"distributed.scheduler.allowed-failures": ALLOWED_FAILURES}):
        if scheduler is None:
            # No memory limit: a run's work is in launch.py's children, which the nanny does not
            # count; the HTTP server on a free port (no fixed port to clash with another sweep on the host).
            cluster = LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                                   dashboard_address=":0", memory_limit=0, scheduler_port=0)
            client = Client(cluster)
        else:
            cluster = None
            client = Client(scheduler)

        def set_allowed_failures(dask_scheduler=None, n=ALLOWED_FAILURES):  # pickled by value: the
            dask_scheduler.allowed_failures = n  # scheduler need not import nerf_nav
            return n

        try:
            client.run_on_scheduler(set_allowed_failures)
            yield client
        finally:
            client.close()
            if cluster is not None:
                cluster.close()


def slots(client) -> int:
    """Task slots of the cluster: the workers' threads."""
    info = client.scheduler_info(n_workers=-1) if _accepts_n_workers(client) else client.scheduler_info()
    return sum(int(w.get("nthreads", 1)) for w in info.get("workers", {}).values())


def _accepts_n_workers(client) -> bool:
    import inspect

    return "n_workers" in inspect.signature(client.scheduler_info).parameters


def run_sweep(client, map_jobs: list, map_fn: Callable, run_jobs: list, run_fn: Callable,
              map_of: Callable[[Any], str], ready_maps: dict[str, Any] | None = None,
              on_result: Callable[[TaskResult], None] | None = None, poll_s: float = 5.0) -> list[TaskResult]:
    """Run every map job and every run job (run_fn(job, map_result)); returns all results.

    `ready_maps` holds results of maps that need no task; `map_of(run_job)` names its map.
    A run is submitted once its map's result is here, with that result as a plain value.
    At most one task per worker thread is out at a time: the scheduler counts a worker's
    death against every task it holds, so a task queued behind a run that kills its worker
    would be charged for a death it did not cause. Map builds go first.
    """
    from distributed import wait

    try:
        from distributed.scheduler import KilledWorker
    except ImportError:  # pragma: no cover - older layout
        from distributed import KilledWorker

    token = uuid.uuid4().hex[:8]
    ready_maps = dict(ready_maps or {})
    results: list[TaskResult] = []

    def emit(res: TaskResult) -> None:
        results.append(res)
        if on_result is not None:
            on_result(res)

    maps_todo = deque(map_jobs)
    building = {j.key for j in map_jobs}
    runnable: deque = deque()
    waiting: dict[str, list] = {}
    for job in run_jobs:
        key = map_of(job)
        if key in ready_maps:
            runnable.append(job)
        elif key in building:
            waiting.setdefault(key, []).append(job)
        else:
            emit(TaskResult("run", job.name, job, False, error=f"no map {key}"))
    active: dict[Any, tuple[str, str, Any, float]] = {}

    def top_up() -> None:
        free = slots(client) - len(active)
        while free > 0 and (maps_todo or runnable):
            if maps_todo:
                job = maps_todo.popleft()
                fut = client.submit(map_fn, job, key=f"map-{job.key}-{token}", pure=False)
                active[fut] = ("map", job.key, job, time.monotonic())
            else:
                job = runnable.popleft()
                fut = client.submit(run_fn, job, ready_maps[map_of(job)], key=f"run-{job.name}-{token}", pure=False)
                active[fut] = ("run", job.name, job, time.monotonic())
            free -= 1

    while active or maps_todo or runnable:
        top_up()
        if not active:  # no worker yet (or all restarting)
            time.sleep(min(poll_s, 1.0))
            continue
        try:
            done, _ = wait(list(active), timeout=poll_s, return_when="FIRST_COMPLETED")
        except TimeoutError:
            continue
        for fut in done:
            kind, key, job, t0 = active.pop(fut)
            try:
                res = TaskResult(kind, key, job, True, value=fut.result())
            except KilledWorker as exc:
                res = TaskResult(kind, key, job, False, error=f"worker died twice running it ({exc})", killed=True)
            except Exception as exc:  # noqa: BLE001 - the task's own error, reported in its row
                res = TaskResult(kind, key, job, False,
                                 error="".join(traceback.format_exception_only(type(exc), exc)).strip()[-2000:])
            res.wall_s = time.monotonic() - t0
            fut.release()
            if kind == "map":
                dependents = waiting.pop(key, [])
                if res.ok:
                    ready_maps[key] = res.value
                    runnable.extend(dependents)
                else:
                    for dep in dependents:
                        emit(TaskResult("run", dep.name, dep, False, error=f"map {key} failed: {res.error}"))
            emit(res)
    return results
