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
    The pairing is a random affine permutation ``k -> (a k + b) mod P`` (``P >= N`` prime,
    cycle-walked into ``[0, N)``) of the stored order, and the state is kept in the permuted
    order, so a step costs one gather and no sort; ``pairing="random"`` uses a full
    ``jax.random.permutation`` instead (slow, for cross-checks).

Thermostat
    After the collisions of a step each velocity component receives an independent Gaussian
    kick of variance ``H dt / m`` (the mean kick removed and the rest rescaled by
    ``sqrt(N/(N-1))``, so total momentum stays zero and ``d T_tr/dt = H`` exactly in the
    mean): the ``H`` of Eq. (1), power ``(d/2) H`` per particle.  ``H = 0`` is free cooling.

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
from dataclasses import dataclass, field
from functools import partial

import numpy as np
from scipy.optimize import brentq

from .._jax import jax, jnp
from ..collision import RULES, collide
from ..models import pair_correlation
from ..params import Material, ParameterError, check_dim, check_packing, check_range
from ._checkpoint import run_chunked

__all__ = [
    "DSMCResult",
    "GasState",
    "HomogeneousGas",
    "balance_ratio",
    "enskog_collision_frequency",
    "init",
    "run_homogeneous",
    "step",
]

#: ``int dn Theta(-g.n) |g.n| / |g|`` over unit normals: 2 for disks, pi for spheres.
_KERNEL_NORM = {2: 2.0, 3: math.pi}
#: ``<|g|> / sqrt(T/m)`` for the Maxwellian relative velocity (variance 2T/m per component).
_MEAN_REL_SPEED = {2: math.sqrt(math.pi), 3: 4.0 / math.sqrt(math.pi)}


def _number_density(phi, radius, dim):
    if dim == 2:
        return phi / (math.pi * radius**2)
    return phi / (4.0 / 3.0 * math.pi * radius**3)


def _kappa(phi, radius, dim):
    """``n sigma^(d-1) g2 k_d`` (m^-1): the collision frequency per unit relative speed."""
    n = _number_density(phi, radius, dim)
    return n * (2.0 * radius) ** (dim - 1) * pair_correlation(phi, dim=dim) * (_KERNEL_NORM[dim])


def enskog_collision_frequency(T_tr, *, phi, radius, mass, dim: int = 2):
    """Enskog collision frequency per particle of a Maxwellian gas (1/s).

    ``nu = kappa <|g|>``: 2D ``2 n sigma g2 sqrt(pi T_tr/m)``, 3D
    ``4 n sigma^2 g2 sqrt(pi T_tr/m)``; ``T_tr`` per degree of freedom (J), ``radius`` (m),
    ``mass`` (kg).  This is the inverse Enskog time of the paper's Eq. (3) with
    ``<v> = sqrt(pi T/(2m))`` for 2D disks.
    """
    dim = check_dim(dim)
    check_packing(phi, dim)
    check_range("radius", radius, 0.0, math.inf, lo_open=True)
    check_range("mass", mass, 0.0, math.inf, lo_open=True)
    check_range("T_tr", T_tr, 0.0, math.inf)
    return _kappa(phi, radius, dim) * _MEAN_REL_SPEED[dim] * np.sqrt(np.asarray(T_tr) / mass)


