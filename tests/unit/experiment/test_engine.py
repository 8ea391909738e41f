"""The sweep on a real 2-worker Dask LocalCluster, with stand-in tasks (no ROS graph):
a killed worker's run is retried once and then reported as failed, a failed map build
fails its runs, concurrent runs hold distinct ROS domains, resume keeps finished runs."""
import json
import os
import signal
import sys
import threading
import time
from pathlib import Path

import cloudpickle
import pytest

from nerf_nav.experiment import domains, engine, sweep
from nerf_nav.experiment.aggregate import read_csv
from nerf_nav.experiment.spec import Site, Spec

cloudpickle.register_pickle_by_value(sys.modules[__name__])  # the workers cannot import this file


def fake_map_info(path):
    return {"map_hash": json.loads(Path(path).read_text())["hash"], "map_train_seed": 0,
            "map_build": {"fake": True}, "file_sha256": "x"}


def fake_build(job):
    if job.site == "broken":
        raise RuntimeError("training diverged")
    job.path.parent.mkdir(parents=True, exist_ok=True)
    job.path.write_text(json.dumps({"hash": f"hash-{job.key}"}))
    return dict(fake_map_info(job.path), built=True, build_s=0.01, host="here")


def _alone_on_my_worker() -> bool:
    """Whether the scheduler holds this task, and no other, on this worker.

    A worker's death is charged to every task the scheduler thinks it holds: one queued
    behind this task, or the task before it whose "finished" report the worker had not
    sent yet when it died (both seen on a loaded host: a seed that never dies ran twice)."""
    from distributed import get_client, get_worker

    worker = get_worker()

    def held(dask_scheduler=None, addr=worker.address):
        ws = dask_scheduler.workers.get(addr)
        return sorted(str(ts.key) for ts in ws.processing) if ws is not None else []

    return get_client().run_on_scheduler(held) == [str(worker.get_current_task())]


def _die_alone(job, ready=lambda: True, before=lambda: None):
    """SIGKILL this worker, as a run that crashes it would, once `ready()` holds and the
    death is charged to this run alone; until then hand the run back to the scheduler
    (a Reschedule is no failure), which frees the worker for whatever waits on it."""
    from distributed import Reschedule

    if not (ready() and _alone_on_my_worker()):
        time.sleep(0.2)
        raise Reschedule()
    _count_attempt(job)
    before()
    os.kill(os.getpid(), signal.SIGKILL)


def _count_attempt(job) -> int:
    job.run_dir.mkdir(parents=True, exist_ok=True)
    path = job.run_dir / "attempts"
    attempts = int(path.read_text()) + 1 if path.exists() else 1
    path.write_text(str(attempts))
    return attempts


def fake_run(job, info):
    """Lease a domain like runner.run_one, then write a summary. Two runs kill their worker:
    krr_nerf seed 1 once (retried on a fresh worker, where it reaches) and krr_nerf seed 2
    every time (reported as failed), the latter only once seed 1 has reached: a death
    while the other worker restarts would be charged to the run moved onto this one too."""
    once = job.run_dir / "killed_once"
    if job.method == "krr_nerf" and job.seed == 1 and not once.exists():
        _die_alone(job, before=lambda: once.write_text("1"))
    if job.method == "krr_nerf" and job.seed == 2:
        seed1 = job.run_dir.with_name(job.run_dir.name.replace("_s2", "_s1")) / "summary.json"
        _die_alone(job, ready=seed1.exists)
    attempts = _count_attempt(job)
    from distributed import get_worker

    name = str(get_worker().name)
    with domains.lease(200, 2, int(name)) as domain_id:
        t0 = time.time()
        # Both workers hold a lease at one moment, however slowly the second one starts on a
        # loaded host (the overlap the test checks): wait, at most 60 s, until both have been here.
        (job.run_dir.parent / f"present-{name}").write_text("1")
        deadline = time.monotonic() + 60.0
        while len(list(job.run_dir.parent.glob("present-*"))) < 2 and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(0.6)
        t1 = time.time()
    summary = {"scenario": job.site, "method": job.method, "seed": job.seed, "reached": job.method == "krr_nerf",
               "stuck": job.method != "krr_nerf", "outcome": "reached" if job.method == "krr_nerf" else "stuck",
               "true_cost": 10.0 + job.seed, "distance_m": 100.0, "map_hash": info["map_hash"],
               "map_seed": job.map_seed, "domain_id": domain_id, "worker": name, "attempts": attempts,
               "lease": [t0, t1], "task_wall_s": t1 - t0}
    (job.run_dir / "summary.json").write_text(json.dumps(summary))
    (job.run_dir / "launch.log").write_text("fake\n")
    return summary


