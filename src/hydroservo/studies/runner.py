"""Run a study on a Dask cluster: a LocalCluster (processes, one per core, loopback
TCP) by default, or an existing scheduler -- the same code path either way.

Exactly-once: every point has a stable id (hash of its inputs); points already in
the output are skipped; each task is keyed by its point id, so the scheduler runs
a task again on another worker when its worker dies (distributed's
``allowed-failures``), and the client writes each id once.

A point's own failure (invalid geometry, a solver failure) is a result: ``evaluate_point``
returns it as a row with status "error".  An exception out of the future is the
infrastructure's (a worker killed past ``allowed-failures``, every worker lost at once and
the scattered payload with them, a cancelled task): it is never written.  The client
scatters the payload again if it was lost and resubmits the point under a new key, up to
:data:`MAX_ATTEMPTS` times; a point still lost then is left out of the output (the summary's
``lost``), so the next run of the same study evaluates it.

Several runs on one client: each run's keys are its own.  The payload is scattered
with ``hash=False`` (a fresh key, not one derived from the data) and every task key
carries a per-run token.  With data-derived keys a second run of the same study
re-used the first run's keys: the first run's release of its payload and tasks
(a message on the client's batched stream) could reach the scheduler after the
second run had registered the same keys (``update_data`` travels on another
comm), so the scheduler forgot the payload under the second run's tasks and
cancelled them ("lost dependencies"), or handed back the first run's results.
"""

from __future__ import annotations

import os
import time
import uuid
from dataclasses import dataclass, field
from typing import Callable

from hydroservo.studies.evaluate import evaluate_point, payload
from hydroservo.studies.spec import Study, point_id
from hydroservo.studies.store import ResultWriter, finished_ids


#: submissions of one point before the client gives up on the infrastructure for this run
MAX_ATTEMPTS = 4


@dataclass
class RunSummary:
    output: str
    total: int
    skipped: int
    evaluated: int = 0
    ok: int = 0
    failed: int = 0
    lost: int = 0  # points the infrastructure lost MAX_ATTEMPTS times: not written, evaluated by the next run
    resubmitted: int = 0
    wall_time: float = 0.0
    workers: int = 0
    scheduler: str = ""
    errors: dict[str, str] = field(default_factory=dict)  # first few: point_id -> message

    def to_json(self) -> dict:
        return {"output": self.output, "total": self.total, "skipped": self.skipped, "evaluated": self.evaluated,
                "ok": self.ok, "failed": self.failed, "lost": self.lost, "resubmitted": self.resubmitted, "wall_time": self.wall_time, "workers": self.workers,
                "scheduler": self.scheduler, "points_per_second": self.evaluated / self.wall_time if self.wall_time else None,
                "errors": self.errors}


def local_cluster(workers: int | None = None):
    """A LocalCluster of worker processes (one thread each) on loopback TCP only."""
    import tempfile

    from distributed import LocalCluster

    n = workers or os.cpu_count() or 1
    # the workers' scratch space in a folder of this cluster's own (Dask's default is one fixed
    # folder in the shared temporary directory), removed with the cluster
    scratch = tempfile.TemporaryDirectory(prefix="hydroservo-dask-")
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1", protocol="tcp",
                           dashboard_address=None, silence_logs=50, local_directory=scratch.name)
    cluster._hydroservo_scratch = scratch  # lives as long as the cluster; cleaned up when it is collected
    close = cluster.close

    def close_and_clean(*args, **kwargs):
        try:
            return close(*args, **kwargs)
        finally:
            scratch.cleanup()

    cluster.close = close_and_clean
    return cluster


class StudyClient:
    """Context manager yielding a distributed Client: local cluster or ``scheduler`` address."""

    def __init__(self, scheduler: str | None = None, workers: int | None = None):
        self.scheduler, self.workers = scheduler, workers
        self.cluster = None
        self.client = None

    def __enter__(self):
        from distributed import Client

        from hydroservo.errors import InputError

        if self.scheduler:
            try:
                self.client = Client(self.scheduler, timeout="10s")
            except (OSError, TimeoutError) as exc:
                raise InputError("--scheduler", self.scheduler, f"no Dask scheduler answers there ({exc})") from None
        else:
            self.cluster = local_cluster(self.workers)
            self.client = __import__("distributed").Client(self.cluster)
        return self.client

    def __exit__(self, *exc):
        if self.client is not None:
            self.client.close()
        if self.cluster is not None:
            self.cluster.close()
        return False


