"""Runs of `stacktamp run` side by side: worker processes here, or Ray tasks on a cluster.

    jobs = [RunJob(Path("scenarios/default.yaml"), seed, options) for seed in range(10)]
    for job, entry in run_jobs(jobs, workers=2):
        ...                                   # in the order the runs end

Each run is independent and seeded (`RunOptions.seed`), so a run gives the same record in a
worker as in this process (the learned model computes on one torch thread either way,
`planner.refinement.effect_models`); only the order in which the runs end differs. The records come
back to this process, which alone writes them (`planner.commands.bench_run`).
"""

from __future__ import annotations

import multiprocessing
import os
import threading
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path

from planner.execution.run_records import RunOptions

__all__ = ["RunJob", "run_jobs"]


@dataclass(frozen=True)
class RunJob:
    """One run of a scenario file under `options` (its seed among them)."""

    scenario_path: Path
    options: RunOptions
    repeat: int = 0
    """Which repetition of the same run (a soak repeats one run in one process)."""


def run_one(job: RunJob, record: Callable) -> dict:
    """The record (`record(result)`) of `job`'s run, in this process, with the process's
    peak resident memory during the run and its open files after it (`process`): a soak
    over many runs shows whether either grows."""
    from planner.execution.executive import run_scenario
    from planner.execution.process_memory import release_free_memory
    from planner.scenario.loading import load_scenario
    from robot.renderers import close_kept_renderers

    with MemorySampler() as memory:
        entry = record(run_scenario(load_scenario(job.scenario_path), job.options))
    close_kept_renderers()  # the next run renders other models
    release_free_memory()
    return entry | {"process": {"peak_rss_mb": round(memory.peak_mb, 1),
                                "open_files": _open_files(), "pid": os.getpid()}}


class MemorySampler:
    """The peak resident set size of this process while the block runs, sampled every
    `every_s` from /proc (0 where /proc is missing)."""

    def __init__(self, every_s: float = 0.1) -> None:
        self.every_s, self.peak_mb = every_s, 0.0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._sample, daemon=True)

    def __enter__(self) -> MemorySampler:
        self.peak_mb = _rss_mb()
        self._thread.start()
        return self

    def __exit__(self, *_) -> None:
        self._stop.set()
        self._thread.join()
        self.peak_mb = max(self.peak_mb, _rss_mb())

    def _sample(self) -> None:
        while not self._stop.wait(self.every_s):
            self.peak_mb = max(self.peak_mb, _rss_mb())


def _rss_mb() -> float:
    try:
        pages = int(Path("/proc/self/statm").read_text().split()[1])
    except (OSError, IndexError, ValueError):
        return 0.0
    return pages * os.sysconf("SC_PAGE_SIZE") / 2**20


def _open_files() -> int | None:
    try:
        return len(os.listdir("/proc/self/fd"))
    except OSError:
        return None


def _share_cpus(workers: int) -> None:
    """A worker's share of this machine's CPUs for its simulation threads; on Linux the
    worker ends with the process that started it."""
    from prediction.push.simulate import SIMULATION_THREADS_VARIABLE, simulation_threads

    os.environ[SIMULATION_THREADS_VARIABLE] = str(max(1, simulation_threads() // workers))
    _end_with_parent()


def _end_with_parent() -> None:
    """Asks Linux to stop this process when its parent dies: a `bench run` that is killed
    (SIGTERM, SIGKILL) would otherwise leave its workers running their runs to the end,
    for nothing, since only the parent writes records."""
    import ctypes
    import signal
    import sys

    if not sys.platform.startswith("linux"):
        return
    libc = ctypes.CDLL(None, use_errno=True)
    pr_set_pdeathsig = 1
    libc.prctl(pr_set_pdeathsig, int(signal.SIGTERM))
    if os.getppid() == 1:  # the parent died before the request: end now
        os._exit(1)


def _work(arguments: tuple[RunJob, Callable]) -> tuple[RunJob, dict]:
    job, record = arguments
    return job, run_one(job, record)


def run_jobs(jobs: Sequence[RunJob], record: Callable, workers: int = 1,
             ray_address: str | None = None) -> Iterator[tuple[RunJob, dict]]:
    """(job, record) for each of `jobs` as its run ends: one after another in this process
    (`workers` 1), in `workers` local processes, or as Ray tasks (`ray_address`, as
    `stacktamp datagen push` takes it; "local" starts an instance of `workers` CPUs).
    `record` must be a module-level function (it travels to the workers)."""
    if ray_address is not None:
        yield from _ray_runs(jobs, record, ray_address, workers)
        return
    if workers == 1 or len(jobs) <= 1:
        for job in jobs:
            yield job, run_one(job, record)
        return
    # spawn: a fresh interpreter per worker, nothing inherited from this one's threads; an
    # executor's workers (unlike a Pool's daemons) may start the planner's child process
    context = multiprocessing.get_context("spawn")
    workers = min(workers, len(jobs))
    with ProcessPoolExecutor(workers, mp_context=context, initializer=_share_cpus,
                             initargs=(workers,)) as pool:
        futures = [pool.submit(_work, (job, record)) for job in jobs]
        for future in as_completed(futures):
            yield future.result()


def _ray_runs(jobs: Sequence[RunJob], record: Callable, address: str,
              local_cpus: int) -> Iterator[tuple[RunJob, dict]]:
    """One Ray task per run; the records come back here."""
    from prediction.push.shards import check_ray_address, ray_session

    check_ray_address(address)
    if not jobs:
        return
    with ray_session(address, local_cpus) as ray:
        task = ray.remote(_work)
        running = [task.remote((job, record)) for job in jobs]
        while running:
            ready, running = ray.wait(running, num_returns=1)
            yield ray.get(ready[0])
