"""Compiled (numba) event loop of the periodic box; see :mod:`granmf.edmd.box`.

State layout (all float64 / int64 numpy arrays, mutated in place by :func:`advance`):

``F[i]``  ``x, y, vx, vy, w, t_local, t_last_collision`` (positions at ``t_local``);
``K[i]``  ``count, cell, kind, partner, partner_count, next, prev`` (``kind`` 0 none, 1 pair,
          2 x-crossing, 3 y-crossing; ``next``/``prev`` the cell's doubly linked list);
``head``  first particle of each cell (``-1`` empty); ``evt`` next-event time of each
          particle (padded with ``inf`` to a power of two ``P``); ``tree`` complete binary
          tournament tree (``tree[1]`` the particle with the earliest event, leaves
          ``tree[P + i] = i``);
``fs``    ``t, E_tr lost, E_rot lost, E injected`` (J, cumulative), and the sums over
          collisions of ``g_n^2`` and ``|g|^2 - g_n^2`` (pre-collisional relative velocity
          ``g = v1 - v2``, m^2/s^2), of ``w1 w2`` and of ``(w1^2 + w2^2)/2`` (rad^2/s^2);
``cs``    ``kicks, collisions, crossings, invalidated, tc-collisions``.

Parameters ``fp = (L, cell width, sigma, radius, mass, q, e, beta0, mu, drive H, dt_kick, tc)``
and ``ip = (n, ncell, rule code, P, max_events)``.
"""

from __future__ import annotations

import math

from numba import njit

from ._collide import collide_pair, pair_collision_time

# fs / cs slots
T_NOW, E_TR_LOST, E_ROT_LOST, E_INJECTED, GN2, GT2, WW, W2 = 0, 1, 2, 3, 4, 5, 6, 7
N_KICKS, N_COLL, N_CROSS, N_INVALID, N_TC = 0, 1, 2, 3, 4


@njit(cache=True, inline="always")
def _image(d, L):
    """Minimum image of a coordinate difference ``d`` (``|d| < L`` assumed)."""
    if d > 0.5 * L:
        return d - L
    if d < -0.5 * L:
        return d + L
    return d


@njit(cache=True, inline="always")
def _move(F, k, t):
    """Bring particle ``k``'s position to time ``t``."""
    dtl = t - F[k, 5]
    F[k, 0] += F[k, 2] * dtl
    F[k, 1] += F[k, 3] * dtl
    F[k, 5] = t


@njit(cache=True, inline="always")
def _next_cell(ci, v, nc, L):
    """Cell index after crossing along one axis at velocity ``v``, and the position shift
    (``-L``/``+L`` through the periodic edge, else 0)."""
    if v > 0.0:
        return (0, -L) if ci + 1 == nc else (ci + 1, 0.0)
    return (nc - 1, L) if ci == 0 else (ci - 1, 0.0)


@njit(cache=True, inline="always")
def _exit_time(p, v, ci, cw):
    """Time until a coordinate ``p`` moving at ``v`` leaves cell ``ci`` of width ``cw``
    (``>= 0``; ``inf`` at rest)."""
    if v > 0.0:
        return max(((ci + 1) * cw - p) / v, 0.0)
    if v < 0.0:
        return max((ci * cw - p) / v, 0.0)
    return math.inf


@njit(cache=True)
def predict(i, t, F, K, head, evt, nc, L, cw, sigma):
    """Earliest event of particle ``i`` after time ``t`` (pair collision or cell crossing)."""
    dtl = t - F[i, 5]
    xi = F[i, 0] + F[i, 2] * dtl
    yi = F[i, 1] + F[i, 3] * dtl
    vxi, vyi = F[i, 2], F[i, 3]
    best = math.inf
    kind = 0
    partner = -1
    c = K[i, 1]
    cx = c % nc
    cy = c // nc
    for oy in range(-1, 2):
        yy = (cy + oy) % nc
        for ox in range(-1, 2):
            xx = (cx + ox) % nc
            j = head[yy * nc + xx]
            while j >= 0:
                if j != i:
                    dtj = t - F[j, 5]
                    dx = _image(xi - (F[j, 0] + F[j, 2] * dtj), L)
                    dy = _image(yi - (F[j, 1] + F[j, 3] * dtj), L)
                    tc = pair_collision_time(dx, dy, vxi - F[j, 2], vyi - F[j, 3], sigma)
                    if tc < best:
                        best = tc
                        kind = 1
                        partner = j
                j = K[j, 5]
    tx = _exit_time(xi, vxi, cx, cw)
    if tx < best:
        best, kind, partner = tx, 2, -1
    ty = _exit_time(yi, vyi, cy, cw)
    if ty < best:
        best, kind, partner = ty, 3, -1
    K[i, 2] = kind
    K[i, 3] = partner
    K[i, 4] = K[partner, 0] if partner >= 0 else 0
    evt[i] = t + best


