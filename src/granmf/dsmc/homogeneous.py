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
from ..collision import collide_components, cross_c, dot_c
from ..params import Material, ParameterError
from ._checkpoint import run_chunked
from .diagnostics import balance_ratio, collision_rates
from .gas import (
    GasState,
    HomogeneousGas,
    as_key,
    check_n,
    enskog_collision_frequency,
    init,
)
from .homogeneous_result import HIST_RANGE, HISTS, SERIES, DSMCResult
from .normals import columns, normal_components
from .rng import pair_order, pair_uniforms, ranks, splitmix64, three_point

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


def _moments(x, gas):
    """``{T_tr, T_rot, v4 = <|v|^4>, w4 = <|w|^4>, vw = <|v|^2 |w|^2>}`` of a state (SI)."""
    return _moments_c(columns(x), gas)[0]


def _moments_c(c, gas):
    """:func:`_moments` of the component tuple ``c``, and ``max |v_i|^2``."""
    v2 = dot_c(c[: gas.dim], c[: gas.dim])
    w2 = dot_c(c[gas.dim :], c[gas.dim :])
    # one pass over the state: a variadic reduction of the five sums and the maximum
    zero = jnp.zeros((), v2.dtype)
    *sums, v2max = jax.lax.reduce(
        (v2, w2, v2 * v2, w2 * w2, v2 * w2, v2),
        (zero,) * 5 + (jnp.asarray(-jnp.inf, v2.dtype),),
        lambda a, b: (*(x + y for x, y in zip(a[:5], b[:5], strict=True)), jnp.maximum(a[5], b[5])),
        (v2.ndim - 1,),
    )
    v2m, w2m, v4, w4, vw = (x / v2.shape[-1] for x in sums)
    moments = {
        "T_tr": gas.mass * v2m / gas.dim,
        "T_rot": gas.inertia * w2m / (1 if gas.dim == 2 else 3),
        "v4": v4,
        "w4": w4,
        "vw": vw,
    }
    return moments, v2max


