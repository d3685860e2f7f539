"""DSMC of the paper's vibrated 2D cell in microgravity: profiles, cold zone, Table 1.

The gas of ``N`` rough inelastic disks (``N = 12`` or ``24`` in the paper) fills a box
``d_h x d_v`` (x across, y along the vibration) whose top and bottom walls move rigidly with
the cell, ``y_wall(t) = y0 + A sin(omega t)``, ``omega = 2 pi nu``; the lateral walls are fixed
in x.  No gravity.  Everything is computed in the lab frame (straight free flights), positions
are reported in the cell frame (``y = 0`` on the bottom wall), velocities in the lab frame (as
a camera at rest in the lab sees them).

Physics (see ``docs/vibrated_cell.md`` for the derivations and choices):

* **Walls**: a disk-wall collision is the collision with a wall of infinite mass moving with
  velocity ``V``: normal ``v_n' - V_n = -alpha (v_n - V_n)`` (the paper's
  ``v' - V_dr = alpha (V_dr - v)``, ``alpha = 0.71``), computed at the exact contact time
  against the moving wall.  Tangentially the walls are smooth by default
  (``wall="smooth"``: ``v_t`` and ``omega`` unchanged); ``wall="rough"`` applies Walton's
  rule with the wall's own ``wall_beta0``, ``wall_mu`` (default: the disks' values).
  The infinite-mass wall is implemented as the equal-mass collision with the disk's mirror
  image ``(2 V - v, omega)``, which gives exactly the wall impulse (normal and tangential)
  and the same Walton sliding criterion.
* **Disk-disk collisions**: Walton's rule (``rule``; :func:`granmf.collide`) with the cell's
  ``r, beta0, mu, q``, in collision cells of size ``<= sigma/2``, at Enskog's rate
  ``w g2(phi_loc) sigma |g|`` per unit area, with Henderson's ``g2`` of the local area
  fraction of the 3 x 3 block of cells around the pair (capped at ``phi_cap``), and Enskog's
  collisional momentum transfer (the pair is displaced by ``+-sigma (1+e)/(2e) n`` after the
  collision, consistent Boltzmann algorithm; ``collisional_transfer``).
* **Statistical weight**: ``n_sim`` simulation particles each represent ``w = N / n_sim``
  real disks.  The collision probability uses the *real* number density, so the collision
  frequency per disk, the mean free path and the energy balance are those of ``N`` disks,
  while the statistics are those of ``n_sim`` samples.  This is the mean-field (Enskog-
  Boltzmann) limit of the ``N``-disk gas: correlations and the fluctuations of a 12- or
  24-disk gas are not reproduced.

Measurements (time averages over whole vibration periods after the transient; error bars are
jackknife standard errors over ``n_batches`` contiguous batches): profiles along y of the area
fraction, ``T_x = m<v_x^2>``, ``T_y = m<v_y^2>``, ``T_rot = I<omega^2>`` and ``<|v_y|>``; the
hot-layer occupancy ``N_H`` (mean number of disks per layer of thickness ``H_H``); ``H_H`` by
the paper's crossing rule; cold-zone temperatures and velocity distributions; the energy
balance (power injected by the walls against the power dissipated in collisions).

Reference: Grasselli, Bossis & Morini, "Translational and rotational temperatures of a 2D
vibrated granular gas in microgravity" (Table 1, Figs. 8-11, Eqs. 2-14).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..collision import RULES
from ..models import pair_correlation
from ..params import ParameterError, check_range
from ..walls import wall_collision

__all__ = [
    "WALL_RULES",
    "VibratedCellResult",
    "crossing_hot_layer",
    "flux_balance_check",
    "run",
    "run_table1_case",
    "run_vibrated_cell",
    "wall_collision",
]

#: Tangential rules of the walls.
WALL_RULES = ("smooth", "rough")
#: Normalisations of the profiles for the crossing-point rule of H_H.
CROSSING_NORMS = ("max", "minmax")


# --------------------------------------------------------------------------- analysis helpers


def _jackknife(f, *batches):
    """Estimate ``f(*totals)`` and its jackknife standard error over the leading batch axis."""
    totals = [b.sum(axis=0) for b in batches]
    est = np.asarray(f(*totals), float)
    nb = batches[0].shape[0]
    loo = np.stack(
        [
            np.asarray(f(*(t - b[i] for t, b in zip(totals, batches, strict=True))), float)
            for i in range(nb)
        ]
    )
    with np.errstate(invalid="ignore"):
        err = np.sqrt((nb - 1) / nb * np.sum((loo - loo.mean(axis=0)) ** 2, axis=0))
    return est, err


def _safe_div(a, b):
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(b > 0, a / np.where(b > 0, b, 1.0), np.nan)


def crossing_hot_layer(y, phi, mean_abs_vy, height, *, norm="max"):
    """The paper's crossing rule for ``H_H``: where the normalised density and mean-velocity
    profiles intersect, measured from each wall and averaged over the two walls (m).

    ``y`` (m, cell frame), ``phi`` (area fraction) and ``mean_abs_vy`` (m/s) are profiles on
    the same bins (NaN where a bin is empty).  ``norm="max"`` divides each profile by its
    maximum; ``"minmax"`` maps it onto [0, 1] with its minimum and maximum.  From each wall
    inwards the normalised density starts below the normalised velocity; the first sign
    change of their difference (linear interpolation between bin centres) is the crossing.
    Returns NaN if a half has no crossing.
    """
    if norm not in CROSSING_NORMS:
        raise ParameterError("norm", norm, "{" + ", ".join(CROSSING_NORMS) + "}")
    y, phi, u = (np.asarray(z, float) for z in (y, phi, mean_abs_vy))
    ok = np.isfinite(phi) & np.isfinite(u)

    def normed(z):
        zz = z[ok]
        if norm == "max":
            return z / np.max(zz)
        return (z - np.min(zz)) / (np.max(zz) - np.min(zz))

    diff = normed(phi) - normed(u)
    out = []
    for side in (y < height / 2, y > height / 2):
        sel = side & ok
        dist = np.where(y < height / 2, y, height - y)[sel]
        d = diff[sel]
        order = np.argsort(dist)
        dist, d = dist[order], d[order]
        k = np.nonzero((d[:-1] < 0) & (d[1:] >= 0))[0]
        if k.size == 0:
            out.append(np.nan)
            continue
        k = k[0]
        out.append(dist[k] - d[k] * (dist[k + 1] - dist[k]) / (d[k + 1] - d[k]))
    return float(np.mean(out))


def _count_below(y_edges, counts, depth):
    """Mean number of disks per layer of thickness ``depth`` from each wall, from a binned
    count profile (uniform within a bin)."""
    height = y_edges[-1]
    lo, hi = y_edges[:-1], y_edges[1:]
    frac_bottom = np.clip((depth - lo) / (hi - lo), 0.0, 1.0)
    frac_top = np.clip((hi - (height - depth)) / (hi - lo), 0.0, 1.0)
    return 0.5 * np.sum(counts * (frac_bottom + frac_top), axis=-1)


# --------------------------------------------------------------------------- result


def _json_ready(obj):
    """Nested dict/list with NaN/inf floats replaced by None and numpy scalars by Python's."""
    if isinstance(obj, dict):
        return {k: _json_ready(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_json_ready(v) for v in obj]
    if isinstance(obj, (float, np.floating)):
        return float(obj) if math.isfinite(obj) else None
    if isinstance(obj, np.integer):
        return int(obj)
    return obj


@dataclass(frozen=True)
class VibratedCellResult:
    """Time-averaged measurements of :func:`run` (SI units; ``*_err``: standard errors).

    Profiles (arrays over the ``n_bins`` y bins, cell frame, ``y = 0`` on the bottom wall):
    ``y`` (bin centres, m), ``y_edges``, ``phi`` (area fraction: disks per unit height
    times ``pi a^2 / d_h``, so its mean over the cell is ``N pi a^2/(d_h d_v)``),
    ``T_x = m<v_x^2>``, ``T_y = m<v_y^2>``, ``T_rot = I<omega^2>`` (J), ``mean_abs_vy``
    (m/s); NaN in bins no centre can reach.

    Cold zone (``hot_layer <= y <= d_v - hot_layer``): ``cold`` dict with ``T_x``, ``T_y``,
    ``T_rot``, ``T_tr = (T_x+T_y)/2`` (J), ``ratio_yx = T_y/T_x``,
    ``ratio_tr_rot = T_tr/T_rot`` and their ``*_err``.

    Hot layers: ``n_hot`` (N_H: mean disks per layer of thickness ``hot_layer``), and the
    crossing rule's ``hot_layer_crossing`` (m) with its occupancy ``n_hot_crossing``.

    ``distributions``: cold-zone histograms ``{"vx"|"vy"|"w": (centres, pdf, pdf_err,
    second_moment)}`` (pdf per m/s or per rad/s).  ``energy``: powers (W, whole N-disk gas):
    ``injected`` by the top/bottom walls, ``lateral`` (lateral walls, <= 0 for smooth walls),
    ``collisions`` (disk-disk, <= 0), ``balance`` = their sum (zero in the steady state), each
    with ``*_err``, and ``closure``: the largest |E(t_end) - E(t_start) - sum of tallies| (J)
    over the batches (rounding level).  ``rates``: per disk and second, ``collisions``,
    ``wall_hits``, and the totals ``clamped`` (wall-riding fixes) and ``prob_overflow``
    (pair probabilities > 1, should be 0).  ``params``: the inputs and derived numbers
    (``dt``, ``weight``...).  ``batches``: per-batch raw sums.  ``interrupted``: the run was
    stopped by Ctrl-C (the result holds the completed batches).
    """

    params: dict
    y: np.ndarray
    y_edges: np.ndarray
    phi: np.ndarray
    phi_err: np.ndarray
    T_x: np.ndarray
    T_x_err: np.ndarray
    T_y: np.ndarray
    T_y_err: np.ndarray
    T_rot: np.ndarray
    T_rot_err: np.ndarray
    mean_abs_vy: np.ndarray
    mean_abs_vy_err: np.ndarray
    cold: dict
    n_hot: float
    n_hot_err: float
    hot_layer_crossing: float
    hot_layer_crossing_err: float
    n_hot_crossing: float
    n_hot_crossing_err: float
    distributions: dict
    energy: dict
    rates: dict
    batches: dict = field(repr=False)
    interrupted: bool = False

    @property
    def ratio_yx(self) -> tuple[float, float]:
        """Cold-zone ``T_y/T_x`` and its standard error."""
        return self.cold["ratio_yx"], self.cold["ratio_yx_err"]

    @property
    def ratio_tr_rot(self) -> tuple[float, float]:
        """Cold-zone ``T_tr/T_rot`` and its standard error."""
        return self.cold["ratio_tr_rot"], self.cold["ratio_tr_rot_err"]

    def summary(self) -> dict:
        """The scalar results as a JSON-ready dict (NaN -> None)."""
        return _json_ready(
            {
                "params": self.params,
                "cold": self.cold,
                "n_hot": self.n_hot,
                "n_hot_err": self.n_hot_err,
                "hot_layer_crossing": self.hot_layer_crossing,
                "hot_layer_crossing_err": self.hot_layer_crossing_err,
                "n_hot_crossing": self.n_hot_crossing,
                "n_hot_crossing_err": self.n_hot_crossing_err,
                "energy": self.energy,
                "rates": self.rates,
                "interrupted": self.interrupted,
            }
        )

    def to_dict(self) -> dict:
        """Everything but the raw per-batch sums as a JSON-ready dict (NaN -> None);
        :meth:`from_dict` rebuilds the result (with empty ``batches``)."""
        d = self.summary()
        d.update(_json_ready({k: getattr(self, k).tolist() for k in _PROFILE_FIELDS}))
        d["distributions"] = _json_ready(
            {k: [np.asarray(c).tolist(), p.tolist(), e.tolist(), m2]
             for k, (c, p, e, m2) in self.distributions.items()}
        )  # fmt: skip
        return d

    @classmethod
    def from_dict(cls, d: dict) -> VibratedCellResult:
        """The inverse of :meth:`to_dict` (``batches`` is empty)."""

        def arr(x):
            return np.array([np.nan if v is None else v for v in x], float)

        def num(x):
            return np.nan if x is None else x

        scalars = ("n_hot", "n_hot_err", "hot_layer_crossing", "hot_layer_crossing_err",
                   "n_hot_crossing", "n_hot_crossing_err")  # fmt: skip
        dists = {k: (arr(c), arr(p), arr(e), num(m2))
                 for k, (c, p, e, m2) in d["distributions"].items()}  # fmt: skip
        return cls(
            params=d["params"],
            cold={k: num(v) for k, v in d["cold"].items()},
            energy={k: num(v) for k, v in d["energy"].items()},
            rates=d["rates"],
            distributions=dists,
            batches={},
            interrupted=d["interrupted"],
            **{k: arr(d[k]) for k in _PROFILE_FIELDS},
            **{k: num(d[k]) for k in scalars},
        )


#: the array fields of :class:`VibratedCellResult`
_PROFILE_FIELDS = ("y", "y_edges", "phi", "phi_err", "T_x", "T_x_err", "T_y", "T_y_err",
                   "T_rot", "T_rot_err", "mean_abs_vy", "mean_abs_vy_err")  # fmt: skip


# --------------------------------------------------------------------------- driver


def _check_int(name, value, lo):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < lo:
        raise ParameterError(name, value, f"integers >= {lo}")
    return int(value)


def run(
    cell,
    amplitude: float,
    frequency: float,
    key,
    *,
    n_sim: int = 4800,
    duration: float = 20.0,
    transient: float = 3.0,
    n_batches: int = 10,
    rule: str = "walton",
    wall: str = "smooth",
    wall_beta0: float | None = None,
    wall_mu: float | None = None,
    hot_layer: float | None = None,
    n_bins: int = 34,
    n_hist: int = 60,
    steps_per_chunk: int = 250,
    dt_max: float | None = None,
    phi_cap: float = 0.8,
    crossing_norm: str = "max",
    collisional_transfer: bool = True,
    checkpoint=None,
    progress=None,
    desc: str | None = None,
) -> VibratedCellResult:
    """Simulate the vibrated cell and time-average its profiles (see the module docstring).

    Parameters
    ----------
    cell:
        A :class:`granmf.experiment.Cell` (geometry, disks, ``r``, ``alpha``, ``beta0``,
        ``mu``, ``q``, ``hot_layer``).
    amplitude, frequency:
        Wall vibration ``A`` (m) and ``nu`` (Hz); peak wall velocity ``A omega``.
    key:
        A ``jax.random`` key (same key and inputs: identical result).
    n_sim:
        Number of simulation particles (each carries weight ``N / n_sim`` real disks).
    duration, transient:
        Measured time and discarded transient (s); both rounded up to whole chunks, each of
        ``steps_per_chunk`` steps spanning an integer number of vibration periods.
    n_batches:
        Contiguous batches for the jackknife error bars (>= 2); the measured chunks are
        split into this many equal batches (chunks are added to make them equal).
    rule:
        Disk-disk tangential rule, one of :data:`granmf.RULES` (default ``"walton"``).
    wall, wall_beta0, wall_mu:
        Wall tangential rule ``"smooth"`` (default) or ``"rough"`` (Walton with the wall's
        ``beta0``, ``mu``; default the disks' values).
    hot_layer:
        ``H_H`` (m) of the hot-layer occupancy and the cold zone; default ``cell.hot_layer``
        (the paper's 9 mm = 1.5 sigma).
    n_bins, n_hist:
        Number of y bins of the profiles and of velocity-histogram bins.
    dt_max:
        Upper bound of the time step (s); default ``min(period/20, Δ/(4 A omega),
        0.1/nu_dense)``: ``Δ`` is the collision-cell size (a disk crosses less than a quarter
        cell per step) and ``nu_dense`` the Enskog collision frequency
        ``2 sqrt(pi) n sigma g2 sqrt(T/m)`` at ``phi = 0.5``, ``sqrt(T/m) = A omega / 2``
        (a dense, hot upper bound), so that pair probabilities stay well below one.
    phi_cap:
        Cap of the local area fraction in Henderson's ``g2`` (the pair-probability noise of a
        small cell must not reach the pole at ``phi = 1``).
    crossing_norm:
        Normalisation for the crossing rule (:func:`crossing_hot_layer`).
    collisional_transfer:
        Displace collided pairs along the normal (consistent Boltzmann algorithm) so that
        the gas has Enskog's collisional momentum transfer (equation of state); ``False``
        gives the ideal-gas equation of state of plain DSMC (see the docs).
    checkpoint, progress, desc:
        Checkpoint file (resumed if present; atomic; Ctrl-C safe), progress bar (``None``:
        only on a terminal) and its label; see :func:`granmf.dsmc.run_chunked`.

    Returns a :class:`VibratedCellResult`.
    """
    from .._jax import jax, jnp
    from ._cell_step import chunk_function
    from ._checkpoint import run_chunked

    check_range("amplitude", amplitude, 0.0, math.inf, lo_open=True, hi_open=True)
    check_range("frequency", frequency, 0.0, math.inf, lo_open=True, hi_open=True)
    check_range("duration", duration, 0.0, math.inf, lo_open=True, hi_open=True)
    check_range("transient", transient, 0.0, math.inf, hi_open=True)
    check_range("phi_cap", phi_cap, 0.0, 1.0, lo_open=True, hi_open=True)
    n_sim = _check_int("n_sim", n_sim, 2)
    n_batches = _check_int("n_batches", n_batches, 2)
    n_bins = _check_int("n_bins", n_bins, 4)
    n_hist = _check_int("n_hist", n_hist, 4)
    steps_per_chunk = _check_int("steps_per_chunk", steps_per_chunk, 1)
    if rule not in RULES:
        raise ParameterError("rule", rule, "{" + ", ".join(RULES) + "}")
    if wall not in WALL_RULES:
        raise ParameterError("wall", wall, "{" + ", ".join(WALL_RULES) + "}")
    if collisional_transfer and cell.restitution <= 0:
        raise ParameterError(
            "restitution", cell.restitution, "(0, 1] with collisional_transfer=True"
        )
    if crossing_norm not in CROSSING_NORMS:
        raise ParameterError("crossing_norm", crossing_norm, "{" + ", ".join(CROSSING_NORMS) + "}")
    wall_beta0 = cell.beta0 if wall_beta0 is None else wall_beta0
    wall_mu = cell.mu if wall_mu is None else wall_mu
    check_range("wall_beta0", wall_beta0, -1.0, 1.0)
    check_range("wall_mu", wall_mu, 0.0, math.inf, allow_inf=True)
    hot_layer = cell.hot_layer if hot_layer is None else hot_layer
    check_range("hot_layer", hot_layer, 0.0, cell.height / 2, lo_open=True, hi_open=True)

    a = cell.diameter / 2
    omega = 2 * math.pi * frequency
    a_omega = amplitude * omega
    period = 1.0 / frequency
    nx = math.ceil((cell.width - 2 * a) / a)  # collision cells of size <= sigma/2 = a
    ny = math.ceil((cell.height - 2 * a) / a)
    cell_size = min((cell.width - 2 * a) / nx, (cell.height - 2 * a) / ny)
    phi_d = min(0.5, phi_cap)
    nu_dense = (2 * math.sqrt(math.pi) * phi_d / (math.pi * a * a) * 2 * a
                * pair_correlation(phi_d, dim=2) * 0.5 * a_omega)  # fmt: skip
    dt_auto = min(period / 20, cell_size / (4 * a_omega), 0.1 / nu_dense)
    if dt_max is None:
        dt_max = dt_auto
    check_range("dt_max", dt_max, 0.0, math.inf, lo_open=True, hi_open=True)
    periods_per_chunk = max(1, math.floor(steps_per_chunk * dt_max / period))
    dt = periods_per_chunk * period / steps_per_chunk
    if dt > dt_max * (1 + 1e-12):
        # one period needs more steps than a chunk holds: use one period per chunk
        raise ParameterError(
            "steps_per_chunk", steps_per_chunk, f"[{math.ceil(period / dt_max)}, inf) for dt_max"
        )
    t_chunk = steps_per_chunk * dt
    n_transient = math.ceil(transient / t_chunk - 1e-9)
    per_batch = max(1, math.ceil(duration / t_chunk / n_batches - 1e-9))
    n_measure = per_batch * n_batches
    weight = cell.n_particles / n_sim
    mass, q = cell.mass, cell.q
    inertia = q * mass * a * a

    par = {
        "width": cell.width, "height": cell.height, "radius": a, "mass": mass, "q": q,
        "inertia": inertia, "e": cell.restitution, "beta0": cell.beta0, "mu": cell.mu,
        "alpha": cell.wall_restitution, "wall_beta0": wall_beta0, "wall_mu": wall_mu,
        "amp": amplitude, "omega": omega, "dt": dt, "weight": weight, "hot_layer": hot_layer,
        "v_range": 4.0 * a_omega, "w_range": 2.0 * a_omega / a, "phi_cap": phi_cap,
        "transfer": cell.diameter * (1 + cell.restitution) / (2 * cell.restitution)
        if collisional_transfer else 0.0,
    }  # fmt: skip
    cfg = (
        ("n_steps", steps_per_chunk), ("n_bins", n_bins), ("n_hist", n_hist), ("nx", nx),
        ("ny", ny), ("rule", rule), ("wall_rule", wall),
        ("slots", max(16, n_sim // 64)), ("max_rounds", 24),
        ("index_bits", max(1, (n_sim - 1).bit_length())), ("root_iterations", 6),
    )  # fmt: skip
    chunk = chunk_function(cfg)
    p = {k: jnp.asarray(v, dtype=jnp.float64) for k, v in par.items()}

    # initial state: uniform positions, Gaussian velocities of rms A omega / 2 per component
    k_x, k_y, k_v, k_w, k_run = jax.random.split(key, 5)
    v0 = 0.5 * a_omega
    state = {
        "x": jax.random.uniform(k_x, (n_sim,), minval=a, maxval=cell.width - a),
        "y": jax.random.uniform(k_y, (n_sim,), minval=a, maxval=cell.height - a),
        "v": v0 * jax.random.normal(k_v, (n_sim, 2)),
        "w": 0.3 * v0 / a * jax.random.normal(k_w, (n_sim,)),
        "key": k_run,
        "step": jnp.zeros((), jnp.int64),
    }
    e_start = float(
        jnp.sum(0.5 * mass * state["v"] ** 2) + jnp.sum(0.5 * inertia * state["w"] ** 2)
    )

    params = {
        "cell": cell.as_dict(), "amplitude": amplitude, "frequency": frequency,
        "a_omega": a_omega, "n_sim": n_sim, "weight": weight, "dt": dt,
        "steps_per_chunk": steps_per_chunk, "periods_per_chunk": periods_per_chunk,
        "transient": n_transient * t_chunk, "duration": n_measure * t_chunk,
        "n_batches": n_batches, "rule": rule, "wall": wall, "wall_beta0": wall_beta0,
        "wall_mu": wall_mu, "hot_layer": hot_layer, "n_bins": n_bins, "n_hist": n_hist,
        "collision_cells": [nx, ny], "collision_cell_size": cell_size, "phi_cap": phi_cap,
        "crossing_norm": crossing_norm, "collisional_transfer": bool(collisional_transfer),
        "key": np.asarray(jax.random.key_data(key)).ravel().tolist()
        if jnp.issubdtype(key.dtype, jax.dtypes.prng_key) else np.asarray(key).ravel().tolist(),
    }  # fmt: skip

    res = run_chunked(
        lambda s, i: chunk(s, p),
        state,
        n_transient + n_measure,
        checkpoint=checkpoint,
        meta=params,
        progress=progress,
        desc=desc,
    )
    done = res.completed - n_transient
    if done < 2:
        if res.interrupted:
            raise KeyboardInterrupt
        raise ParameterError("duration", duration, "long enough for two measured chunks")
    return _analyse(res.outputs, n_transient, done, par, params, e_start, res.interrupted)


def _analyse(out, n_transient, done, par, params, e_start, interrupted):
    """Turn the per-chunk tallies into a :class:`VibratedCellResult`."""
    nb_req = params["n_batches"]
    per_batch = max(1, done // nb_req)
    n_batches = max(2, min(nb_req, done // per_batch))
    use = slice(n_transient, n_transient + n_batches * per_batch)

    def batched(x):
        x = np.asarray(x[use], float)
        return x.reshape(n_batches, per_batch, *x.shape[1:]).sum(axis=1)

    bins, cold, hist, hot = (batched(out[k]) for k in ("bins", "cold", "hist", "hot"))
    energy, counts = batched(out["energy"]), batched(out["counts"])
    steps = params["steps_per_chunk"] * per_batch  # steps per batch
    t_batch = steps * par["dt"]
    w, mass, inertia, a = par["weight"], par["mass"], par["inertia"], par["radius"]
    height, width = par["height"], par["width"]
    nb = params["n_bins"]
    edges = np.linspace(0.0, height, nb + 1)
    y = 0.5 * (edges[1:] + edges[:-1])
    dyb = height / nb
    n_real = params["cell"]["n_particles"]

    def prof(k, factor):
        return _jackknife(lambda b: factor * _safe_div(b[:, k], b[:, 0]), bins)

    # leave-one-out totals hold n_batches - 1 batches: normalise by their own sample count
    phi, phi_err = _jackknife(
        lambda b: b[:, 0] / b[:, 0].sum() * n_real * math.pi * a * a / (width * dyb), bins
    )
    t_x, t_x_err = prof(1, mass)
    t_y, t_y_err = prof(2, mass)
    t_rot, t_rot_err = prof(3, inertia)
    u, u_err = prof(4, 1.0)
    empty = bins[:, :, 0].sum(axis=0) == 0
    phi = np.where(empty, np.nan, phi)

    def cold_stats(c):
        tx, ty, tr = mass * c[1] / c[0], mass * c[2] / c[0], inertia * c[3] / c[0]
        return np.array([tx, ty, tr, 0.5 * (tx + ty), ty / tx, 0.5 * (tx + ty) / tr])

    cs, cs_err = _jackknife(cold_stats, cold)
    names = ("T_x", "T_y", "T_rot", "T_tr", "ratio_yx", "ratio_tr_rot")
    cold_d = {}
    for k, name in enumerate(names):
        cold_d[name] = float(cs[k])
        cold_d[name + "_err"] = float(cs_err[k])

    n_hot, n_hot_err = _jackknife(lambda h, b: 0.5 * h / b[:, 0].sum() * n_real, hot, bins)

    norm = params["crossing_norm"]

    def crossing(b):
        ph = _safe_div(b[:, 0], np.where(b[:, 0] > 0, 1.0, 0.0) * b[:, 0].sum())
        return crossing_hot_layer(y, ph, _safe_div(b[:, 4], b[:, 0]), height, norm=norm)

    hh, hh_err = _jackknife(crossing, bins)

    def n_at_crossing(b):
        hc = crossing(b)
        if not np.isfinite(hc):
            return np.nan
        return _count_below(edges, b[:, 0] / b[:, 0].sum() * n_real, hc)

    nhc, nhc_err = _jackknife(n_at_crossing, bins)

    dists = {}
    for k, (name, umax) in enumerate(
        (("vx", par["v_range"]), ("vy", par["v_range"]), ("w", par["w_range"]))
    ):
        he = np.linspace(-umax, umax, params["n_hist"] + 1)
        centres = 0.5 * (he[1:] + he[:-1])
        width_h = he[1] - he[0]
        pdf, pdf_err = _jackknife(lambda h, c, dh=width_h: h / (c[0] * dh), hist[:, k], cold)
        m2 = cold_d["T_rot"] / inertia if name == "w" else cold_d["T_" + name[1]] / mass
        dists[name] = (centres, pdf, pdf_err, m2)

    # energy balance: powers of the N-disk gas (W)
    powers = energy * w / t_batch  # (n_batches, 3)
    pw = {}
    for k, name in enumerate(("injected", "lateral", "collisions")):
        pw[name] = float(powers[:, k].mean())
        pw[name + "_err"] = float(powers[:, k].std(ddof=1) / math.sqrt(n_batches))
    bal = powers.sum(axis=1)
    pw["balance"] = float(bal.mean())
    pw["balance_err"] = float(bal.std(ddof=1) / math.sqrt(n_batches))
    e_kin = np.asarray(out["e_kin"], float)
    e_prev = np.concatenate([[e_start], e_kin[:-1]])
    tallies = np.asarray(out["energy"], float).sum(axis=1)
    pw["closure"] = float(np.max(np.abs(e_kin - e_prev - tallies)) * w)
    pw["kinetic_energy"] = float(e_kin[use].mean() * w)

    c = counts.sum(axis=0)
    t_total = t_batch * n_batches
    rates = {
        "collisions": float(2 * c[2] * w / n_real / t_total),
        "wall_hits": float((c[0] + c[1]) * w / n_real / t_total),
        "clamped": int(c[3]),
        "prob_overflow": int(c[4]),
    }
    params = dict(params, n_batches=n_batches, duration=t_total)
    return VibratedCellResult(
        params=params, y=y, y_edges=edges, phi=phi, phi_err=phi_err, T_x=t_x, T_x_err=t_x_err,
        T_y=t_y, T_y_err=t_y_err, T_rot=t_rot, T_rot_err=t_rot_err, mean_abs_vy=u,
        mean_abs_vy_err=u_err, cold=cold_d, n_hot=float(n_hot), n_hot_err=float(n_hot_err),
        hot_layer_crossing=float(hh), hot_layer_crossing_err=float(hh_err),
        n_hot_crossing=float(nhc), n_hot_crossing_err=float(nhc_err), distributions=dists,
        energy=pw, rates=rates,
        batches={"bins": bins, "cold": cold, "hot": hot, "energy": energy, "counts": counts},
        interrupted=interrupted,
    )  # fmt: skip


def run_table1_case(case, key, **kwargs) -> VibratedCellResult:
    """:func:`run` for one :class:`granmf.experiment.Table1Run` (its cell, ``A`` and ``nu``)."""
    return run(case.cell, case.amplitude, case.frequency, key, **kwargs)


#: the name under which :func:`run` is exported at the top level (``granmf.run_vibrated_cell``)
run_vibrated_cell = run


def flux_balance_check(cells, a_omega, results) -> dict:
    """Cross-check of the flux balance, Eq. (13), against simulated cold-zone temperatures.

    ``cells`` (one :class:`~granmf.experiment.Cell` per point), ``a_omega`` (m/s) and
    ``results`` (:class:`VibratedCellResult`) are parallel sequences.  For every point the
    simulated ``N_H`` (layer ``H_H`` = the run's ``hot_layer``), ``H_H`` and ``R_T`` are fed
    into :func:`granmf.fluxbalance.cold_zone_temperature` with ``r`` and with ``r_e``
    (Eq. 14); then, for each number of disks, the occupancy ``N_H`` is fitted to the
    simulated ``(A omega, T_y)`` points (weights: their standard errors) with
    :func:`granmf.fluxbalance.fit_flux_balance`.

    Returns ``{"points": [...], "fits": [...]}`` (JSON-ready; temperatures in J): each point
    has ``T_y_sim``, ``T_y_err``, ``n_hot``, ``hot_layer``, ``ratio_yx``, ``T_y_eq13_r``,
    ``T_y_eq13_re`` and the relative residuals ``(sim - eq13)/eq13``; each fit has the
    fitted ``n_hot`` and its ``stderr`` next to the simulated mean ``n_hot``, the residuals
    (J) and ``chi2``/``dof``.
    """
    from ..fluxbalance import cold_zone_temperature, fit_flux_balance

    points = []
    for cell, aw, res in zip(cells, a_omega, results, strict=True):
        hh = res.params["hot_layer"]
        c = cell.replace(hot_layer=hh)
        ty, ty_err = res.cold["T_y"], res.cold["T_y_err"]
        rt = res.cold["ratio_yx"]
        pred = {
            key: float(cold_zone_temperature(c, aw, n_hot=res.n_hot, ratio_yx=rt,
                                             effective_restitution=eff))
            for key, eff in (("T_y_eq13_r", False), ("T_y_eq13_re", True))
        }  # fmt: skip
        points.append({
            "n_particles": cell.n_particles, "A_omega": float(aw), "T_y_sim": ty,
            "T_y_err": ty_err, "n_hot": res.n_hot, "n_hot_err": res.n_hot_err,
            "hot_layer": hh, "ratio_yx": rt, **pred,
            "rel_residual_r": ty / pred["T_y_eq13_r"] - 1.0,
            "rel_residual_re": ty / pred["T_y_eq13_re"] - 1.0,
        })  # fmt: skip
    fits = []
    for n in sorted({p["n_particles"] for p in points}):
        sel = [k for k, p in enumerate(points) if p["n_particles"] == n]
        cell = cells[sel[0]].replace(hot_layer=points[sel[0]]["hot_layer"])
        aw = np.array([points[k]["A_omega"] for k in sel])
        ty = np.array([points[k]["T_y_sim"] for k in sel])
        err = np.array([points[k]["T_y_err"] for k in sel])
        rt = np.array([points[k]["ratio_yx"] for k in sel])
        nh = np.array([points[k]["n_hot"] for k in sel])
        for eff in (False, True):
            fit = fit_flux_balance(
                cell,
                aw,
                ty,
                ratio_yx=rt,
                free=("n_hot",),
                sigma=err,
                n_hot=float(nh.mean()),
                effective_restitution=eff,
            )
            fits.append({
                "n_particles": n, "effective_restitution": eff,
                "n_hot": fit.estimates["n_hot"], "n_hot_stderr": fit.stderr["n_hot"],
                "n_hot_simulated": float(nh.mean()), "residuals": fit.residuals.tolist(),
                "A_omega": aw.tolist(), "chi2": fit.chi2, "dof": fit.dof,
                "fitted_T_y": fit.predict(aw).tolist(),
            })  # fmt: skip
    return {"points": points, "fits": fits}
