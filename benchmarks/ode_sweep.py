"""Benchmark: 10,000 parameter sets of Eq. (1) integrated to the driven steady state.

granmf's :func:`granmf.meanfield.sweep` (jit + vmap, sharded over the JAX devices; the first
call's compile time is reported separately) against a Python loop of
``scipy.integrate.solve_ivp`` on the *same* problem: the same reduced log-variables system
(``docs/meanfield.md``), the same coefficients (``granmf.models.coefficient_kernel``, scalar
``math`` path), an explicit 5(4) Runge-Kutta pair (RK45 vs Tsit5) at the same ``rtol``/``atol``,
and the same stopping rule (every rate per collision time below ``steady_tol``, as a terminal
event).  The loop is timed on a subset and extrapolated linearly (it is a loop of identical,
independent solves) unless ``--full``.

    python benchmarks/ode_sweep.py [--n 10000] [--model D] [--subset 300] [--full]
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
from scipy.integrate import solve_ivp

from granmf import Material
from granmf._jax import jax
from granmf.meanfield import MeanFieldParams, sweep
from granmf.models import coefficient_kernel, collision_prefactor

RTOL, ATOL, STEADY_TOL = 1e-8, 1e-10, 1e-7
T0 = (1e-7, 0.0)  # J: a cold start without rotation


def parameter_sets(n, seed=0):
    rng = np.random.default_rng(seed)
    return {
        "e": rng.uniform(0.5, 0.95, n),
        "beta0": rng.uniform(-0.8, 0.9, n),
        "mu": rng.uniform(0.05, 1.0, n),
        "phi": rng.uniform(0.05, 0.4, n),
        "drive": 10.0 ** rng.uniform(-5.0, -3.0, n),  # J/s
    }


def run_granmf(model, sets):
    params = MeanFieldParams(Material(sets["e"], sets["beta0"], sets["mu"]), phi=sets["phi"])
    return sweep(
        model, params, T0, drive=sets["drive"], rtol=RTOL, atol=ATOL, steady_tol=STEADY_TOL
    )


def solve_one(model, e, beta0, mu, phi, drive, q=0.5, radius=3e-3, mass=4.6e-4):
    """One set with solve_ivp: the reduced system with T_unit = (H/G)^{2/3} (h = 1)."""
    kernel = coefficient_kernel(model, dim=2)
    G = collision_prefactor(phi, radius=radius, mass=mass, dim=2)
    T_unit = (drive / G) ** (2.0 / 3.0)

    def rhs(s, y):
        x, r = y
        A, B, Bp, C = kernel(e, beta0, mu, q, max(r, 0.0))
        g, heat = math.exp(0.5 * x), math.exp(-x)
        cooling = A - B * r
        return [heat - g * cooling, g * (2.0 * (Bp - C * r) + r * cooling) - r * heat]

    def settled(s, y):
        f = rhs(s, y)
        return max(abs(f[0]), abs(f[1])) * math.exp(-0.5 * y[0]) - STEADY_TOL

    settled.terminal, settled.direction = True, -1
    y0 = [math.log(T0[0] / T_unit), T0[1] / T0[0]]
    sol = solve_ivp(rhs, (0.0, 1e15), y0, method="RK45", rtol=RTOL, atol=ATOL, events=settled)
    if sol.status != 1:
        raise RuntimeError(f"solve_ivp did not reach the steady state: {sol.message}")
    return T_unit * math.exp(sol.y[0, -1]), sol.y[1, -1] * T_unit * math.exp(sol.y[0, -1])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=10_000)
    parser.add_argument("--model", default="D")
    parser.add_argument("--subset", type=int, default=300, help="loop sets timed")
    parser.add_argument("--full", action="store_true", help="time the whole loop")
    args = parser.parse_args()
    sets = parameter_sets(args.n)
    print(
        f"{args.n} parameter sets, model {args.model}, rtol={RTOL:g} atol={ATOL:g} "
        f"steady_tol={STEADY_TOL:g}, JAX devices: {len(jax.devices())}"
    )

    t = time.perf_counter()
    first = run_granmf(args.model, sets)
    t_first = time.perf_counter() - t
    t = time.perf_counter()
    result = run_granmf(args.model, sets)
    t_run = time.perf_counter() - t
    assert result.success.all()
    print(
        f"granmf sweep: compile {t_first - t_run:.2f} s (first call {t_first:.2f} s), "
        f"run {t_run:.3f} s; steps per set mean {result.num_steps.mean():.0f}, "
        f"max {result.num_steps.max()}"
    )
    np.testing.assert_array_equal(first.T_tr, result.T_tr)

    m = args.n if args.full else min(args.subset, args.n)
    t = time.perf_counter()
    loop = [
        solve_one(args.model, *(sets[k][i] for k in ("e", "beta0", "mu", "phi", "drive")))
        for i in range(m)
    ]
    t_loop = time.perf_counter() - t
    t_loop_all = t_loop * args.n / m
    how = "timed in full" if m == args.n else f"{m} sets timed, extrapolated x{args.n / m:g}"
    print(f"solve_ivp loop: {t_loop_all:.1f} s ({how}; {1e3 * t_loop / m:.2f} ms per set)")
    T_loop = np.array([v[0] for v in loop])
    ratio_loop = np.array([v[0] / v[1] for v in loop])
    dev_T = np.max(np.abs(result.T_tr[:m] / T_loop - 1))
    dev_r = np.max(np.abs(result.ratio[:m] / ratio_loop - 1))
    print(
        f"agreement on the timed sets: max relative difference T_tr {dev_T:.1e}, "
        f"T_tr/T_rot {dev_r:.1e}"
    )
    print(f"speed-up granmf vs loop (after compile): {t_loop_all / t_run:.0f}x")


if __name__ == "__main__":
    main()
