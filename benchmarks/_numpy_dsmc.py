"""The tuned numpy DSMC sampler of ``dsmc_throughput.py`` (numpy and granmf.collide only: no JAX).

Kept apart so that its whole-process timing does not pay for importing JAX.
"""

from __future__ import annotations

import math

import numpy as np

from granmf import collide

SQRT3 = math.sqrt(3.0)


def gas_constants(gas) -> dict:
    """The numbers the sampler needs from a :class:`granmf.dsmc.homogeneous.HomogeneousGas`."""
    m = gas.material
    return {
        "material": {"e": m.e, "beta0": m.beta0, "mu": m.mu, "q": m.q},
        "rule": gas.rule,
        "radius": gas.radius,
        "mass": gas.mass,
        "inertia": gas.inertia,
        "kappa": gas.kappa,
        "drive": gas.drive,
        "T0": gas.steady_temperature_guess(),
    }


def numpy_sampler(gas: dict, n: int, steps: int, seed: int = 0) -> dict:
    """The tuned numpy baseline on :func:`gas_constants` ``gas``; returns per-step series
    ``dt``, ``T_tr``, ``T_rot`` and the accepted-collision count ``accepted``."""
    rng = np.random.default_rng(seed)
    mass, inertia, kappa = gas["mass"], gas["inertia"], gas["kappa"]
    vx, vy = (rng.normal(size=(2, n)) * math.sqrt(gas["T0"] / mass)).copy()
    vx -= vx.mean()
    vy -= vy.mean()
    w = rng.normal(size=n) * math.sqrt(gas["T0"] / inertia)
    h = n // 2
    kick_scale = math.sqrt(n / (n - 1) * gas["drive"] / mass)
    opts = {**gas["material"], "radius": gas["radius"], "rule": gas["rule"]}
    out = {k: np.empty(steps) for k in ("dt", "T_tr", "T_rot")}
    accepted = 0
    for step in range(steps):
        g_max = 2.0 * math.sqrt(float(np.max(vx * vx + vy * vy)))
        perm = rng.permutation(n)
        i, j = perm[:h], perm[h : 2 * h]
        gx, gy = vx[i] - vx[j], vy[i] - vy[j]
        g2 = gx * gx + gy * gy
        acc = (rng.random(h) * g_max) ** 2 < g2
        ia, ja, gx, gy = i[acc], j[acc], gx[acc], gy[acc]
        gabs = np.sqrt(g2[acc])
        gx, gy = gx / gabs, gy / gabs  # accepted pairs have |g| > 0
        s = 2.0 * rng.random(ia.size) - 1.0
        c = np.sqrt(1.0 - s * s)
        nrm = np.stack([-c * gx - s * gy, -c * gy + s * gx], axis=1)
        v1 = np.stack([vx[ia], vy[ia]], axis=1)
        v2 = np.stack([vx[ja], vy[ja]], axis=1)
        v1, v2, w1, w2 = collide(v1, v2, w[ia], w[ja], nrm, **opts)
        vx[ia], vy[ia], vx[ja], vy[ja] = v1[:, 0], v1[:, 1], v2[:, 0], v2[:, 1]
        w[ia], w[ja] = w1, w2
        dt = (2 * h / n) / (kappa * g_max)
        scale = kick_scale * math.sqrt(dt)
        for a, u in zip((vx, vy), rng.random((2, n)), strict=True):
            a += SQRT3 * scale * ((u < 1.0 / 6.0).astype(float) - (u >= 5.0 / 6.0))
            a -= a.mean()
        accepted += ia.size
        out["dt"][step] = dt
        out["T_tr"][step] = 0.5 * mass * (np.dot(vx, vx) + np.dot(vy, vy)) / n
        out["T_rot"][step] = inertia * np.dot(w, w) / n
    out["accepted"] = accepted
    return out


def steady_ratio(dt, T_tr, T_rot, batches=20):
    """T_tr/T_rot and its standard error: time-weighted batch means of the second half
    (the rule of :meth:`granmf.dsmc.homogeneous.DSMCResult.steady`)."""
    start = len(dt) // 2
    keep = (len(dt) - start) // batches * batches
    sl = slice(start, start + keep)

    def b(a):
        return np.asarray(a)[sl].reshape(batches, -1)

    wts = b(dt)
    ratio = (b(T_tr) * wts).sum(axis=1) / (b(T_rot) * wts).sum(axis=1)
    return float(ratio.mean()), float(ratio.std(ddof=1) / math.sqrt(batches))