@njit(cache=True)
def tree_update(i, evt, tree, P):
    """Restore the tournament tree after ``evt[i]`` changed (``O(log P)``)."""
    k = (P + i) >> 1
    while k >= 1:
        a = tree[2 * k]
        b = tree[2 * k + 1]
        tree[k] = a if evt[a] <= evt[b] else b
        k >>= 1


@njit(cache=True)
def tree_build(evt, tree, P):
    """Build the whole tournament tree (``O(P)``)."""
    for i in range(P):
        tree[P + i] = i
    for k in range(P - 1, 0, -1):
        a = tree[2 * k]
        b = tree[2 * k + 1]
        tree[k] = a if evt[a] <= evt[b] else b


@njit(cache=True)
def link(i, c, K, head):
    """Insert particle ``i`` at the head of cell ``c``."""
    h = head[c]
    K[i, 1] = c
    K[i, 5] = h
    K[i, 6] = -1
    if h >= 0:
        K[h, 6] = i
    head[c] = i


@njit(cache=True)
def unlink(i, K, head):
    """Remove particle ``i`` from its cell."""
    nx, pv = K[i, 5], K[i, 6]
    if pv >= 0:
        K[pv, 5] = nx
    else:
        head[K[i, 1]] = nx
    if nx >= 0:
        K[nx, 6] = pv


@njit(cache=True)
def build_cells(F, K, head, nc, cw, n):
    """Assign every particle to the cell holding its current position."""
    head[:] = -1
    for i in range(n):
        cx = min(max(math.floor(F[i, 0] / cw), 0), nc - 1)
        cy = min(max(math.floor(F[i, 1] / cw), 0), nc - 1)
        link(i, cy * nc + cx, K, head)


@njit(cache=True)
def synchronize(F, t, n):
    """Bring every particle's position to time ``t``."""
    for i in range(n):
        _move(F, i, t)


@njit(cache=True)
def predict_all(F, K, head, evt, tree, t, fp, ip):
    """Bring every particle to time ``t`` and predict all events afresh."""
    n, nc, P = ip[0], ip[1], ip[3]
    synchronize(F, t, n)
    for i in range(n):
        predict(i, t, F, K, head, evt, nc, fp[0], fp[1], fp[2])
    tree_build(evt, tree, P)


@njit(cache=True)
def _kick(F, K, fs, fp, ip, rng):
    """White-noise kick at ``t``: Gaussian velocity increments of variance
    ``(N/(N-1)) H dt_kick / m`` per component, then the mean velocity removed (as the DSMC)."""
    n = ip[0]
    m = fp[4]
    s = math.sqrt(n / (n - 1.0)) * math.sqrt(fp[9] * fp[10] / m)
    e_old = 0.0
    mx = 0.0
    my = 0.0
    for i in range(n):
        e_old += F[i, 2] * F[i, 2] + F[i, 3] * F[i, 3]
        F[i, 2] += s * rng.standard_normal()
        F[i, 3] += s * rng.standard_normal()
        mx += F[i, 2]
        my += F[i, 3]
    mx /= n
    my /= n
    e_new = 0.0
    for i in range(n):
        F[i, 2] -= mx
        F[i, 3] -= my
        e_new += F[i, 2] * F[i, 2] + F[i, 3] * F[i, 3]
        K[i, 0] += 1
    fs[E_INJECTED] += 0.5 * m * (e_new - e_old)


