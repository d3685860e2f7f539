"""DSMC of the spatially homogeneous gas of rough inelastic disks (2D) or spheres (3D).

The sampler simulates the Enskog-Boltzmann equation of a homogeneous gas (the setting of the
mean-field Eq. (1) of Grasselli, Bossis & Morini and of Herbst et al.'s models A-E): ``N``
particles with translational velocities ``v`` (m/s) and angular velocities ``w`` (rad/s),
colliding with the rules of :func:`granmf.collide`, optionally driven by a white-noise
thermostat on the translational velocities.

Collision rate (simulated time is physical time)
    A pair ``(i, j)`` collides at the Enskog rate ``lambda_ij = kappa |g_ij| / (N - 1)`` with
    ``g_ij = v_i - v_j`` and ``kappa = n sigma^(d-1) g2(phi) k_d``: ``n`` the number density
    (``phi / (pi a^2)`` in 2D, ``phi / (4/3 pi a^3)`` in 3D), ``sigma = 2a`` the diameter,
    ``g2`` the contact value of the pair correlation (Henderson in 2D, Carnahan-Starling in 3D,
    :func:`granmf.models.pair_correlation`)
    and ``k_d = int dn Theta(-g.n) |g.n| / |g|`` = 2 (2D), pi (3D).  Each particle thus
    collides at ``nu = kappa <|g|>`` per second, i.e. ``nu = 2 n sigma g2 sqrt(pi T_tr/m)``
    for 2D Maxwellian disks (:func:`enskog_collision_frequency`).

Algorithm (Babovsky's disjoint pairing with a rigorous majorant; exact in expectation)
    Each step pairs all particles into ``N // 2`` disjoint candidate pairs, draws the normal
    ``n`` of each pair from the collision kernel ``Theta(-g.n) |g.n|`` (so no candidate is
    wasted on a receding or grazing normal) and accepts the pair with probability
    ``|g| / g_max``, where ``g_max = 2 max_i |v_i|`` (the total momentum is zero) bounds
    every ``|g_ij|`` -- never a truncated probability.  The
    step lasts ``dt = f_pair / (kappa g_max)``, ``f_pair = 2 (N // 2) / N`` the fraction of
    particles paired, so the expected number of collisions of a pair per unit time is exactly
    ``lambda_ij``.  The acceptance rate is ``<|g|> / g_max`` (about 0.19 for ``N = 1e5``
    Maxwellian disks; see ``docs/dsmc.md`` for what bounds the throughput).
    The pairing is a fresh random affine permutation ``k -> (a k + b) mod P`` (``P >= N``
    prime, cycle-walked into ``[0, N)``) of the storage positions at every step, the pairs
    are ``(order[k], order[k + N//2])``, so a step costs no sort; ``pairing="random"`` uses
    a full ``jax.random.permutation`` instead (slow, for cross-checks).
    The acceptance is the time-step criterion, not wasted work: a higher acceptance at the
    same cost per step means a longer step (see ``docs/dsmc.md``, "kernel bands").

Implementation (speed; see ``docs/dsmc.md``)
    Inside a jitted chunk the state is a tuple of component arrays (structure of arrays) and
    the collision is :func:`granmf.collision.collide_components`, the component form that
    :func:`granmf.collide` itself uses; only the accepted pairs are gathered and collided
    (:func:`_collide_accepted`, exact); only the velocities are gathered for the
    acceptance test, the state keeps its storage order.  The random numbers of a step come from one
    threefry call (a 64-bit seed and the pairing) and a counter-based SplitMix64 stream
    (:func:`splitmix64`) evaluated inside the loops that use them; thermostat kicks from
    the three-point law of weak order-2 schemes (:func:`three_point`).

Thermostat
    After the collisions of a step each velocity component receives an independent kick of
    variance ``H dt / m`` whose first five moments are the Gaussian's (rescaled by
    ``sqrt(N/(N-1))``, then the mean velocity -- the mean kick, up to rounding -- removed,
    so total momentum stays zero and
    ``d T_tr/dt = H`` exactly in the mean): the ``H`` of Eq. (1), power ``(d/2) H`` per
    particle.  ``H = 0`` is free cooling.

Temperatures follow the package conventions (per degree of freedom, joules): 2D
``T_tr = m <v_x^2 + v_y^2> / 2``, ``T_rot = I <w^2>``; 3D ``T_tr = m <|v|^2> / 3``,
``T_rot = I <|w|^2> / 3``; ``I = q m a^2``.

References: G. A. Bird, *Molecular Gas Dynamics and the Direct Simulation of Gas Flows*
(1994); H. Babovsky, Math. Methods Appl. Sci. 8, 223 (1986); J. M. Montanero and A. Santos,
Granular Matter 2, 53 (2000) (white-noise thermostat in DSMC); O. Herbst, P. Mueller,
M. Otto, A. Zippelius, Phys. Rev. E 70, 051313 (2004) (models A-E).
"""

