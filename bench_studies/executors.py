"""Where the points of a study run: in this process, on a local process pool, or on a Dask cluster.

Every executor takes the ``PointTask``s and calls ``on_done(result)`` in this process as each point finishes
(in completion order; the study orders the results itself), so finished points are cached at once and an
interrupted study loses only the points that were running.  A point that fails inside ``run_point`` comes
back as a failed ``PointResult``; a worker that dies or a task the cluster loses is turned into one here, with
``cache = False`` (such a failure says nothing about the point, so a restart retries it).

Results do not depend on the executor: each point is one deterministic in-process run of its resolved input.
"""
from __future__ import annotations

import sys
import time
from typing import Callable, Iterable, TextIO

from bench_studies.point import PointResult, PointTask, run_point

OnDone = Callable[[PointResult], None]


def _lost(task: PointTask, exc: BaseException, where: str) -> PointResult:
    return PointResult(task.index, task.key, False, error=f"{where}: {type(exc).__name__}: {exc}", cache=False)


def run_serial(tasks: Iterable[PointTask], on_done: OnDone) -> None:
    """One point after the other, in this process."""
    for task in tasks:
        on_done(run_point(task))


def run_pool(tasks: Iterable[PointTask], workers: int, on_done: OnDone) -> None:
    """A local pool of ``workers`` processes (spawned: a fresh interpreter each, no state shared)."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    tasks = list(tasks)
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
        futures = {pool.submit(run_point, t): t for t in tasks}
        try:
            for fut in as_completed(futures):
                try:
                    result = fut.result()
                except Exception as exc:      # noqa: BLE001 -- a dead worker loses its point, not the study
                    result = _lost(futures[fut], exc, "worker process")
                on_done(result)
        except BaseException:
            for fut in futures:
                fut.cancel()
            raise


def run_dask(tasks: Iterable[PointTask], address: str, on_done: OnDone) -> None:
    """The points as tasks of the Dask distributed cluster at ``address`` (``tcp://host:8786``, or a scheduler
    file path).  The workers must run this project's code (the same checkout installed in their Python)."""
    from distributed import Client, as_completed

    tasks = list(tasks)
    kwargs = {"scheduler_file": address} if address.endswith(".json") else {"address": address}
    with Client(timeout="30s", **kwargs) as client:
        futures = client.map(run_point, tasks, key=[f"bench-study-point-{t.key}" for t in tasks], pure=False)
        by_key = {f.key: t for f, t in zip(futures, tasks)}
        try:
            for fut in as_completed(futures):
                try:
                    result = fut.result()
                except Exception as exc:      # noqa: BLE001 -- a lost task loses its point, not the study
                    result = _lost(by_key[fut.key], exc, f"dask task {fut.key}")
                on_done(result)
        except BaseException:
            client.cancel(futures)
            raise


class Progress:
    """A progress line on stderr per finished point: a bar, points done of the total (cached, failed),
    elapsed time and an ETA from the mean wall time of the points computed so far."""

    def __init__(self, total: int, cached: int, stream: TextIO | None = None, width: int = 24):
        self.total, self.cached, self.done, self.failed = total, cached, cached, 0
        self.computed = 0
        self.stream = sys.stderr if stream is None else stream
        self.width = width
        self.t0 = time.perf_counter()

    @staticmethod
    def _clock(s: float) -> str:
        s = int(round(s))
        return f"{s // 3600:d}:{s % 3600 // 60:02d}:{s % 60:02d}"

    def line(self, label: str, result: PointResult) -> str:
        elapsed = time.perf_counter() - self.t0
        remaining = self.total - self.done
        eta = "-" if not self.computed else self._clock(elapsed / self.computed * remaining)
        filled = int(self.width * self.done / max(self.total, 1))
        bar = "#" * filled + "." * (self.width - filled)
        status = "ok" if result.ok else f"FAILED: {result.error}"
        return (f"bench study: [{bar}] {self.done}/{self.total} points ({self.cached} cached, {self.failed} failed)"
                f"  elapsed {self._clock(elapsed)}  ETA {eta}  | {label}: {status} ({result.wall_s:.1f} s)")

    def update(self, label: str, result: PointResult) -> None:
        self.done += 1
        self.computed += 1
        self.failed += 0 if result.ok else 1
        print(self.line(label, result), file=self.stream, flush=True)


__all__ = ["run_serial", "run_pool", "run_dask", "Progress"]