@dataclass(frozen=True)
class HomogeneousGas:
    """Physical parameters of a homogeneous DSMC run (immutable).

    Parameters
    ----------
    material:
        :class:`granmf.Material` (``e``, ``beta0``, ``mu``, ``q``).
    rule:
        Tangential restitution rule of :func:`granmf.collide`: ``"constant"``,
        ``"walton-translational"`` or ``"walton"``.
    phi:
        Packing (area/volume) fraction, entering ``g2`` and the number density.
    radius, mass:
        Particle radius ``a`` (m) and mass ``m`` (kg); default the paper's brass disks
        (``sigma = 6 mm``, ``m = 4.6e-4 kg``).
    drive:
        ``H`` of Eq. (1) (J/s, ``>= 0``): ``d T_tr/dt`` supplied by the white-noise
        thermostat; ``0`` is free cooling.
    dim:
        2 (disks) or 3 (spheres).
    majorant_factor:
        ``g_max`` multiplier ``>= 1``; values above 1 shorten the step (and lower the
        acceptance) to check the time-splitting error of the thermostat.
    pairing:
        ``"affine"`` (default, a random affine permutation per step) or ``"random"`` (a full
        random permutation per step).
    """

    material: Material
    rule: str = "walton"
    phi: float = 0.166
    radius: float = 3.0e-3
    mass: float = 4.6e-4
    drive: float = 0.0
    dim: int = 2
    majorant_factor: float = 1.0
    pairing: str = "affine"

    def __post_init__(self):
        if not isinstance(self.material, Material):
            raise ParameterError("material", self.material, "a granmf.Material")
        if self.rule not in RULES:
            raise ParameterError("rule", self.rule, "{" + ", ".join(RULES) + "}")
        check_dim(self.dim)
        check_packing(self.phi, self.dim)
        check_range("radius", self.radius, 0.0, math.inf, lo_open=True)
        check_range("mass", self.mass, 0.0, math.inf, lo_open=True)
        check_range("drive", self.drive, 0.0, math.inf)
        check_range("majorant_factor", self.majorant_factor, 1.0, math.inf)
        if self.pairing not in ("affine", "random"):
            raise ParameterError("pairing", self.pairing, "{affine, random}")

    @property
    def inertia(self) -> float:
        """Moment of inertia ``I = q m a^2`` (kg m^2)."""
        return self.material.q * self.mass * self.radius**2

    @property
    def kappa(self) -> float:
        """Collision frequency per unit relative speed, ``n sigma^(d-1) g2 k_d`` (1/m)."""
        return _kappa(self.phi, self.radius, self.dim)

    def collision_frequency(self, T_tr):
        """Maxwellian Enskog collision frequency per particle at ``T_tr`` (1/s)."""
        return enskog_collision_frequency(
            T_tr, phi=self.phi, radius=self.radius, mass=self.mass, dim=self.dim
        )

    def meanfield_params(self):
        """The same gas as :class:`granmf.meanfield.MeanFieldParams` (for Eq. (1))."""
        from ..meanfield import MeanFieldParams

        return MeanFieldParams(self.material, self.phi, self.radius, self.mass, self.dim)

    def steady_temperature_guess(self) -> float:
        """Rough steady ``T_tr`` (J) of a driven gas, used as the default initial condition.

        Energy balance ``H = (1 - r_e^2) nu(T) T / d`` of smooth particles with the effective
        restitution ``r_e^2 = e^2 - q (1 - beta0^2) / (1 + 2q - beta0)`` of McNamara & Luding
        (the paper's Eq. (14)).  Only a starting point: the run relaxes to the true state.
        """
        m = self.material
        re2 = m.e**2 - m.q * (1.0 - m.beta0**2) / (1.0 + 2.0 * m.q - m.beta0)
        loss = max(1.0 - re2, 1e-3)
        nu1 = self.kappa * _MEAN_REL_SPEED[self.dim] / math.sqrt(self.mass)
        return (self.drive * self.dim / (loss * nu1)) ** (2.0 / 3.0)


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class GasState:
    """State of the simulated gas (a JAX pytree).

    ``x``: ``(N, d + r)`` array, each row a particle's velocity (m/s, ``d`` components)
    followed by its angular velocity (rad/s, ``r`` = 1 in 2D, 3 in 3D); stored in an
    arbitrary (shuffled) order.  ``key``: the ``jax.random`` key.  ``time``: physical time (s).
    """

    x: jax.Array
    key: jax.Array
    time: jax.Array = field(default_factory=lambda: jnp.zeros(()))

    @property
    def v(self):
        """Translational velocities (m/s), shape ``(..., N, d)``."""
        return _split(self.x, 2 if self.x.shape[-1] == 3 else 3)[0]

    @property
    def w(self):
        """Angular velocities (rad/s): ``(..., N)`` in 2D, ``(..., N, 3)`` in 3D."""
        return _split(self.x, 2 if self.x.shape[-1] == 3 else 3)[1]


def _split(x, dim):
    v = x[..., :dim]
    w = x[..., dim] if dim == 2 else x[..., dim:]
    return v, w