from __future__ import annotations

import math
from functools import partial

import numpy as np

from .._jax import jax, jnp
from ..params import ParameterError
from ._checkpoint import run_chunked
from .diagnostics import balance_ratio, collision_rates
from .gas import (
    GasParams,
    GasState,
    HomogeneousGas,
    as_key,
    check_n,
    enskog_collision_frequency,
    init,
)
from .homogeneous_result import HIST_RANGE, HISTS, SERIES, DSMCResult
from .kernel import advance, moments_c, start, step

__all__ = [
    "DSMCResult",
    "GasState",
    "HomogeneousGas",
    "balance_ratio",
    "collision_rates",
    "enskog_collision_frequency",
    "init",
    "run_homogeneous",
    "step",
]


def _histograms(c, accepted, gamma, gamma12, par: GasParams, bins: int):
    """Counts of ``v_i / sqrt(T_tr/m)``, ``w / sqrt(T_rot/I)`` (``c`` the component tuple)
    and of the accepted impact angles ``gamma``, ``gamma12`` (``bins`` bins on ``[-5, 5]``
    and ``[pi/2, pi]``)."""
    mom = moments_c(c, par)[0]
    T_tr, T_rot = mom["T_tr"], mom["T_rot"]
    vs = jnp.stack(c[: par.dim]).ravel() / jnp.sqrt(T_tr / par.mass)
    ws = jnp.stack(c[par.dim :]).ravel() / jnp.sqrt(jnp.where(T_rot > 0, T_rot, 1.0) / par.inertia)
    r = (-HIST_RANGE, HIST_RANGE)
    weights = accepted.astype(float)
    ang = (0.5 * math.pi, math.pi)
    return {
        "hist_v": jnp.histogram(vs, bins=bins, range=r)[0],
        "hist_w": jnp.histogram(ws, bins=bins, range=r)[0],
        "hist_gamma": jnp.histogram(gamma, bins=bins, range=ang, weights=weights)[0],
        "hist_gamma12": jnp.histogram(gamma12, bins=bins, range=ang, weights=weights)[0],
    }


def _chunk(par: GasParams, x, key, time, *, steps: int, bins: int):
    """``steps`` DSMC steps of one gas: the per-step records and the end-of-chunk histograms
    (impact angles of the chunk's last step).  Inside the chunk the state is a tuple of
    component arrays (structure of arrays)."""

    def body(carry, _):
        carry, record, _ = advance(carry, par)
        return carry, record

    c, v2max = start(x)
    carry, series = jax.lax.scan(body, (c, key, time, v2max), None, length=steps - 1)
    (c, key, time, _), last, pair_info = advance(carry, par)
    series = {k: jnp.concatenate([series[k], last[k][None]]) for k in series}
    return jnp.stack(c, axis=-1), key, time, series, _histograms(c, *pair_info, par, bins)


@partial(jax.jit, static_argnums=(4, 5))
def _jit_chunk(par: GasParams, x, key, time, steps, bins):
    """The chunk of every replica (vmapped over the leading axis of ``x``, ``key``, ``time``).

    A single replica is not vmapped: a vmapped ``while_loop`` (the collision batches)
    selects between the old and the new carry -- the whole state -- at every iteration.
    """
    f = partial(_chunk, par, steps=steps, bins=bins)
    if x.shape[0] == 1:
        return jax.tree_util.tree_map(lambda a: a[None], f(x[0], key[0], time[0]))
    return jax.vmap(f)(x, key, time)


