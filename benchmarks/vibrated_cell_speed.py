"""Speed of the vibrated-cell DSMC (granmf.dsmc.cell): throughput and the Table 1 timings.

    python benchmarks/vibrated_cell_speed.py            # throughput + one --quick case
    python benchmarks/vibrated_cell_speed.py --full     # + the full ten-run table

Prints, for n_sim = 1200, 2400, 4800 simulation particles, the time per step and the
particle-steps per second (compile excluded), then the wall time of ``granmf table1 --quick
--run 3`` (compile included) and, with ``--full``, of the whole default table.  No baseline
is timed: there is no other implementation of this simulation to compare with (the
homogeneous sampler's benchmark compares against numpy).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import time

from granmf._jax import jax
from granmf.cli import main
from granmf.dsmc.cell import run
from granmf.experiment import paper_cell


def throughput(n_sim: int) -> tuple[float, float]:
    """(seconds per step, particle-steps per second) of run 3 of Table 1."""
    kw = {"n_sim": n_sim, "transient": 0.0, "n_batches": 2}
    run(paper_cell(24), 3e-3, 15.0, jax.random.key(0), duration=0.3, **kw)  # compile
    t0 = time.perf_counter()
    res = run(paper_cell(24), 3e-3, 15.0, jax.random.key(0), duration=4.0, **kw)
    elapsed = time.perf_counter() - t0
    steps = res.params["duration"] / res.params["dt"]
    return elapsed / steps, n_sim * steps / elapsed


def timed_cli(argv) -> float:
    t0 = time.perf_counter()
    with contextlib.redirect_stdout(io.StringIO()):
        assert main(argv) == 0
    return time.perf_counter() - t0


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--full", action="store_true", help="also time the full table")
    args = parser.parse_args()
    for n in (1200, 2400, 4800):
        per_step, rate = throughput(n)
        print(f"n_sim = {n:5d}: {per_step * 1e3:6.3f} ms/step, {rate:.3g} particle-steps/s")
    jax.clear_caches()
    print(f"granmf table1 --quick --run 3: {timed_cli(['table1', '--quick', '--run', '3']):.1f} s")
    if args.full:
        print(f"granmf table1 (all ten runs): {timed_cli(['table1']) / 60:.1f} min")
