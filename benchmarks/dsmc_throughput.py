"""Throughput of the homogeneous DSMC: accepted collisions per second on one core.

Times :func:`granmf.dsmc.homogeneous.run_homogeneous` (JAX, jitted ``lax.scan``, float64)
and a plain-numpy vectorised sampler of the same physics and the same algorithm (random
disjoint pairs per step, normals from the collision kernel, acceptance ``|g| / g_max``,
white-noise thermostat with ``rng.normal`` kicks -- granmf's three-point kicks have the same
first five moments --, :func:`granmf.collide` on numpy arrays) in the same run, for
N = 1e4, 1e5, 1e6 driven disks with Walton's rule (the paper's material), and prints both
and their ratio.  One core: XLA's intra-op threads are switched off and the process is
pinned to one CPU.  Each sampler is timed ``--repeat`` times (default 3) and the best run is
kept, the same treatment for both (the machine may be shared).

    python benchmarks/dsmc_throughput.py            # N = 1e4, 1e5, 1e6
    python benchmarks/dsmc_throughput.py --quick    # N = 1e4, 1e5
"""

from __future__ import annotations

import argparse
import math
import os
import time

os.environ.setdefault(
    "XLA_FLAGS", "--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1"
)
if hasattr(os, "sched_setaffinity"):
    os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[-1]})

import numpy as np

from granmf import PAPER_MATERIAL, collide
from granmf.dsmc.homogeneous import HomogeneousGas, run_homogeneous

H = 1e-4  # J/s


def numpy_sampler(gas: HomogeneousGas, n: int, steps: int, seed: int = 0):
    """The baseline: the same DSMC step written with numpy (one permutation per step)."""
    rng = np.random.default_rng(seed)
    m = gas.material
    T0 = gas.steady_temperature_guess()
    v = rng.normal(size=(n, 2)) * math.sqrt(T0 / gas.mass)
    v -= v.mean(axis=0)
    w = rng.normal(size=n) * math.sqrt(T0 / gas.inertia)
    accepted = 0
    for _ in range(steps):
        perm = rng.permutation(n)
        i, j = perm[0::2][: n // 2], perm[1::2][: n // 2]
        g = v[i] - v[j]
        gabs = np.sqrt(np.sum(g * g, axis=1))
        g_max = 2.0 * math.sqrt(np.max(np.sum(v * v, axis=1)))
        ghat = g / np.where(gabs > 0, gabs, 1.0)[:, None]
        s = 2.0 * rng.random(n // 2) - 1.0
        c = np.sqrt(1.0 - s * s)
        nrm = -c[:, None] * ghat + s[:, None] * np.stack([-ghat[:, 1], ghat[:, 0]], axis=1)
        acc = rng.random(n // 2) * g_max < gabs
        ia, ja = i[acc], j[acc]
        v1, v2, w1, w2 = collide(
            v[ia], v[ja], w[ia], w[ja], nrm[acc],
            e=m.e, beta0=m.beta0, mu=m.mu, q=m.q, radius=gas.radius, rule=gas.rule,
        )  # fmt: skip
        v[ia], v[ja], w[ia], w[ja] = v1, v2, w1, w2
        dt = 1.0 / (gas.kappa * g_max)
        kick = rng.normal(size=(n, 2))
        v += (kick - kick.mean(axis=0)) * math.sqrt(n / (n - 1) * H * dt / gas.mass)
        accepted += int(acc.sum())
    return accepted


def time_granmf(gas, n, steps, repeat):
    run_homogeneous(gas, n, steps, key=1, chunk=steps)  # compile (same shapes: cached below)
    best = 0.0
    for r in range(repeat):
        t0 = time.perf_counter()
        res = run_homogeneous(gas, n, steps, key=2 + r, chunk=steps)
        best = max(best, int(res.collisions.sum()) / (time.perf_counter() - t0))
    return best, res.acceptance()


def time_numpy(gas, n, steps, repeat):
    best = 0.0
    for r in range(repeat):
        t0 = time.perf_counter()
        accepted = numpy_sampler(gas, n, steps, seed=r)
        best = max(best, accepted / (time.perf_counter() - t0))
    return best


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="N = 1e4 and 1e5 only")
    parser.add_argument("--repeat", type=int, default=3, help="timed runs per sampler (best)")
    args = parser.parse_args(argv)
    gas = HomogeneousGas(PAPER_MATERIAL, rule="walton", drive=H)
    sizes = [(10_000, 2000, 60), (100_000, 400, 12), (1_000_000, 40, 3)]
    if args.quick:
        sizes = sizes[:2]
    print("accepted collisions per second, one core, float64, driven Walton disks")
    print(f"{'N':>9} {'granmf (JAX)':>14} {'numpy':>12} {'ratio':>7} {'acceptance':>11}")
    for n, steps_jax, steps_np in sizes:
        jax_rate, acc = time_granmf(gas, n, steps_jax, args.repeat)
        np_rate = time_numpy(gas, n, steps_np, args.repeat)
        print(f"{n:>9} {jax_rate:>14.3g} {np_rate:>12.3g} {jax_rate / np_rate:>7.1f} {acc:>11.3f}")


if __name__ == "__main__":
    main()
