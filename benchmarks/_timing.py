"""Shared helpers of the benchmarks: one-core pinning, best-of timing, whole-process timing.

Import this module *before* JAX (``pin_one_core`` sets ``XLA_FLAGS``, read when JAX starts).
"""

from __future__ import annotations

import os
import resource
import subprocess
import sys
import time
from pathlib import Path

SRC = str(Path(__file__).resolve().parents[1] / "src")
ONE_THREAD_XLA = "--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1"


def pin_one_core() -> int:
    """Pin this process (and its children) to one CPU, one XLA/BLAS thread; return the CPU."""
    flags = os.environ.get("XLA_FLAGS", "")
    if "intra_op_parallelism_threads" not in flags:
        os.environ["XLA_FLAGS"] = f"{flags} {ONE_THREAD_XLA}".strip()
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    cpu = sorted(os.sched_getaffinity(0))[-1]
    os.sched_setaffinity(0, {cpu})
    return cpu


def machine_note() -> str:
    """CPUs and the load average at the time of the measurement (the machine may be shared)."""
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    return f"{os.cpu_count()} CPUs, load average {load} (shared machine: timings are noisy)"


def best_of(fn, repeat: int):
    """(wall s, CPU s, result) of the call of ``fn()`` with the least CPU time of ``repeat``.

    CPU time (this process, all threads) is the figure to compare on a shared machine: with
    the process pinned to one core it is the work done, where wall time adds the waits for
    other jobs.  Both are returned.
    """
    best = (float("inf"), float("inf"), None)
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        res = fn()
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        if cpu < best[1]:
            best = (wall, cpu, res)
    return best


def time_process(argv, *, env=None, repeat: int = 1) -> tuple[float, float, str]:
    """Whole-process timing as a user sees it: (best wall s, its CPU s, its stdout).

    ``argv`` runs with ``PYTHONPATH`` pointing at this checkout's ``src``; CPU time is user +
    system of the child (a second figure that is less sensitive to other jobs' load).
    """
    env = {**os.environ, **(env or {})}
    env["PYTHONPATH"] = SRC + os.pathsep + env.get("PYTHONPATH", "")
    best = (float("inf"), 0.0, "")
    for _ in range(repeat):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        out = subprocess.run(argv, env=env, capture_output=True, text=True, check=True)
        wall = time.perf_counter() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        if wall < best[0]:
            best = (wall, cpu, out.stdout)
    return best


def python_argv(code: str) -> list[str]:
    """``argv`` running ``code`` in a fresh interpreter (for :func:`time_process`)."""
    return [sys.executable, "-c", code]