def _collide_accepted(c, accepted, order, seed, consts, gas: HomogeneousGas):
    """Collide the accepted pairs ``(order[k], order[k + N//2])`` of the component tuple
    ``c`` (exact).

    The accepted pairs (about a fifth) are compacted: :func:`ranks` gives each its slot and
    one scatter writes the table of slots; batches of ``M = 256 + N/64`` slots gather their
    pairs, draw their normals from the same counter-based words as every other pair would
    use, collide them and scatter the results back.  A ``while_loop`` runs until every
    accepted pair is done, so no collision is ever dropped; the unused slots of the last
    batch point out of range (gathered as zeros, scatter dropped).
    """
    n, dim = c[0].shape[-1], gas.dim
    h = n // 2
    m = min(h, 256 + h // 32)
    rank, count = ranks(accepted)
    slots = jnp.full(h + m, n, jnp.int32)  # n: an empty slot
    slots = slots.at[jnp.where(accepted, rank, h + m)].set(
        jnp.arange(h, dtype=jnp.int32), mode="drop", unique_indices=True
    )

    def batch(state):
        c, start = state
        k = jax.lax.dynamic_slice(slots, (start,), (m,))
        i1, i2 = (order.at[j].get(mode="fill", fill_value=n) for j in (k, k + h))
        y1 = tuple(a.at[i1].get(mode="fill", fill_value=0.0) for a in c)
        y2 = tuple(a.at[i2].get(mode="fill", fill_value=0.0) for a in c)
        g = tuple(a - b for a, b in zip(y1[:dim], y2[:dim], strict=True))
        nrm, _ = normal_components(g, pair_uniforms(seed, k, h, dim)[1:], jnp)
        v1, v2, w1, w2 = collide_components(
            y1[:dim], y2[:dim], y1[dim:], y2[dim:], nrm,
            e=consts["e"], beta0=consts["beta0"], mu=consts["mu"], q=consts["q"],
            radius=gas.radius, rule=gas.rule, xp=jnp,
        )  # fmt: skip
        c = tuple(
            a.at[i1].set(p, mode="drop").at[i2].set(q, mode="drop")
            for a, p, q in zip(c, v1 + w1, v2 + w2, strict=True)
        )
        return c, start + m

    c, _ = jax.lax.while_loop(lambda s: s[1] < count, batch, (c, jnp.int32(0)))
    return c


def _step_components(c, v2max, key, consts, gas: HomogeneousGas):
    """One DSMC step on the component tuple ``c``; returns ``(c, dt, accepted, gamma,
    gamma12)``.

    ``v2max = max |v_i|^2`` gives the majorant ``g_max = 2 sqrt(v2max)`` of every
    ``|v_i - v_j|``.  ``gamma``/``gamma12`` are the impact angles (rad, between ``n`` and the
    contact / the translational relative velocity) of all candidate pairs, ``accepted`` their
    mask.  The pairs are the particles ``(order[k], order[k + N//2])`` of a fresh random
    order (:func:`pair_order`); the state keeps its storage order, only the velocities
    are gathered for the acceptance test and only the accepted pairs are collided
    (:func:`_collide_accepted`).
    """
    n, dim = c[0].shape[-1], gas.dim
    h = n // 2
    head = jax.random.bits(key, (3,), dtype=jnp.uint64)  # the step's only threefry call
    seed = head[0]
    order = pair_order(key, head[1:], n, gas.pairing)
    o1, o2 = order[:h], order[h : 2 * h]
    g = tuple(a[o1] - a[o2] for a in c[:dim])
    u = pair_uniforms(seed, jnp.arange(h), h, dim)
    g_max = 2.0 * gas.majorant_factor * jnp.sqrt(v2max)
    accepted = (u[0] * g_max) ** 2 < dot_c(g, g)  # u < |g| / g_max
    spin = tuple(a[o1] + a[o2] for a in c[dim:])  # (pre-collision, for the angles)
    c = _collide_accepted(c, accepted, order, seed, consts, gas)
    dt = (2 * h / n) / (consts["kappa"] * jnp.where(g_max > 0, g_max, jnp.inf))
    if gas.drive > 0:
        # words [0, (d-1) h) served the pairs; the kicks take the next n (2D) or 2n (3D)
        kick_words = [
            splitmix64(seed, jnp.arange(n) + ((dim - 1) * h + k * n)) for k in range((dim + 1) // 2)
        ]
        scale = math.sqrt(n / (n - 1)) * jnp.sqrt(consts["drive"] * dt / gas.mass)
        v = tuple(a + k * scale for a, k in zip(c, three_point(kick_words, dim), strict=False))
        # remove the total momentum (= the mean kick, up to rounding): each kick is
        # generated once, and the velocity mean is a cheap second pass
        c = tuple(a - jnp.mean(a) for a in v) + c[dim:]
    # impact angles of all candidate pairs (for the histograms of a chunk's last step only:
    # unused inside the scan, where XLA drops them); same words, hence the same normals
    nrm, gabs = normal_components(g, u[1:], jnp)
    gn = -dot_c(g, nrm)
    gc = tuple(a - gas.radius * b for a, b in zip(g, cross_c(spin, nrm), strict=True))
    gc_abs = jnp.sqrt(dot_c(gc, gc))
    gamma = jnp.arccos(jnp.clip(-gn / jnp.where(gc_abs > 0, gc_abs, 1.0), -1.0, 1.0))
    gamma12 = jnp.arccos(jnp.clip(-gn / jnp.where(gabs > 0, gabs, 1.0), -1.0, 1.0))
    return c, dt, accepted, gamma, gamma12


def _consts(gas: HomogeneousGas):
    m = gas.material
    return {
        "e": jnp.asarray(m.e, float),
        "beta0": jnp.asarray(m.beta0, float),
        "mu": jnp.asarray(m.mu, float),
        "q": jnp.asarray(m.q, float),
        "kappa": jnp.asarray(gas.kappa, float),
        "drive": jnp.asarray(gas.drive, float),
    }


def step(gas: HomogeneousGas, state: GasState):
    """Advance ``state`` by one DSMC step (see the module docstring).

    Returns ``(state, info)`` with ``info`` a dict: ``dt`` (s), ``collisions`` (accepted pairs),
    ``time`` (s), ``T_tr``, ``T_rot`` (J), ``v4`` = ``<|v|^4>``, ``w4`` = ``<|w|^4>`` after
    the step.  Jitted; the same key gives the same numbers.
    """
    return _jit_step(_static(gas), _consts(gas), state)


def _static(gas: HomogeneousGas) -> HomogeneousGas:
    """``gas`` with the traced parameters set to fixed placeholders, as the static (hashable)
    jit argument."""
    return HomogeneousGas(
        material=Material(e=0.5, beta0=0.0, mu=math.inf, q=gas.material.q),
        rule=gas.rule,
        phi=0.1,
        radius=gas.radius,
        mass=gas.mass,
        drive=1.0 if gas.drive > 0 else 0.0,
        dim=gas.dim,
        majorant_factor=gas.majorant_factor,
        pairing=gas.pairing,
    )


def _advance(carry, consts, static):
    """One step of the scan carry ``(c, key, time, v2max)`` (``c`` the component tuple,
    ``v2max = max |v|^2``): the new carry, the step's record (``dt``, ``collisions``,
    ``time`` and the :func:`_moments`) and the ``(accepted, gamma, gamma12)`` of its
    candidate pairs."""
    c, key, time, v2max = carry
    key, sub = jax.random.split(key)
    c, dt, accepted, gamma, gamma12 = _step_components(c, v2max, sub, consts, static)
    moments, v2max = _moments_c(c, static)
    record = {"dt": dt, "collisions": jnp.sum(accepted), "time": time + dt, **moments}
    return (c, key, time + dt, v2max), record, (accepted, gamma, gamma12)


def _start(x):
    """The scan carry's state part of a state array: components and ``max |v|^2``."""
    c = columns(x)
    dim = 2 if len(c) == 3 else 3
    return c, jnp.max(dot_c(c[:dim], c[:dim]), axis=-1)


@partial(jax.jit, static_argnums=0)
def _jit_step(static, consts, state):
    c, v2max = _start(state.x)
    (c, key, time, _), record, _ = _advance((c, state.key, state.time, v2max), consts, static)
    return GasState(x=jnp.stack(c, axis=-1), key=key, time=time), record


def _histograms(c, accepted, gamma, gamma12, gas: HomogeneousGas, bins: int):
    """Counts of ``v_i / sqrt(T_tr/m)``, ``w / sqrt(T_rot/I)`` (``c`` the component tuple)
    and of the accepted impact angles ``gamma``, ``gamma12`` (``bins`` bins on ``[-5, 5]``
    and ``[pi/2, pi]``)."""
    mom = _moments_c(c, gas)[0]
    T_tr, T_rot = mom["T_tr"], mom["T_rot"]
    vs = jnp.stack(c[: gas.dim]).ravel() / jnp.sqrt(T_tr / gas.mass)
    ws = jnp.stack(c[gas.dim :]).ravel() / jnp.sqrt(jnp.where(T_rot > 0, T_rot, 1.0) / gas.inertia)
    r = (-HIST_RANGE, HIST_RANGE)
    weights = accepted.astype(float)
    ang = (0.5 * math.pi, math.pi)
    return {
        "hist_v": jnp.histogram(vs, bins=bins, range=r)[0],
        "hist_w": jnp.histogram(ws, bins=bins, range=r)[0],
        "hist_gamma": jnp.histogram(gamma, bins=bins, range=ang, weights=weights)[0],
        "hist_gamma12": jnp.histogram(gamma12, bins=bins, range=ang, weights=weights)[0],
    }


def _chunk(static, consts, x, key, time, *, steps: int, bins: int):
    """``steps`` DSMC steps of one gas: the per-step records and the end-of-chunk histograms
    (impact angles of the chunk's last step).  Inside the chunk the state is a tuple of
    component arrays (structure of arrays)."""

    def body(carry, _):
        carry, record, _ = _advance(carry, consts, static)
        return carry, record

    c, v2max = _start(x)
    carry, series = jax.lax.scan(body, (c, key, time, v2max), None, length=steps - 1)
    (c, key, time, _), last, pair_info = _advance(carry, consts, static)
    series = {k: jnp.concatenate([series[k], last[k][None]]) for k in series}
    return jnp.stack(c, axis=-1), key, time, series, _histograms(c, *pair_info, static, bins)


@partial(jax.jit, static_argnums=(0, 5, 6))
def _jit_chunk(static, consts, x, key, time, steps, bins):
    """The chunk of every replica (vmapped over the leading axis of ``x``, ``key``, ``time``).

    A single replica is not vmapped: a vmapped ``while_loop`` (the collision batches)
    selects between the old and the new carry -- the whole state -- at every iteration.
    """
    f = partial(_chunk, static, consts, steps=steps, bins=bins)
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
    state0 = {
        "x": jnp.stack([s.x for s in states]),
        "key": jnp.stack([s.key for s in states]),
        "time": jnp.zeros(replicas),
    }
    static, consts = _static(gas), _consts(gas)

    def step_chunk(state, i):
        x, k, t, series, hists = _jit_chunk(
            static, consts, state["x"], state["key"], state["time"], chunk, bins
        )
        out = {**{s: series[s].T for s in SERIES}, **{h: hists[h].sum(axis=0) for h in HISTS}}
        return {"x": x, "key": k, "time": t}, out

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
    state = GasState(x=res.state["x"], key=res.state["key"], time=res.state["time"])
    return DSMCResult(
        gas=gas, n=n, series=series, hists=hists, state=state, interrupted=res.interrupted
    )