@pytest.mark.timeout(300)
def test_sweep_on_a_local_cluster_retries_killed_runs_once_and_reports_failures(tmp_path, monkeypatch):
    monkeypatch.setenv("NERF_NAV_DOMAIN_LOCKS", str(tmp_path / "locks"))
    scen = tmp_path / "site.yaml"
    scen.write_text("name: x\n")
    spec = Spec(name="unit", sites=[Site("good", scen, "report", (0,)), Site("broken", scen, "tune", (0,))],
                methods=("none", "krr_nerf"), seeds=(0, 1, 2, 3), out=tmp_path / "out", workers=2,
                maps_dir=tmp_path / "maps")
    log = []
    timing = sweep.execute(spec, n_workers=2, log=log.append, map_fn=fake_build, run_fn=fake_run,
                           map_info_fn=fake_map_info)
    rows = {(r["scenario"], r["method"], r["seed"]): r for r in read_csv(spec.out / "runs.csv")}
    assert len(rows) == 16  # every planned run has a row, failed ones included
    good = {k[1:]: r for k, r in rows.items() if k[0] == "good"}
    assert good[("krr_nerf", 1)]["outcome"] == "reached" and good[("krr_nerf", 1)]["attempts"] == 2
    assert good[("krr_nerf", 2)]["outcome"] == "failed" and good[("krr_nerf", 2)]["attempts"] == 2
    assert "worker died twice" in good[("krr_nerf", 2)]["message"]
    # a run that did not kill its worker ran once: no task is charged for another's death
    assert all(r["attempts"] == 1 for k, r in good.items() if k not in (("krr_nerf", 1), ("krr_nerf", 2)))
    assert all(good[(m, s)]["outcome"] in ("reached", "stuck") for m in ("none", "krr_nerf") for s in (0, 3))
    assert all(r["map_hash"] == "hash-good_seed0" and r["set"] == "report" and r["map_seed"] == 0
               for k, r in good.items() if r["outcome"] != "failed")
    broken = [r for k, r in rows.items() if k[0] == "broken"]
    assert all(r["outcome"] == "error" and "training diverged" in r["message"] for r in broken)
    assert timing["runs_done"] == 7 and timing["runs_failed"] == 1 + 8 + 1  # + the map
    assert timing["slots"] == 2 and timing["runs_per_core_hour"] > 0
    # no two runs that overlapped in time held the same domain; each worker used its own range
    summaries = [json.loads(p.read_text()) for p in (spec.out / "runs").glob("*/summary.json")]
    leased = [s for s in summaries if "lease" in s]
    for i, a in enumerate(leased):
        for b in leased[i + 1:]:
            if a["lease"][0] < b["lease"][1] and b["lease"][0] < a["lease"][1]:
                assert a["domain_id"] != b["domain_id"]
    assert any(a["lease"][0] < b["lease"][1] and b["lease"][0] < a["lease"][1]
               for i, a in enumerate(leased) for b in leased[i + 1:])  # runs did overlap: 2 workers
    assert {s["domain_id"] for s in leased} <= {200, 201, 202, 203}
    table = (spec.out / "table.md").read_text()
    assert "| good | krr_nerf | 3 | 100% | 0% |" in table and "| krr_nerf | none | 3 |" in table

    # resume: finished runs are kept, failed ones and the broken site's are tried again
    log.clear()
    (spec.out / "runs" / "good_m0_krr_nerf_s1" / "launch.log").unlink()  # as if committed, not run here
    timing = sweep.execute(spec, n_workers=2, log=log.append, map_fn=fake_build, run_fn=fake_run,
                           map_info_fn=fake_map_info)
    assert "1 maps to build, 10 runs to do, 6 finished runs kept" in log[0]
    assert len(read_csv(spec.out / "runs.csv")) == 16


def test_domain_leases_are_exclusive_on_a_host(tmp_path, monkeypatch):
    monkeypatch.setenv("NERF_NAV_DOMAIN_LOCKS", str(tmp_path))
    assert domains.candidates(110, 4, 0)[:4] == [110, 111, 112, 113]
    assert domains.candidates(110, 4, 1)[:4] == [114, 115, 116, 117]
    assert sorted(domains.candidates(110, 4, 3)) == list(range(110, 233))
    held, errors = [], []
    barrier = threading.Barrier(6)

    def take():
        try:
            with domains.lease(110, 2, 0) as d:  # six runs that all think they are worker 0
                held.append(d)
                barrier.wait(timeout=10)
        except Exception as exc:  # noqa: BLE001
            errors.append(exc)

    threads = [threading.Thread(target=take) for _ in range(6)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors and len(set(held)) == 6 and {110, 111} <= set(held)
    with domains.lease(110, 2, 0) as d:  # all released
        assert d == 110
    with pytest.raises(ValueError):
        domains.candidates(240, 4, 0)



@pytest.mark.timeout(120)
def test_a_running_scheduler_gets_the_retry_policy():
    """--scheduler ADDRESS: the sweep joins a scheduler it did not start and sets its
    allowed failures to one retry."""
    from distributed import LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=":0") as cluster:
        assert cluster.scheduler.allowed_failures != engine.ALLOWED_FAILURES  # dask's default (3)
        with engine.open_client(cluster.scheduler_address) as client:
            assert engine.slots(client) == 1
            assert cluster.scheduler.allowed_failures == engine.ALLOWED_FAILURES
            assert client.submit(lambda x: x + 1, 1).result() == 2


def quick_run(job, info):
    return {"scenario": job.site, "method": job.method, "seed": job.seed, "outcome": "reached", "reached": True,
            "map_hash": info["map_hash"], "task_wall_s": 0.1}


@pytest.mark.timeout(120)
def test_an_interrupted_sweep_still_writes_the_finished_runs(tmp_path):
    scen = tmp_path / "site.yaml"
    scen.write_text("name: x\n")
    spec = Spec(name="unit", sites=[Site("good", scen, "report", (0,))], methods=("none", "krr_nerf"),
                seeds=tuple(range(10)), out=tmp_path / "out", maps_dir=tmp_path / "maps")
    seen = []

    def progress(res, summary):
        if res.kind == "run":
            seen.append(res.key)
            if len(seen) == 3:
                raise KeyboardInterrupt  # as Ctrl-C in the driver

    log = []
    timing = sweep.execute(spec, n_workers=1, log=log.append, progress=progress, map_fn=fake_build,
                           run_fn=quick_run, map_info_fn=fake_map_info)
    assert timing["interrupted"] and any("interrupted" in line for line in log)
    rows = read_csv(spec.out / "runs.csv")
    assert 3 <= len(rows) < 20 and {r["outcome"] for r in rows} == {"reached"}