@njit(cache=True)
def _collide(i, j, t, F, K, fs, cs, fp, ip):
    """Apply the collision of ``i`` and ``j`` at time ``t``."""
    _move(F, i, t)
    _move(F, j, t)
    dx = _image(F[i, 0] - F[j, 0], fp[0])
    dy = _image(F[i, 1] - F[j, 1], fp[0])
    r = math.sqrt(dx * dx + dy * dy)
    nx, ny = dx / r, dy / r
    e, beta0, mu, rule = fp[6], fp[7], fp[8], ip[2]
    tc = fp[11]
    if tc > 0.0 and (t - F[i, 6] < tc or t - F[j, 6] < tc):
        e, beta0, mu, rule = 1.0, -1.0, 0.0, 0  # TC model: an elastic smooth collision
        cs[N_TC] += 1
    v1x, v1y, w1, v2x, v2y, w2 = F[i, 2], F[i, 3], F[i, 4], F[j, 2], F[j, 3], F[j, 4]
    gx, gy = v1x - v2x, v1y - v2y
    gn = gx * nx + gy * ny
    fs[GN2] += gn * gn
    fs[GT2] += gx * gx + gy * gy - gn * gn
    fs[WW] += w1 * w2
    fs[W2] += 0.5 * (w1 * w1 + w2 * w2)
    u1x, u1y, z1, u2x, u2y, z2 = collide_pair(
        v1x, v1y, w1, v2x, v2y, w2, nx, ny, e, beta0, mu, fp[5], fp[3], rule
    )
    m = fp[4]
    inertia = fp[5] * m * fp[3] * fp[3]
    new = u1x * u1x + u1y * u1y + u2x * u2x + u2y * u2y
    old = v1x * v1x + v1y * v1y + v2x * v2x + v2y * v2y
    fs[E_TR_LOST] -= 0.5 * m * (new - old)
    fs[E_ROT_LOST] -= 0.5 * inertia * (z1 * z1 + z2 * z2 - w1 * w1 - w2 * w2)
    F[i, 2], F[i, 3], F[i, 4] = u1x, u1y, z1
    F[j, 2], F[j, 3], F[j, 4] = u2x, u2y, z2
    F[i, 6] = t
    F[j, 6] = t
    K[i, 0] += 1
    K[j, 0] += 1
    cs[N_COLL] += 1


@njit(cache=True)
def _cross(i, kind, t, F, K, head, fp, ip):
    """Move particle ``i`` into the neighbouring cell (wrapping through the periodic edge)."""
    L, nc = fp[0], ip[1]
    _move(F, i, t)
    cx = K[i, 1] % nc
    cy = K[i, 1] // nc
    if kind == 2:
        cx, shift = _next_cell(cx, F[i, 2], nc, L)
        F[i, 0] += shift
    else:
        cy, shift = _next_cell(cy, F[i, 3], nc, L)
        F[i, 1] += shift
    unlink(i, K, head)
    link(i, cy * nc + cx, K, head)


@njit(cache=True)
def advance(F, K, head, evt, tree, fs, cs, fp, ip, t_end, rng):
    """Process all events up to ``t_end`` (s).  Returns the number of events processed
    (collisions + crossings + kicks), or ``-1`` if ``max_events`` was exceeded (the state is
    then left at the last processed event: inelastic collapse without the TC model).
    ``rng`` is a :class:`numpy.random.Generator` (the kicks' normals)."""
    nc, P, max_events = ip[1], ip[3], ip[4]
    L, cw, sigma, drive, dt_kick = fp[0], fp[1], fp[2], fp[9], fp[10]
    events = 0
    while True:
        i = tree[1]
        te = evt[i]
        tk = (cs[N_KICKS] + 1) * dt_kick if drive > 0.0 else math.inf
        if te > t_end and tk > t_end:
            break
        if events >= max_events:
            return -1
        if tk <= te:
            fs[T_NOW] = tk
            synchronize(F, tk, ip[0])
            _kick(F, K, fs, fp, ip, rng)
            cs[N_KICKS] += 1
            predict_all(F, K, head, evt, tree, tk, fp, ip)
            events += 1
            continue
        fs[T_NOW] = te
        kind = K[i, 2]
        if kind == 1:
            j = K[i, 3]
            if K[j, 0] != K[i, 4]:  # the partner collided since: invalid, predict again
                cs[N_INVALID] += 1
                predict(i, te, F, K, head, evt, nc, L, cw, sigma)
                tree_update(i, evt, tree, P)
                continue
            _collide(i, j, te, F, K, fs, cs, fp, ip)
            predict(i, te, F, K, head, evt, nc, L, cw, sigma)
            tree_update(i, evt, tree, P)
            predict(j, te, F, K, head, evt, nc, L, cw, sigma)
            tree_update(j, evt, tree, P)
        else:
            _cross(i, kind, te, F, K, head, fp, ip)
            cs[N_CROSS] += 1
            predict(i, te, F, K, head, evt, nc, L, cw, sigma)
            tree_update(i, evt, tree, P)
        events += 1
    fs[T_NOW] = t_end
    return events