def _join(v, w, dim):
    return jnp.concatenate([v, w[..., None] if dim == 2 else w], axis=-1)


def _moments(x, gas):
    """``{T_tr, T_rot, v4 = <|v|^4>, w4 = <|w|^4>, vw = <|v|^2 |w|^2>}`` of a state (SI)."""
    v, w = _split(x, gas.dim)
    v2 = jnp.sum(v * v, axis=-1)
    w2 = w * w if gas.dim == 2 else jnp.sum(w * w, axis=-1)
    return {
        "T_tr": gas.mass * jnp.mean(v2) / gas.dim,
        "T_rot": gas.inertia * jnp.mean(w2) / (1 if gas.dim == 2 else 3),
        "v4": jnp.mean(v2 * v2),
        "w4": jnp.mean(w2 * w2),
        "vw": jnp.mean(v2 * w2),
    }


def init(gas: HomogeneousGas, n: int, key, *, T_tr=None, T_rot=None) -> GasState:
    """A Maxwellian initial state of ``n`` particles at exactly ``T_tr`` and ``T_rot`` (J).

    Velocities and angular velocities are Gaussian, the total momentum is removed and both
    temperatures are rescaled to the requested values.  Defaults: for a driven gas
    ``T_tr = gas.steady_temperature_guess()``; for free cooling ``T_tr = 1e-5`` J (the order
    of ``m (A omega)^2`` in the paper's cell); ``T_rot = T_tr``.  ``key`` is a ``jax.random``
    key (or an int seed).
    """
    n = _check_n(n)
    if T_tr is None:
        T_tr = gas.steady_temperature_guess() if gas.drive > 0 else 1.0e-5
    if T_rot is None:
        T_rot = T_tr
    check_range("T_tr", T_tr, 0.0, math.inf, lo_open=True)
    check_range("T_rot", T_rot, 0.0, math.inf)
    key = _as_key(key)
    key, kv, kw = jax.random.split(key, 3)
    d, r = gas.dim, (1 if gas.dim == 2 else 3)
    v = jax.random.normal(kv, (n, d))
    v = v - jnp.mean(v, axis=0)
    w = jax.random.normal(kw, (n, r))
    v = v * jnp.sqrt(T_tr * d / (gas.mass * jnp.mean(jnp.sum(v * v, axis=-1))))
    w_scale = jnp.sqrt(T_rot * r / (gas.inertia * jnp.mean(jnp.sum(w * w, axis=-1))))
    w = w * jnp.where(T_rot > 0, w_scale, 0.0)
    return GasState(x=jnp.concatenate([v, w], axis=-1), key=key, time=jnp.zeros(()))


def _check_n(n) -> int:
    if isinstance(n, bool) or not float(n).is_integer():
        raise ParameterError("n", n, "an integer >= 2")
    n = int(n)
    if n < 2:
        raise ParameterError("n", n, "[2, inf) particles")
    return n


def _as_key(key):
    if isinstance(key, (int, np.integer)):
        return jax.random.key(int(key))
    return key


def _next_prime(n: int) -> int:
    """The smallest prime ``>= max(n, 2)``."""
    p = max(int(n), 2)
    while any(p % d == 0 for d in range(2, math.isqrt(p) + 1)):
        p += 1
    return p


def _sample_normals(g, u, dim, xp=jnp):
    """Unit normals ``n`` with density ``Theta(-g.n) |g.n|`` given ``g`` (shape ``(P, d)``).

    2D: ``n = -cos(t) g_hat + sin(t) g_perp`` with ``sin(t) = 2u - 1`` (density ``cos(t)/2``
    on ``|t| < pi/2``).  3D: ``n = -normalize(g_hat + s)`` with ``s`` uniform on the sphere
    (Lambert's cosine law).  ``u`` holds 1 (2D) or 2 (3D) uniforms per pair; ``xp`` is
    ``jax.numpy`` or ``numpy``.  Returns ``(n, |g|)``.
    """
    gabs = xp.sqrt(xp.sum(g * g, axis=-1))
    pos = gabs > 0
    safe = xp.where(pos, gabs, 1.0)
    ex = xp.asarray([1.0] + [0.0] * (dim - 1))
    ghat = xp.where(pos[..., None], g / safe[..., None], ex)
    if dim == 2:
        s = 2.0 * u[..., 0] - 1.0
        c = xp.sqrt(xp.maximum(1.0 - s * s, 0.0))
        perp = xp.stack([-ghat[..., 1], ghat[..., 0]], axis=-1)
        return -c[..., None] * ghat + s[..., None] * perp, gabs
    z = 2.0 * u[..., 0] - 1.0
    ph = 2.0 * math.pi * u[..., 1]
    rho = xp.sqrt(xp.maximum(1.0 - z * z, 0.0))
    s = xp.stack([rho * xp.cos(ph), rho * xp.sin(ph), z], axis=-1)
    m = ghat + s
    mn = xp.sqrt(xp.sum(m * m, axis=-1))
    ok = mn > 1e-12
    m = xp.where(ok[..., None], m / xp.where(ok, mn, 1.0)[..., None], ghat)
    return -m, gabs