def run_homogeneous(
    gas: HomogeneousGas,
    n: int,
    steps: int,
    *,
    key=0,
    T_tr=None,
    T_rot=None,
    replicas: int = 1,
    chunk: int = 1000,
    bins: int = 60,
    checkpoint=None,
    progress=None,
) -> DSMCResult:
    """Run the homogeneous DSMC for ``steps`` steps of ``n`` particles.

    Parameters
    ----------
    gas:
        :class:`HomogeneousGas` (material, rule, packing, driving).
    n:
        Number of simulated particles (``>= 2``).
    steps:
        Number of DSMC steps (each particle is paired once per step, ~0.2 collisions).
    key:
        ``jax.random`` key or int seed; the same key gives the same numbers.
    T_tr, T_rot:
        Initial temperatures (J), see :func:`init`.
    replicas:
        Independent gases simulated side by side (vmapped), e.g. for error bars of a
        transient.
    chunk:
        Steps per jitted chunk (the unit of progress, checkpoints and histogram samples).
    bins:
        Histogram bins.
    checkpoint:
        Path of an ``.npz`` checkpoint written atomically after every chunk; an existing
        checkpoint of the same run is resumed (identical numbers to an uninterrupted run).
    progress:
        tqdm bar: ``None`` on a terminal only, ``True``/``False`` forced.

    Returns a :class:`DSMCResult`.  Ctrl-C stops after the last completed chunk and returns
    what was computed (``interrupted=True``), with the checkpoint saved.
    """
    n = check_n(n)
    for name, value in (("steps", steps), ("replicas", replicas), ("chunk", chunk), ("bins", bins)):
        if isinstance(value, bool) or not float(value).is_integer() or value < 1:
            raise ParameterError(name, value, "an integer >= 1")
    steps, replicas, chunk, bins = int(steps), int(replicas), int(chunk), int(bins)
    chunk = min(chunk, steps)
    if steps % chunk:
        raise ParameterError("steps", steps, f"a multiple of chunk={chunk}")
    key = as_key(key)
    keys = jax.random.split(key, replicas)
    states = [init(gas, n, k, T_tr=T_tr, T_rot=T_rot) for k in keys]
    state0 = GasState(
        x=jnp.stack([s.x for s in states]),
        key=jnp.stack([s.key for s in states]),
        time=jnp.zeros(replicas),
    )
    par = gas.kernel_params()

    def step_chunk(state, i):
        x, k, t, series, hists = _jit_chunk(par, state.x, state.key, state.time, chunk, bins)
        out = {**{s: series[s].T for s in SERIES}, **{h: hists[h].sum(axis=0) for h in HISTS}}
        return GasState(x=x, key=k, time=t), out

    meta = {
        "gas": repr(gas),
        "n": n,
        "steps_per_chunk": chunk,
        "replicas": replicas,
        "bins": bins,
        "key": np.asarray(
            jax.random.key_data(key)
            if jax.dtypes.issubdtype(key.dtype, jax.dtypes.prng_key)
            else key
        ).tolist(),
        "T_tr": T_tr,
        "T_rot": T_rot,
    }
    res = run_chunked(
        step_chunk,
        state0,
        steps // chunk,
        checkpoint=checkpoint,
        meta=meta,
        progress=progress,
        desc=f"dsmc {gas.rule}",
        postfix=lambda out: {
            "T_tr/T_rot": f"{out['T_tr'][-1].mean() / out['T_rot'][-1].mean():.3g}"
        },
    )
    if res.completed == 0:
        series = {s: np.zeros((0, replicas)) for s in SERIES}
        hists = {h: np.zeros(bins) for h in HISTS}
    else:
        series = {s: res.outputs[s].reshape(-1, replicas) for s in SERIES}
        hists = {h: res.outputs[h].sum(axis=0) for h in HISTS}
    return DSMCResult(
        gas=gas, n=n, series=series, hists=hists, state=res.state, interrupted=res.interrupted
    )
