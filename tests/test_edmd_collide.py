"""The EDMD's compiled collision rules against granmf.collide / granmf.wall_collision."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granmf import collide, wall_collision
from granmf.edmd._collide import (
    RULE_CODES,
    collide_pair,
    collide_wall,
    pair_collision_time,
    walton_beta,
)

RADIUS = 3e-3


def _pairs(n=300, seed=1):
    rng = np.random.default_rng(seed)
    v1, v2 = rng.normal(0.0, 0.2, size=(2, n, 2))
    w1, w2 = rng.normal(0.0, 0.2 / RADIUS, size=(2, n))
    nrm = rng.normal(size=(n, 2))
    nrm /= np.linalg.norm(nrm, axis=-1, keepdims=True)
    return v1, v2, w1, w2, nrm


@pytest.mark.parametrize("rule", list(RULE_CODES))
@pytest.mark.parametrize("mu", [0.0, 0.14, 3.0, math.inf])
def test_pair_rule_matches_collide(rule, mu):
    v1, v2, w1, w2, n = _pairs()
    kw = {"e": 0.64, "beta0": 0.7, "mu": mu, "q": 0.5, "radius": RADIUS}
    ref = collide(v1, v2, w1, w2, n, rule=rule, **kw)
    for i in range(len(n)):
        got = collide_pair(v1[i, 0], v1[i, 1], w1[i], v2[i, 0], v2[i, 1], w2[i], n[i, 0],
                           n[i, 1], 0.64, 0.7, mu, 0.5, RADIUS, RULE_CODES[rule])  # fmt: skip
        want = (*ref[0][i], ref[2][i], *ref[1][i], ref[3][i])
        np.testing.assert_allclose(got, want, rtol=1e-13, atol=1e-13 * 100)


@pytest.mark.parametrize("rough", [False, True])
def test_wall_rule_matches_wall_collision(rough):
    v, _, w, _, n = _pairs(seed=2)
    vw = np.random.default_rng(3).normal(0.0, 0.3, size=v.shape)
    ref_v, ref_w = wall_collision(v, w, vw, n, restitution=0.71, beta0=0.5, mu=0.2, q=0.5,
                                  radius=RADIUS, rough=rough)  # fmt: skip
    for i in range(len(n)):
        got = collide_wall(v[i, 0], v[i, 1], w[i], vw[i, 0], vw[i, 1], n[i, 0], n[i, 1],
                           0.71, 0.5, 0.2, 0.5, RADIUS, int(rough))  # fmt: skip
        np.testing.assert_allclose(got, (*ref_v[i], ref_w[i]), rtol=1e-13, atol=1e-11)


def test_walton_beta_limits():
    assert walton_beta(1.0, 0.0, 0.64, 0.7, 0.14, 0.5) == 0.7  # sticking when g_t = 0
    assert walton_beta(1.0, 1.0, 0.64, 0.7, 0.0, 0.5) == -1.0  # mu = 0: smooth
    assert walton_beta(0.0, 1.0, 0.64, 0.7, math.inf, 0.5) == 0.7  # mu = inf: constant
    # sliding branch: -1 + mu (1+e)(1+1/q) cot
    assert walton_beta(0.1, 1.0, 0.64, 0.7, 0.14, 0.5) == pytest.approx(-1 + 0.14 * 1.64 * 3 * 0.1)


def test_pair_collision_time_brute_force():
    rng = np.random.default_rng(4)
    sigma = 2 * RADIUS
    for _ in range(500):
        r = rng.uniform(-0.02, 0.02, 2)
        if r @ r <= sigma**2:
            continue
        v = rng.normal(0.0, 0.3, 2)
        t = pair_collision_time(r[0], r[1], v[0], v[1], sigma)
        ts = np.linspace(0.0, 1.0, 200001)
        d = np.hypot(r[0] + v[0] * ts, r[1] + v[1] * ts)
        hit = np.nonzero(d < sigma)[0]
        if hit.size == 0:
            assert t == math.inf or t > 1.0 - 1e-5 or np.min(d) > sigma * (1 - 1e-6)
        else:
            assert abs(t - ts[hit[0]]) <= 1e-5 + 1e-9
            dr = np.hypot(r[0] + v[0] * t, r[1] + v[1] * t)
            assert dr == pytest.approx(sigma, rel=1e-12)


def test_pair_collision_time_receding_and_overlap():
    sigma = 2 * RADIUS
    assert pair_collision_time(0.01, 0.0, 1.0, 0.0, sigma) == math.inf  # receding
    assert pair_collision_time(0.01, 0.0, -1.0, 0.0, sigma) == pytest.approx(0.004)
    assert pair_collision_time(0.9 * sigma, 0.0, -1.0, 0.0, sigma) == 0.0  # rounding overlap
    assert pair_collision_time(0.01, 0.01, -1.0, 0.0, sigma) == math.inf  # misses