def _pair_order(key, n, pairing):
    """Index array of the new storage order; positions ``(2k, 2k+1)`` form the pairs.

    ``"affine"``: ``y -> (a y + b) mod P`` with ``P >= n`` prime, ``a`` uniform in
    ``[1, P)`` and ``b`` in ``[0, P)``, restricted to ``[0, n)`` by cycle walking (re-apply
    until the image is ``< n``), a bijection of ``[0, n)``.  A prime modulus matters: modulo
    an even ``n`` every multiplier is odd and the pairing would always match even with odd
    positions, conserving the staggered spin sum (an O(1/N) artefact in free cooling).
    """
    if pairing == "random":
        return jax.random.permutation(key, n)
    p = _next_prime(n)
    ka, kb = jax.random.split(key)
    a = jax.random.randint(ka, (), 1, p, dtype=jnp.int64)
    b = jax.random.randint(kb, (), 0, p, dtype=jnp.int64)
    y = (a * jnp.arange(n, dtype=jnp.int64) + b) % p
    if p == n:
        return y
    return jax.lax.while_loop(
        lambda y: jnp.any(y >= n), lambda y: jnp.where(y >= n, (a * y + b) % p, y), y
    )


def _uniform(key, shape):
    """Uniforms in ``(0, 1)`` from one 32-bit word each: ``(k + 1/2) 2^-32`` (float64).

    Half the random bits of ``jax.random.uniform`` in float64; the 2^-32 granularity biases
    an acceptance probability by less than 1e-9.
    """
    bits = jax.random.bits(key, shape, dtype=jnp.uint32)
    return (bits.astype(jnp.float64) + 0.5) * 2.0**-32