def run_study(study: Study, output: str, *, scheduler: str | None = None, workers: int | None = None,
              client=None, chunk_size: int = 50, flush_seconds: float = 5.0,
              progress: Callable[[int, int, object], None] | None = None) -> RunSummary:
    """Evaluate every point of ``study`` not yet in ``output``; stream rows to Parquet in chunks.

    ``progress(done, todo, client)`` is called after each finished point."""
    writer = ResultWriter(output, study.metadata())
    pts = study.points()
    done_ids = finished_ids(output)
    todo = [(point_id(p), p) for p in pts if point_id(p) not in done_ids]
    summary = RunSummary(output=str(output), total=len(pts), skipped=len(pts) - len(todo))
    if not todo:
        return summary
    if client is None:
        with StudyClient(scheduler, workers) as c:
            return _run(study, c, todo, writer, summary, chunk_size, flush_seconds, progress)
    return _run(study, client, todo, writer, summary, chunk_size, flush_seconds, progress)


def _run(study, client, todo, writer, summary, chunk_size, flush_seconds, progress) -> RunSummary:
    from distributed import as_completed

    summary.workers = len(client.scheduler_info().get("workers", {}))
    summary.scheduler = client.scheduler.address
    # one future for the whole payload (scattering the dict itself would scatter each value),
    # under a key of this run only
    [pl] = client.scatter([payload(study)], broadcast=True, hash=False)
    run_token = uuid.uuid4().hex[:12]
    t0 = time.perf_counter()
    futures = {client.submit(evaluate_point, pl, p, pid, key=f"hydroservo-point-{run_token}-{pid}"): (pid, p)
               for pid, p in todo}
    attempts = {pid: 1 for pid, _ in todo}
    buf: list[dict] = []
    written: set[str] = set()
    last_flush = time.monotonic()
    stream = as_completed(futures)
    try:
        for fut in stream:
            pid, p = futures.pop(fut)
            try:
                row = fut.result()
            except Exception as exc:  # noqa: BLE001 - the infrastructure's, not the point's (module docstring)
                fut.release()
                if attempts[pid] >= MAX_ATTEMPTS:
                    summary.lost += 1
                    if len(summary.errors) < 10:
                        summary.errors[pid] = f"not evaluated (workers lost {MAX_ATTEMPTS} times): {type(exc).__name__}: {exc}"
                    continue
                attempts[pid] += 1
                summary.resubmitted += 1
                if pl.status != "finished":  # the payload was lost with the workers that held it
                    pl.release()
                    [pl] = client.scatter([payload(study)], broadcast=True, hash=False)
                nf = client.submit(evaluate_point, pl, p, pid, key=f"hydroservo-point-{run_token}-{pid}-{attempts[pid]}")
                futures[nf] = (pid, p)
                stream.add(nf)
                continue
            if row["point_id"] in written:
                continue
            written.add(row["point_id"])
            buf.append(row)
            summary.evaluated += 1
            if row["status"] == "ok":
                summary.ok += 1
            else:
                summary.failed += 1
                if len(summary.errors) < 10:
                    summary.errors[pid] = row["error"]
            if len(buf) >= chunk_size or time.monotonic() - last_flush > flush_seconds:
                writer.write(buf)
                buf, last_flush = [], time.monotonic()
            if progress is not None:
                progress(summary.evaluated, len(todo), client)
    finally:
        writer.write(buf)
        for f in futures:
            f.release()
        pl.release()
        summary.wall_time = time.perf_counter() - t0
    return summary


def evaluate_many(client, study: Study, points: list[dict[str, float]]) -> list[dict]:
    """Evaluate ``points`` on the cluster in parallel; rows in the order of ``points``."""
    [pl] = client.scatter([payload(study)], broadcast=True, hash=False)  # see the module docstring
    futs = [client.submit(evaluate_point, pl, p, point_id(p), pure=False) for p in points]
    try:
        return client.gather(futs)
    finally:
        for f in futs:
            f.release()
        pl.release()
