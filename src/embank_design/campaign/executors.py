"""Run a case function over many cases and yield each outcome as it finishes.

Three back ends with one interface, `outcomes(...) -> iterator of (key, result, error)`:
in-process (workers=0, for debugging), a local process pool (default), and a Dask distributed
cluster (`scheduler="tcp://host:port"`). The case function must be a top-level importable
callable (it is pickled by reference) taking a CaseSpec and returning the §6 result dict.
Workers run single-threaded numba/BLAS: one case per core.

Local workers never outlive the run: each dies with its parent (Linux `PR_SET_PDEATHSIG`, and a
watchdog thread that exits when the parent pid changes, for SIGKILL of the parent or any other
platform), ignores SIGINT (the parent handles Ctrl-C), and the parent terminates them when the
run is interrupted (KeyboardInterrupt, SIGTERM via the CLI) instead of waiting for their cases.
"""

from __future__ import annotations

import ctypes
import multiprocessing
import os
import signal
import sys
import threading
import time
import traceback
import uuid
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed

from embank_design import config

SINGLE_THREAD_ENV = ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS",
                     "MKL_NUM_THREADS")

Outcome = tuple[str, dict | None, str | None]  # (key, result or None, error text or None)


def single_thread_env() -> None:
    """Pin numba/OpenMP/BLAS to one thread (must run before numba is imported to take effect)."""
    for var in SINGLE_THREAD_ENV:
        os.environ[var] = "1"


PR_SET_PDEATHSIG = 1          # linux/prctl.h
WATCHDOG_PERIOD_S = 0.5


def _exit_with_parent(parent_pid: int) -> None:
    """Make this process die when `parent_pid` does (it is re-parented then)."""
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):  # pragma: no cover - exotic libc
            pass

    def watch() -> None:
        while os.getppid() == parent_pid:
            time.sleep(WATCHDOG_PERIOD_S)
        os._exit(1)

    if os.getppid() != parent_pid:   # the parent died before prctl took effect
        os._exit(1)
    threading.Thread(target=watch, name="parent-watchdog", daemon=True).start()


def worker_init(parent_pid: int) -> None:
    """Initializer of a local pool worker: one thread, dies with its parent, leaves SIGINT to it."""
    single_thread_env()
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _exit_with_parent(parent_pid)


def _terminate_workers(pool: ProcessPoolExecutor) -> None:
    """Stop the pool's processes now (their cases are lost; rows written so far are kept)."""
    procs = list((getattr(pool, "_processes", None) or {}).values())  # no public API for this
    for p in procs:
        if p.is_alive():
            p.terminate()
    for p in procs:
        p.join(timeout=5)
        if p.is_alive():
            p.kill()


def run_one(case_fn: Callable[[config.CaseSpec], dict], case: config.CaseSpec) -> dict:
    """The task sent to a worker: one case, single-threaded."""
    single_thread_env()
    return case_fn(case)


def _error_text(exc: BaseException) -> str:
    last = traceback.format_exception_only(type(exc), exc)[-1].strip()
    return last if len(last) < 2000 else last[:2000] + "..."


def outcomes_inline(items: Iterable[tuple[str, config.CaseSpec]], case_fn) -> Iterator[Outcome]:
    """Run in this process, one case after the other (workers=0)."""
    for key, case in items:
        try:
            yield key, case_fn(case), None
        except Exception as exc:  # a failed case is reported, the campaign goes on
            yield key, None, _error_text(exc)


def outcomes_local(items: Iterable[tuple[str, config.CaseSpec]], case_fn,
                   workers: int) -> Iterator[Outcome]:
    """Local process pool ('spawn': fresh interpreters, numba pinned to 1 thread before import)."""
    items = list(items)
    if not items:
        return
    ctx = multiprocessing.get_context("spawn")
    pool = ProcessPoolExecutor(max_workers=max(1, min(workers, len(items))), mp_context=ctx,
                               initializer=worker_init, initargs=(os.getpid(),))
    finished = False
    try:
        futures = {pool.submit(run_one, case_fn, case): key for key, case in items}
        for fut in as_completed(futures):
            try:
                yield futures[fut], fut.result(), None
            except Exception as exc:
                yield futures[fut], None, _error_text(exc)
        finished = True
    finally:
        if not finished:  # interrupted, or the consumer stopped early: do not wait for cases
            _terminate_workers(pool)
        pool.shutdown(wait=finished, cancel_futures=True)


def outcomes_dask(items: Iterable[tuple[str, config.CaseSpec]], case_fn,
                  address: str) -> Iterator[Outcome]:
    """Dask distributed cluster at `address`: one task per case, results as they complete.

    The workers need embank-design installed; start them with one thread each
    (`dask worker ADDRESS --nthreads 1`), as a case is single-threaded.
    """
    try:
        from dask.distributed import Client, as_completed as dask_completed
    except ImportError:  # pragma: no cover - depends on the environment
        raise RuntimeError("scheduler given but dask.distributed is not installed: "
                           "pip install 'embank-design[dask]'") from None
    items = list(items)
    if not items:
        return
    run_id = uuid.uuid4().hex[:8]
    with Client(address, timeout="30s") as client:
        futures = {client.submit(run_one, case_fn, case, key=f"embank-{key}-{run_id}",
                                 pure=False, retries=0): key for key, case in items}
        try:
            for fut in dask_completed(list(futures)):
                try:
                    yield futures[fut], fut.result(), None
                except Exception as exc:
                    yield futures[fut], None, _error_text(exc)
        finally:
            client.cancel(list(futures))


def outcomes(items: Iterable[tuple[str, config.CaseSpec]], case_fn, workers: int | None = None,
             scheduler: str | None = None) -> Iterator[Outcome]:
    """Dispatch: Dask if `scheduler`, in-process if workers == 0, else a local pool of `workers`
    processes (default: the number of CPUs)."""
    if scheduler:
        return outcomes_dask(items, case_fn, scheduler)
    if workers == 0:
        return outcomes_inline(items, case_fn)
    return outcomes_local(items, case_fn, workers or os.cpu_count() or 1)