def _step_arrays(x, v2max, key, consts, gas: HomogeneousGas):
    """One DSMC step on the state array; returns ``(x, dt, accepted, gamma, gamma12)``.

    ``v2max = max |v_i|^2`` (total momentum zero) gives the majorant ``g_max = 2 sqrt(v2max)``
    of every ``|v_i - v_j|``.
    ``gamma``/``gamma12`` are the impact angles (rad, between ``n`` and the contact / the
    translational relative velocity) of all candidate pairs, ``accepted`` their mask.
    """
    n, dim = x.shape[0], gas.dim
    e, beta0, mu, q = consts["e"], consts["beta0"], consts["mu"], consts["q"]
    k_pair, k_u, k_kick = jax.random.split(key, 3)
    x = x[_pair_order(k_pair, n, gas.pairing)]
    n_pairs = n // 2
    pairs = x[: 2 * n_pairs].reshape(n_pairs, 2, x.shape[1])
    x1, x2 = pairs[:, 0], pairs[:, 1]
    v1, w1 = _split(x1, dim)
    v2, w2 = _split(x2, dim)
    g = v1 - v2
    u = _uniform(k_u, (n_pairs, dim))
    nrm, gabs = _sample_normals(g, u[:, 1:], dim)
    g_max = 2.0 * gas.majorant_factor * jnp.sqrt(v2max)
    accepted = u[:, 0] * g_max < gabs
    v1n, v2n, w1n, w2n = collide(
        v1, v2, w1, w2, nrm, e=e, beta0=beta0, mu=mu, q=q, radius=gas.radius, rule=gas.rule
    )
    sel = accepted[:, None]
    x1 = jnp.where(sel, _join(v1n, w1n, dim), x1)
    x2 = jnp.where(sel, _join(v2n, w2n, dim), x2)
    pairs = jnp.stack([x1, x2], axis=1).reshape(2 * n_pairs, x.shape[1])
    x = pairs if n % 2 == 0 else jnp.concatenate([pairs, x[2 * n_pairs :]], axis=0)
    dt = (2 * n_pairs / n) / (consts["kappa"] * jnp.where(g_max > 0, g_max, jnp.inf))
    if gas.drive > 0:
        # float32 normals (half the random bits, float32 erfinv): tails cut at ~5.4 sigma,
        # which lowers the kick variance by ~2e-6 relative; the state stays float64
        kick = jax.random.normal(k_kick, (n, dim), dtype=jnp.float32).astype(jnp.float64)
        kick = (kick - jnp.mean(kick, axis=0)) * math.sqrt(n / (n - 1))
        v, w = _split(x, dim)
        x = _join(v + kick * jnp.sqrt(consts["drive"] * dt / gas.mass), w, dim)
    gn = -jnp.sum(g * nrm, axis=-1)
    gc = g - gas.radius * _cross(w1 + w2, nrm, dim)
    gc_abs = jnp.sqrt(jnp.sum(gc * gc, axis=-1))
    gamma = jnp.arccos(jnp.clip(-gn / jnp.where(gc_abs > 0, gc_abs, 1.0), -1.0, 1.0))
    gamma12 = jnp.arccos(jnp.clip(-gn / jnp.where(gabs > 0, gabs, 1.0), -1.0, 1.0))
    return x, dt, accepted, gamma, gamma12


def _cross(w, nrm, dim):
    if dim == 2:
        return w[..., None] * jnp.stack([-nrm[..., 1], nrm[..., 0]], axis=-1)
    return jnp.cross(w, nrm)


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
    """``gas`` with the traced parameters zeroed, as the static (hashable) jit argument."""
    return HomogeneousGas(
        material=Material(e=0.5, beta0=0.0, mu=math.inf, q=gas.material.q),
        rule=gas.rule,
        phi=0.0,
        radius=gas.radius,
        mass=gas.mass,
        drive=1.0 if gas.drive > 0 else 0.0,
        dim=gas.dim,
        majorant_factor=gas.majorant_factor,
        pairing=gas.pairing,
    )


def _advance(carry, consts, static):
    """One step of the scan carry ``(x, key, time)``: the new carry, the step's record
    (``dt``, ``collisions``, ``time`` and the :func:`_moments`) and the
    ``(accepted, gamma, gamma12)`` of its candidate pairs."""
    x, key, time = carry
    key, sub = jax.random.split(key)
    v2max = jnp.max(jnp.sum(_split(x, static.dim)[0] ** 2, axis=-1))
    x, dt, accepted, gamma, gamma12 = _step_arrays(x, v2max, sub, consts, static)
    record = {"dt": dt, "collisions": jnp.sum(accepted), "time": time + dt}
    record.update(_moments(x, static))
    return (x, key, time + dt), record, (accepted, gamma, gamma12)


@partial(jax.jit, static_argnums=0)
def _jit_step(static, consts, state):
    (x, key, time), record, _ = _advance((state.x, state.key, state.time), consts, static)
    return GasState(x=x, key=key, time=time), record


#: Histogram ranges: velocity components and angular velocities in thermal units.
_HIST_RANGE = 5.0


def _histograms(x, accepted, gamma, gamma12, gas: HomogeneousGas, bins: int):
    """Counts of ``v_i / sqrt(T_tr/m)``, ``w / sqrt(T_rot/I)`` and of the accepted impact
    angles ``gamma``, ``gamma12`` (``bins`` bins on ``[-5, 5]`` and ``[pi/2, pi]``)."""
    v, w = _split(x, gas.dim)
    mom = _moments(x, gas)
    T_tr, T_rot = mom["T_tr"], mom["T_rot"]
    vs = (v / jnp.sqrt(T_tr / gas.mass)).ravel()
    ws = (w / jnp.sqrt(jnp.where(T_rot > 0, T_rot, 1.0) / gas.inertia)).ravel()
    r = (-_HIST_RANGE, _HIST_RANGE)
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
    (impact angles of the chunk's last step)."""

    def body(carry, _):
        carry, record, _ = _advance(carry, consts, static)
        return carry, record

    carry, series = jax.lax.scan(body, (x, key, time), None, length=steps - 1)
    (x, key, time), last, pair_info = _advance(carry, consts, static)
    series = {k: jnp.concatenate([series[k], last[k][None]]) for k in series}
    return x, key, time, series, _histograms(x, *pair_info, static, bins)


@partial(jax.jit, static_argnums=(0, 5, 6))
def _jit_chunk(static, consts, x, key, time, steps, bins):
    """The chunk of every replica (vmapped over the leading axis of ``x``, ``key``, ``time``)."""
    f = partial(_chunk, static, consts, steps=steps, bins=bins)
    return jax.vmap(f)(x, key, time)


_SERIES = ("time", "dt", "collisions", "T_tr", "T_rot", "v4", "w4", "vw")
_HISTS = ("hist_v", "hist_w", "hist_gamma", "hist_gamma12")


@dataclass(frozen=True)
class DSMCResult:
    """Output of :func:`run_homogeneous`: per-step time series, histograms and the final state.

    Series (shape ``(steps, replicas)``): ``time`` (s, end of step), ``dt`` (s),
    ``collisions`` (accepted pairs), ``T_tr``, ``T_rot`` (J), ``v4`` = ``<|v|^4>``,
    ``w4`` = ``<|w|^4>``, ``vw`` = ``<|v|^2 |w|^2>``.

    Histograms (counts summed over chunks and replicas): ``hist_v`` (velocity components in
    units of ``sqrt(T_tr/m)``) and ``hist_w`` (angular velocities in units of
    ``sqrt(T_rot/I)``) on ``edges_v``; ``hist_gamma`` and ``hist_gamma12`` (impact angle, rad,
    between ``n`` and the contact / the translational relative velocity, of the accepted
    collisions of each chunk's last step) on ``edges_gamma``.

    ``state``: the final :class:`GasState` (replica axis first).  ``interrupted``: True if
    stopped by Ctrl-C (the series then hold the completed chunks).
    """

    gas: HomogeneousGas
    n: int
    series: dict
    hists: dict
    state: GasState
    interrupted: bool = False

    def __getattr__(self, name):
        if name in _SERIES:
            return self.series[name]
        if name in _HISTS:
            return self.hists[name]
        raise AttributeError(name)

    @property
    def steps(self) -> int:
        """Number of completed steps."""
        return self.series["dt"].shape[0]

    @property
    def edges_v(self):
        bins = self.hists["hist_v"].shape[-1]
        return np.linspace(-_HIST_RANGE, _HIST_RANGE, bins + 1)

    @property
    def edges_gamma(self):
        bins = self.hists["hist_gamma"].shape[-1]
        return np.linspace(0.5 * math.pi, math.pi, bins + 1)

    def acceptance(self) -> float:
        """Fraction of candidate pairs accepted."""
        return float(
            self.series["collisions"].sum()
            / (self.steps * self.series["dt"].shape[1] * (self.n // 2))
        )

    def _batches(self, discard: float, batches: int):
        """Time-weighted batch means ``{name: (replicas * batches,)}`` over the retained
        steps (the first fraction ``discard`` of the steps dropped as transient)."""
        check_range("discard", discard, 0.0, 1.0, hi_open=True)
        if isinstance(batches, bool) or int(batches) < 2:
            raise ParameterError("batches", batches, "an integer >= 2")
        start = int(discard * self.steps)
        keep = (self.steps - start) // batches * batches
        if keep < batches:
            raise ParameterError("discard", discard, f"a value leaving >= {batches} steps")
        sl = slice(start, start + keep)

        def b(a):
            return a[sl].reshape(batches, keep // batches, -1)

        dt = b(self.series["dt"])
        tsum = dt.sum(axis=1)
        means = {
            k: (b(self.series[k]) * dt).sum(axis=1) / tsum
            for k in ("T_tr", "T_rot", "v4", "w4", "vw")
        }
        means["rate"] = 2.0 * b(self.series["collisions"]).sum(axis=1) / (self.n * tsum)
        return {k: v.ravel() for k, v in means.items()}

    def steady(self, *, discard: float = 0.5, batches: int = 20) -> dict:
        """Steady-state averages with standard errors (batch means; replicas pooled).

        Returns ``{name: (mean, stderr)}`` for ``T_tr``, ``T_rot`` (J), ``ratio`` =
        ``T_tr/T_rot``, ``collision_rate`` (collisions per particle per second), ``nu_enskog``
        (the Maxwellian Enskog frequency at the measured ``T_tr``), ``a2`` and ``a2_rot``
        (Sonine coefficients of the velocity and angular-velocity distributions:
        ``a2 = d/(d+2) <v^4>/<v^2>^2 - 1``, ``a2_rot = r/(r+2) <w^4>/<w^2>^2 - 1``) and
        ``corr_vw = <v^2 w^2>/(<v^2><w^2>) - 1`` (translation-rotation correlation; the mean
        field assumes 0).
        The time-weighted means discard the first fraction ``discard`` of the steps.
        """
        m = self._batches(discard, batches)
        d, r = self.gas.dim, (1 if self.gas.dim == 2 else 3)
        v2 = m["T_tr"] * d / self.gas.mass
        w2 = m["T_rot"] * r / self.gas.inertia
        values = {
            "T_tr": m["T_tr"],
            "T_rot": m["T_rot"],
            "ratio": m["T_tr"] / m["T_rot"],
            "collision_rate": m["rate"],
            "nu_enskog": self.gas.collision_frequency(m["T_tr"]),
            "a2": d / (d + 2.0) * m["v4"] / v2**2 - 1.0,
            "a2_rot": r / (r + 2.0) * m["w4"] / w2**2 - 1.0,
            "corr_vw": m["vw"] / (v2 * w2) - 1.0,
        }
        return {
            k: (float(np.mean(v)), float(np.std(v, ddof=1) / math.sqrt(v.size)))
            for k, v in values.items()
        }

    def summary(self, *, discard: float = 0.5, batches: int = 20) -> dict:
        """JSON-ready summary: ``ratio``, ``ratio_err``, ``T_tr``, ``T_rot``, ``collisions``,
        ``collision_rate`` (per particle, 1/s), ``a2`` (steady averages for a driven gas; for
        free cooling the final temperatures and the ratio of the last batch)."""
        s = self.steady(discard=discard, batches=batches)
        out = {
            "ratio": s["ratio"][0],
            "ratio_err": s["ratio"][1],
            "T_tr": s["T_tr"][0],
            "T_rot": s["T_rot"][0],
            "collisions": int(self.series["collisions"].sum()),
            "collision_rate": s["collision_rate"][0],
            "a2": s["a2"][0],
        }
        if self.gas.drive == 0:
            out["T_tr"] = float(self.series["T_tr"][-1].mean())
            out["T_rot"] = float(self.series["T_rot"][-1].mean())
        return out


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
    n = _check_n(n)
    for name, value in (("steps", steps), ("replicas", replicas), ("chunk", chunk), ("bins", bins)):
        if isinstance(value, bool) or not float(value).is_integer() or value < 1:
            raise ParameterError(name, value, "an integer >= 1")
    steps, replicas, chunk, bins = int(steps), int(replicas), int(chunk), int(bins)
    chunk = min(chunk, steps)
    if steps % chunk:
        raise ParameterError("steps", steps, f"a multiple of chunk={chunk}")
    key = _as_key(key)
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
        out = {**{s: series[s].T for s in _SERIES}, **{h: hists[h].sum(axis=0) for h in _HISTS}}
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
        series = {s: np.zeros((0, replicas)) for s in _SERIES}
        hists = {h: np.zeros(bins) for h in _HISTS}
    else:
        series = {s: res.outputs[s].reshape(-1, replicas) for s in _SERIES}
        hists = {h: res.outputs[h].sum(axis=0) for h in _HISTS}
    state = GasState(x=res.state["x"], key=res.state["key"], time=res.state["time"])
    return DSMCResult(
        gas=gas, n=n, series=series, hists=hists, state=state, interrupted=res.interrupted
    )


def balance_ratio(gas: HomogeneousGas, v, w, *, seed=0, pairs: int = 200_000, groups: int = 20):
    """``T_tr/T_rot`` at which a velocity sample's collisions stop feeding the rotations.

    The steady state of a driven gas has ``dT_rot/dt = 0``: the collision-weighted mean
    rotational energy change ``<Delta E_rot>_c`` vanishes (Eq. (1), second line).  The mean
    field evaluates it for independent Maxwellian ``v`` and ``w``, which gives
    ``T_tr/T_rot = C/B'``; here it is evaluated exactly (Monte Carlo) on the given sample
    ``v`` (``(N, d)``, m/s) and ``w`` (rad/s): pairs drawn uniformly, normals from the
    collision kernel, each pair weighted by ``|g|``, the angular velocities scaled by
    ``lam`` until ``<Delta E_rot>_c = 0``.  The result is ``T_tr / (lam^2 T_rot)``.

    Applied to a DSMC state it must reproduce the DSMC ratio; applied to the same state
    with ``w`` shuffled across particles (translation-rotation correlations removed) or to a
    Gaussian sample, it separates the effects of the non-Gaussian shape (``a2``) and of the
    correlations from the mean-field approximation.  Returns ``(ratio, stderr)``, the
    standard error by the jackknife over ``groups`` groups of pairs (it covers the Monte
    Carlo error of the pairs, not the sampling error of the state).  numpy; ``seed`` seeds it.
    """
    v = np.asarray(v, float)
    w = np.asarray(w, float)
    n = _check_n(v.shape[0])
    d = gas.dim
    rng = np.random.default_rng(seed)
    i = rng.integers(0, n, pairs)
    j = (i + rng.integers(1, n, pairs)) % n  # uniform partner j != i
    g = v[i] - v[j]
    nrm, gabs = _sample_normals(g, rng.random((pairs, d - 1)), d, xp=np)
    m = gas.material
    kw = {"e": m.e, "beta0": m.beta0, "mu": m.mu, "q": m.q, "radius": gas.radius}
    T_tr = gas.mass * np.mean(np.sum(v * v, axis=-1)) / d
    r = 1 if d == 2 else 3
    T_rot = gas.inertia * np.mean(np.sum(np.reshape(w * w, (n, -1)), axis=-1)) / r

    def collide_all(lam):
        """Per-pair ``|g| Delta(w1^2 + w2^2)`` with the angular velocities scaled by ``lam``."""
        w1, w2 = lam * w[i], lam * w[j]
        _, _, w1n, w2n = collide(v[i], v[j], w1, w2, nrm, rule=gas.rule, **kw)
        return gabs * np.reshape(w1n**2 + w2n**2 - w1**2 - w2**2, (pairs, -1)).sum(axis=-1)

    group = np.arange(pairs) % groups

    def f(loglam):
        return float(np.sum(collide_all(math.exp(loglam))))

    if f(-8.0) <= 0 or f(8.0) >= 0:
        raise ParameterError("w", "sample", "a state whose rotation balance has a root")
    root = brentq(f, -8.0, 8.0, xtol=1e-12)
    # jackknife: per-group productions on a fine grid around the root (0.5 % spacing in lam,
    # linear interpolation error < 1e-5), each leave-one-out root interpolated on it
    grid = root + np.linspace(-0.2, 0.2, 81)
    per_group = np.array([np.bincount(group, collide_all(math.exp(x)), groups) for x in grid])
    loo = []
    for k in range(groups):
        prod = per_group.sum(axis=1) - per_group[:, k]
        i = np.flatnonzero(np.diff(np.sign(prod)) < 0)
        if i.size == 0:
            raise ParameterError("pairs", pairs, "more pairs (the jackknife lost the root)")
        i = i[0]
        loo.append(grid[i] + (grid[i + 1] - grid[i]) * prod[i] / (prod[i] - prod[i + 1]))
    loo = T_tr / (np.exp(2.0 * np.array(loo)) * T_rot)
    err = math.sqrt((groups - 1) / groups * np.sum((loo - loo.mean()) ** 2))
    return T_tr / (math.exp(2.0 * root) * T_rot), err
