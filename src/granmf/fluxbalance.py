"""Hot/cold energy-flux balance of the vibrated cell, Eqs. (2)-(14) of Grasselli et al.

The cell (:class:`granmf.experiment.Cell`) is split into two "hot" layers of thickness
``H_H`` along the vibrating top and bottom walls, each holding on average ``N_H`` disks, and a
"cold" bulk of height ``H_C = d_v - 2 H_H`` with ``N_C = N - 2 N_H`` disks.  Energy is
injected by wall collisions in the hot layers (Eqs. 6-12) and dissipated by disk-disk
collisions in the cold zone (Eqs. 2-5); the balance gives the cold-zone temperature along the
vibration, ``T_y ∝ m (A omega)^2`` (Eq. 13), with the effective restitution ``r_e`` of
McNamara & Luding (Eq. 14) accounting for the tangential dissipation.

Conventions: SI units; temperatures are energies per degree of freedom (J),
``T = m <v_x^2 + v_y^2> / 2``, ``T_y = m <v_y^2>``, ``T_x = m <v_x^2>``, ``R_T = T_y / T_x``.
Fluxes are powers (J/s) of the whole cell; the dissipated flux is returned positive.

The functions implement the *consistently derived* forms (``docs/fluxbalance.md``, re-derived
with sympy in ``tests/test_fluxbalance.py``).  Two printed intermediate results are each a
factor 2 too small -- the uniform instead of collision-weighted average in (2), hence (4) and
(5), and the ``N_H/2`` incoming particles of (7), hence (10) and (12) -- and the two factors
cancel, so the printed balance (13) is the derived one.  ``printed=True`` returns the paper's
printed intermediate form where it differs.  The printed Maxwellian (9) is not normalised (its
integrals (11) are those of the normalised one) and the linear term of (6) lacks a factor
``alpha`` (it averages out over the wall phase).

Model assumptions (the paper's): Maxwellian cold-zone velocities; wall collisions counted at
the rate ``v_y f(v_y)`` of a fixed plane, at a uniformly distributed wall phase, without
repeated collisions; sinusoidal wall velocity ``V = A omega cos(omega t)``; the anisotropy
enters the dissipation only through ``T = (T_x + T_y)/2``; ``g_2`` is Henderson's 2D value
(:func:`granmf.models.pair_correlation`).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from .experiment import TABLE1, Cell
from .models import pair_correlation
from .params import CLOSE_PACKING, ParameterError, check_finite, check_range

__all__ = [
    "FIT_PARAMETERS",
    "WALL_MODELS",
    "ColdZone",
    "FluxBalanceFit",
    "FluxBalancePrediction",
    "anisotropic_dissipated_flux",
    "cold_zone",
    "cold_zone_temperature",
    "default_n_hot",
    "default_ratio_yx",
    "dissipated_flux",
    "effective_restitution",
    "energy_loss_per_collision",
    "enskog_collision_frequency",
    "fit_flux_balance",
    "injected_flux",
    "maxwellian",
    "predict",
    "reduced_wall_flux",
    "velocity_moments",
    "wall_energy_change",
    "wall_flux_density",
    "wall_injected_flux",
]

#: Free parameters :func:`fit_flux_balance` understands.
FIT_PARAMETERS = ("n_hot", "hot_layer", "wall_restitution")

_G2_AT = ("cold", "nominal")


# --------------------------------------------------------------------------- validation
def _positive(name, value):
    value = np.asarray(value, dtype=float)
    check_range(name, value, 0.0, math.inf, lo_open=True, hi_open=True)
    return value


def _check_n_hot(cell: Cell, n_hot):
    return float(check_range("n_hot", n_hot, 0.0, cell.n_particles / 2))


def _hot_density(n_hot, hot_layer, printed):
    """``N_H/H_H`` (1/m), or the paper's ``N_H/(2 H_H)`` when ``printed``."""
    check_range("n_hot", n_hot, 0.0, math.inf, hi_open=True)
    return n_hot / _positive("hot_layer", hot_layer) / (2 if printed else 1)


# --------------------------------------------------------------------------- the two zones
@dataclass(frozen=True)
class ColdZone:
    """The cold bulk of a cell: ``n_particles`` = N_C = N - 2 N_H, ``height`` = H_C =
    d_v - 2 H_H (m), ``area`` = S_C = H_C d_h (m^2), ``number_density`` = N_C / S_C (1/m^2)
    and ``area_fraction`` = N_C pi sigma^2 / (4 S_C)."""

    n_particles: float
    height: float
    area: float
    number_density: float
    area_fraction: float


def cold_zone(cell: Cell, n_hot: float) -> ColdZone:
    """The cold zone of ``cell`` when each hot layer holds ``n_hot`` = N_H disks on average.

    ``0 <= N_H <= N/2`` (else :class:`~granmf.ParameterError`).  Section "Comparison with
    existing theories" of the paper, before Eq. (2).
    """
    n_hot = _check_n_hot(cell, n_hot)
    height = cell.height - 2 * cell.hot_layer
    area = height * cell.width
    disk = math.pi * cell.diameter**2 / 4
    n_cold = cell.n_particles - 2 * n_hot
    if n_cold * disk / area >= CLOSE_PACKING[2]:
        least = (cell.n_particles - CLOSE_PACKING[2] * area / disk) / 2
        raise ParameterError(
            "n_hot",
            n_hot,
            f"({least:.4g}, {cell.n_particles / 2:g}] (cold zone below close "
            f"packing with H_H = {cell.hot_layer:g} m)",
        )
    density = n_cold / area
    return ColdZone(n_cold, height, area, density, density * disk)


def _g2(cell: Cell, zone: ColdZone, g2_at: str) -> float:
    if g2_at not in _G2_AT:
        raise ParameterError("g2_at", g2_at, str(set(_G2_AT)))
    phi = zone.area_fraction if g2_at == "cold" else cell.area_fraction
    return float(pair_correlation(phi))


# --------------------------------------------------------------------------- dissipation
def energy_loss_per_collision(temperature, restitution, *, printed: bool = False):
    """Mean kinetic-energy change per disk-disk collision ``Delta E_pp`` (J, negative), Eq. (2).

    ``Delta E_pp = -(m/4) (1 - r^2) <(g.n)^2>`` for the relative velocity ``g``; averaged
    over *collisions* of Maxwellian disks at temperature ``T`` (J), whose rate is weighted by
    ``|g.n|``, ``<(g.n)^2> = 4 T/m`` and ``Delta E_pp = -(1 - r^2) T``.  ``printed=True``
    gives the paper's ``-(1 - r^2) T / 2``, the *uniform* average ``<(g.n)^2> = 2 T/m``.
    Rotations are neglected here (see :func:`effective_restitution`).
    """
    temperature = np.asarray(temperature, dtype=float)
    check_range("temperature", temperature, 0.0, math.inf, hi_open=True)
    check_range("restitution", restitution, 0.0, 1.0)
    loss = (1 - restitution**2) * temperature
    return -loss / 2 if printed else -loss


def enskog_collision_frequency(number_density, temperature, *, diameter, mass, g2):
    """Enskog collision frequency of one disk ``f_E`` (1/s), Eq. (3).

    ``f_E = sqrt(2 pi) n sigma g_2 sqrt(<v^2>) = 2 sqrt(pi) n sigma g_2 sqrt(T/m)`` for a 2D
    Maxwellian gas of number density ``n >= 0`` (1/m^2) at temperature ``T`` (J, per degree of
    freedom), disks of diameter ``sigma`` (m) and mass ``m`` (kg).  The paper's ``<v>`` must
    be read as the rms speed ``sqrt(<v^2>) = sqrt(2T/m)``.  The number of collisions per unit
    time among ``N`` disks is ``f_E^N = N f_E / 2``.
    """
    number_density = np.asarray(number_density, dtype=float)
    check_range("number_density", number_density, 0.0, math.inf, hi_open=True)
    temperature = np.asarray(temperature, dtype=float)
    check_range("temperature", temperature, 0.0, math.inf, hi_open=True)
    _positive("diameter", diameter)
    _positive("mass", mass)
    _positive("g2", g2)
    return 2 * math.sqrt(math.pi) * number_density * diameter * g2 * np.sqrt(temperature / mass)


def _loss_factor(cell: Cell, effective: bool) -> float:
    """``1 - r^2`` or, with the tangential dissipation of Eq. (14), ``1 - r_e^2``."""
    loss = 1 - cell.restitution**2
    if effective:
        loss += _tangential_loss(cell.beta0, cell.q)
    return loss


def dissipated_flux(
    cell: Cell,
    temperature,
    *,
    n_hot: float,
    effective_restitution: bool = False,
    g2_at: str = "cold",
    printed: bool = False,
):
    """Power dissipated by disk-disk collisions in the cold zone ``Q_d`` (J/s, >= 0), Eq. (4).

    ``Q_d = f_E^N |Delta E_pp| = N_C^2/(H_C d_h) (1 - r^2) sigma g_2 sqrt(pi/m) T^{3/2}``
    from Eqs. (2)-(3) with the cold-zone density ``N_C/S_C`` at temperature ``T`` (J).  This
    is ``N_C G (1 - r^2)/4 T^{3/2}`` with the mean-field rate ``G`` of Eq. (1).

    ``effective_restitution``: use ``r_e`` of Eq. (14) instead of ``r`` (default False, as
    Eq. (4) is written; :func:`cold_zone_temperature` defaults to True, as Fig. 11).  ``g2_at``:
    ``"cold"`` evaluates ``g_2`` at the cold-zone area fraction (consistent with the density
    used), ``"nominal"`` at the cell's mean area fraction.  ``printed=True``: the paper's
    Eq. (4), half of this (see :func:`energy_loss_per_collision`).
    """
    zone = cold_zone(cell, n_hot)
    g2 = _g2(cell, zone, g2_at)
    temperature = np.asarray(temperature, dtype=float)
    rate = (
        zone.n_particles
        / 2
        * enskog_collision_frequency(
            zone.number_density, temperature, diameter=cell.diameter, mass=cell.mass, g2=g2
        )
    )
    loss = _loss_factor(cell, effective_restitution) * temperature
    return rate * (loss / 2 if printed else loss)


def _mean_temperature(temperature_y, ratio_yx):
    """``T = (T_x + T_y)/2 = (1 + 1/R_T) T_y / 2`` (J)."""
    ratio_yx = _positive("ratio_yx", ratio_yx)
    return (1 + 1 / ratio_yx) * np.asarray(temperature_y, dtype=float) / 2


def anisotropic_dissipated_flux(
    cell: Cell,
    temperature_y,
    *,
    n_hot: float,
    ratio_yx,
    effective_restitution: bool = False,
    g2_at: str = "cold",
    printed: bool = False,
):
    """``Q_d`` (J/s) of an anisotropic cold zone, Eq. (5): Eq. (4) at ``T = (1 + 1/R_T) T_y/2``,

    ``Q_d = N_C^2/(H_C d_h) (1 - r^2)/2 sigma g_2 sqrt(pi/(2m)) T_y^{3/2} (1 + 1/R_T)^{3/2}``
    with ``T_y`` (J) and ``R_T = T_y/T_x > 0``; options as :func:`dissipated_flux`
    (``printed=True``: the paper's Eq. (5), half of this).
    """
    temperature = _mean_temperature(temperature_y, ratio_yx)
    return dissipated_flux(
        cell,
        temperature,
        n_hot=n_hot,
        effective_restitution=effective_restitution,
        g2_at=g2_at,
        printed=printed,
    )


# --------------------------------------------------------------------------- tangential loss
def _tangential_loss(beta0, q):
    """``r^2 - r_e^2 = q (1 - beta0^2) / (1 + 2q - beta0)`` (dimensionless, >= 0)."""
    return q * (1 - beta0**2) / (1 + 2 * q - beta0)


def effective_restitution(e, beta0, q=0.5):
    """Effective normal restitution ``r_e = sqrt(e^2 - q (1 - beta0^2)/(1 + 2q - beta0))``,
    Eq. (14) (McNamara & Luding, Phys. Rev. E 58, 2247 (1998)), dimensionless.

    ``1 - r_e^2`` is the translational energy lost per collision (in units of ``T``) by rough
    disks with constant tangential restitution ``beta0`` and moment-of-inertia factor ``q``
    once the rotational temperature has reached its steady ratio
    ``T_rot/T_tr = q (1 + beta0)/(1 + 2q - beta0)`` (model A, 1/1.53 for the paper's disks):
    normal loss ``(1 - e^2) T`` plus tangential loss ``q (1 - beta0^2)/(1 + 2q - beta0) T``
    (collision-weighted averages, derived in ``tests/test_fluxbalance.py``).  The paper's
    disks give ``r_e = 0.4620``.  Raises :class:`~granmf.ParameterError` when ``e`` is so
    small that ``r_e^2 < 0``.
    """
    check_range("e", e, 0.0, 1.0)
    check_range("beta0", beta0, -1.0, 1.0)
    check_range("q", q, 0.0, 1.0, lo_open=True)
    tangential = _tangential_loss(np.asarray(beta0, dtype=float), np.asarray(q, dtype=float))
    square = np.asarray(e, dtype=float) ** 2 - tangential
    if np.any(square < 0):
        raise ParameterError(
            "e", e, f"e^2 >= q (1 - beta0^2)/(1 + 2q - beta0) = {np.max(tangential):.6g}"
        )
    return np.sqrt(square)


# --------------------------------------------------------------------------- injection
def wall_energy_change(v_y, wall_velocity, *, wall_restitution, mass, printed: bool = False):
    """Kinetic-energy change of a disk hitting a moving wall ``Delta E(v_y, V)`` (J), Eq. (6).

    ``v_y`` (m/s) is the disk velocity towards the wall and ``wall_velocity`` ``V`` (m/s) the
    wall velocity along the same axis (``V < 0``: the wall moves into the gas).  The rule
    ``v' - V = -alpha (v_y - V)`` gives
    ``Delta E = m/2 [(1+alpha)^2 V^2 - 2 alpha (1+alpha) V v_y - (1 - alpha^2) v_y^2]``.
    ``printed=True``: the paper's linear term ``-2 (1+alpha) V v_y`` (lacking ``alpha``).
    """
    alpha = check_range("wall_restitution", wall_restitution, 0.0, 1.0)
    _positive("mass", mass)
    v, V = np.asarray(v_y, dtype=float), np.asarray(wall_velocity, dtype=float)
    check_finite("v_y", v)
    check_finite("wall_velocity", V)
    linear = 2 * (1 + alpha) * (1 if printed else alpha)
    return mass / 2 * ((1 + alpha) ** 2 * V**2 - linear * V * v - (1 - alpha**2) * v**2)


def wall_flux_density(
    v_y, wall_velocity, *, n_hot, hot_layer, wall_restitution, mass, printed: bool = False
):
    """Energy flux into the gas at one wall from disks of velocity ``v_y``, ``h_dr`` (J/s
    once multiplied by the dimensionless ``f(v_y) dv_y``), Eq. (7):
    ``h_dr = (N_H/H_H) v_y Delta E(v_y, V)``.

    ``N_H`` disks in a layer of thickness ``H_H`` (m) and width ``d_h`` hit the wall at the
    rate ``(N_H/(H_H d_h)) d_h v_y f(v_y) dv_y`` for ``v_y > 0``; the restriction to
    ``v_y > 0`` in Eq. (8) already selects the incoming half, so ``printed=True`` (the paper's
    ``N_H/(2 H_H)``, "N_H/2 particles going towards the wall") counts it twice.
    """
    density = _hot_density(n_hot, hot_layer, printed)
    delta = wall_energy_change(
        v_y, wall_velocity, wall_restitution=wall_restitution, mass=mass, printed=printed
    )
    return density * np.asarray(v_y, dtype=float) * delta


def maxwellian(v_y, temperature_y, mass):
    """Normalised 1D Maxwellian ``f(v_y) = (2 pi <v_y^2>)^{-1/2} exp(-v_y^2 / (2 <v_y^2>))``
    (s/m), ``<v_y^2> = T_y/m``; Eq. (9) as intended (the printed exponent ``-v_y^2/<v_y^2>``
    makes ``int f = 1/sqrt 2``)."""
    variance = _positive("temperature_y", temperature_y) / _positive("mass", mass)
    v = np.asarray(v_y, dtype=float)
    return np.exp(-(v**2) / (2 * variance)) / np.sqrt(2 * math.pi * variance)


def velocity_moments(temperature_y, mass):
    """Half-range moments ``I_i = int_0^inf v^i f(v) dv`` of :func:`maxwellian`, Eq. (11):
    ``I_1 = sqrt(T_y/(2 pi m))`` (m/s), ``I_2 = T_y/(2m)`` (m^2/s^2),
    ``I_3 = sqrt(2/pi) (T_y/m)^{3/2}`` (m^3/s^3); ``T_y`` in J, ``m`` in kg."""
    s2 = _positive("temperature_y", temperature_y) / _positive("mass", mass)
    return np.sqrt(s2 / (2 * math.pi)), s2 / 2, math.sqrt(2 / math.pi) * s2**1.5


def wall_injected_flux(
    wall_velocity, temperature_y, *, n_hot, hot_layer, wall_restitution, mass, printed=False
):
    """Power injected at one wall moving at ``V`` (m/s) into a gas at ``T_y`` (J),
    ``H_dr(V) = int_0^inf h_dr f dv_y`` (J/s), Eqs. (8) and (10):

    ``H_dr(V) = m/2 (N_H/H_H) [(1+alpha)^2 V^2 I_1 - 2 alpha (1+alpha) V I_2
    - (1 - alpha^2) I_3]`` with the moments of Eq. (11).  ``printed=True``: the paper's (10),
    with prefactor ``m/4`` and linear coefficient ``2 (1+alpha)``.
    """
    alpha = check_range("wall_restitution", wall_restitution, 0.0, 1.0)
    i1, i2, i3 = velocity_moments(temperature_y, mass)
    V = np.asarray(wall_velocity, dtype=float)
    check_finite("wall_velocity", V)
    linear = 2 * (1 + alpha) * (1 if printed else alpha)
    density = _hot_density(n_hot, hot_layer, printed)
    return (
        mass / 2 * density * ((1 + alpha) ** 2 * V**2 * i1 - linear * V * i2 - (1 - alpha**2) * i3)
    )


def injected_flux(
    cell: Cell,
    a_omega,
    temperature_y,
    *,
    n_hot: float,
    printed: bool = False,
    wall_model: str = "fixed-plane",
):
    """Power injected by the two walls, averaged over the phase of ``V = A omega cos(omega t)``
    (J/s), Eq. (12):

    ``H_dr = m (N_H/H_H) [(1+alpha)^2 (A omega)^2/2 I_1 - (1 - alpha^2) I_3]``
    ``= m (N_H/H_H) [(1+alpha)^2 (A omega)^2/2 sqrt(T_y/(2 pi m))
    - (1 - alpha^2) sqrt(2/pi) (T_y/m)^{3/2}]``, since ``<V> = 0`` and
    ``<V^2> = (A omega)^2/2`` (the printed ``(V_dr)^2`` is this average).  ``a_omega`` (m/s)
    is the peak wall velocity, ``T_y`` (J); ``printed=True``: the paper's (12), half of this.

    ``wall_model="moving"``: disks hit the moving wall at the relative rate ``v_y - V``
    (only if ``v_y > max(0, V)``), see :func:`reduced_wall_flux`; ``"fixed-plane"`` (the
    paper's) counts them at the rate ``v_y`` of a fixed plane.
    """
    n_hot = _check_n_hot(cell, n_hot)
    a_omega = _positive("a_omega", a_omega)
    if wall_model != "fixed-plane":
        _check_wall_model(wall_model)
        if printed:
            raise ParameterError("printed", printed, "False with wall_model='moving'")
        speed = np.sqrt(_positive("temperature_y", temperature_y) / cell.mass)
        phi = reduced_wall_flux(a_omega / speed, cell.wall_restitution, wall_model=wall_model)
        return 2 * n_hot / cell.hot_layer * cell.mass * speed**3 * phi
    rms = a_omega / math.sqrt(2)
    # H_dr(V) is quadratic in V: its phase average is the mean over V = +-sqrt(<V^2>)
    kw = dict(
        n_hot=n_hot,
        hot_layer=cell.hot_layer,
        wall_restitution=cell.wall_restitution,
        mass=cell.mass,
        printed=printed,
    )
    # two walls times the mean over the two signs
    return sum(wall_injected_flux(sign * rms, temperature_y, **kw) for sign in (1.0, -1.0))


#: Wall-collision models of :func:`reduced_wall_flux`.
WALL_MODELS = ("fixed-plane", "moving")


def _check_wall_model(wall_model):
    if wall_model not in WALL_MODELS:
        raise ParameterError("wall_model", wall_model, str(set(WALL_MODELS)))


@functools.cache
def _phase_nodes(n: int = 48):
    """Gauss-Legendre nodes and weights of ``(1/pi) int_0^pi d psi`` split at ``pi/2``."""
    x, w = np.polynomial.legendre.leggauss(n)
    psi = np.concatenate([(x + 1) * math.pi / 4, (x + 3) * math.pi / 4])
    return psi, np.concatenate([w, w]) / 4


def _moving_wall_energy(wall, alpha):
    """``int_{max(0,X)}^inf (u - X) Delta E(u, X) g(u) du / (m s^3)`` for a standard normal
    ``g`` and a wall at reduced velocity ``X = V/s`` (closed form in erfc)."""
    from scipy.special import erfc

    low = np.maximum(wall, 0.0)
    gauss = np.exp(-(low**2) / 2) / math.sqrt(2 * math.pi)
    tail = erfc(low / math.sqrt(2)) / 2
    j0, j1, j2, j3 = tail, gauss, low * gauss + tail, (low**2 + 2) * gauss
    a0, a1, a2 = (1 + alpha) ** 2 * wall**2 / 2, -alpha * (1 + alpha) * wall, -(1 - alpha**2) / 2
    return a2 * j3 + (a1 - wall * a2) * j2 + (a0 - wall * a1) * j1 - wall * a0 * j0


def reduced_wall_flux(x, wall_restitution, *, wall_model: str = "fixed-plane"):
    """Phase-averaged power injected at one wall in units of ``(N_H/H_H) m s^3``,
    ``s = sqrt(T_y/m)``, as a function of ``x = A omega / s`` (dimensionless).

    ``"fixed-plane"`` (Eq. 12 per wall): ``[(1+alpha)^2 x^2 / (2 sqrt(2 pi))
    - (1 - alpha^2) sqrt(2/pi)] / 2``.  ``"moving"``: incoming disks (``v_y > 0``) collide
    with the wall moving at ``V = A omega cos psi`` at the rate ``(v_y - V) f(v_y)`` when
    ``v_y > V``, the energy change of Eq. (6), averaged over the phase by Gauss-Legendre
    quadrature (double collisions still neglected).  Both agree at ``x -> 0``; at the paper's
    ``x ~ 2`` the moving wall injects more.
    """
    x = np.asarray(x, dtype=float)
    check_range("x", x, 0.0, math.inf, hi_open=True)
    alpha = check_range("wall_restitution", wall_restitution, 0.0, 1.0)
    _check_wall_model(wall_model)
    if wall_model == "fixed-plane":
        return ((1 + alpha) ** 2 * x**2 / 4 - (1 - alpha**2)) / math.sqrt(2 * math.pi)
    psi, weights = _phase_nodes()
    return _moving_wall_energy(x[..., None] * np.cos(psi), alpha) @ weights


# --------------------------------------------------------------------------- the balance
def _dissipation_coefficient(cell, *, n_hot, ratio_yx, effective, g2_at):
    """``D = N_C^2/(H_C d_h) sigma g_2 (1 - r^2)/2 (1 + 1/R_T)^{3/2}`` (1/m), so that
    Eq. (5) reads ``Q_d = D sqrt(pi/(2m)) T_y^{3/2}``."""
    zone = cold_zone(cell, n_hot)
    loss = _loss_factor(cell, effective) * (1 + 1 / _positive("ratio_yx", ratio_yx)) ** 1.5
    return zone.n_particles**2 / zone.area * cell.diameter * _g2(cell, zone, g2_at) * loss / 2


def _temperature_coefficient(cell, *, n_hot, ratio_yx, effective, g2_at, wall_model):
    """``T_y / (m (A omega)^2)`` (dimensionless, an array over ``ratio_yx``): Eq. (13) for
    the fixed-plane wall, else the root of ``reduced_wall_flux(x) = c`` with ``x^2 =
    m (A omega)^2 / T_y`` and ``c`` the reduced dissipation."""
    _check_wall_model(wall_model)
    dissipation = _dissipation_coefficient(
        cell, n_hot=n_hot, ratio_yx=ratio_yx, effective=effective, g2_at=g2_at
    )
    hot_density = n_hot / cell.hot_layer
    alpha = cell.wall_restitution
    if wall_model == "fixed-plane":
        return (hot_density / 2 * (1 + alpha) ** 2) / (
            math.pi * dissipation + 2 * hot_density * (1 - alpha**2)
        )
    if hot_density == 0:
        return np.zeros_like(dissipation)
    # 2 (N_H/H_H) m s^3 phi(x) = Q_d = D sqrt(pi/(2m)) (m s^2)^{3/2}: phi(x) = c
    target = math.sqrt(math.pi / 2) * dissipation / (2 * hot_density)
    return np.vectorize(lambda c: _moving_wall_root(c, alpha) ** -2, otypes=[float])(target)


def _moving_wall_root(target, alpha):
    """``x > 0`` with ``reduced_wall_flux(x, alpha, wall_model="moving") = target >= 0``."""
    from scipy.optimize import brentq

    def excess(x):
        return float(reduced_wall_flux(x, alpha, wall_model="moving")) - target

    hi = 1.0
    while excess(hi) < 0:
        hi *= 2
    return brentq(excess, 0.0, hi, xtol=1e-15, rtol=1e-13)


def cold_zone_temperature(
    cell: Cell,
    a_omega,
    *,
    n_hot: float,
    ratio_yx,
    effective_restitution: bool = True,
    g2_at: str = "cold",
    wall_model: str = "fixed-plane",
):
    """Steady cold-zone temperature along the vibration ``T_y`` (J), Eq. (13):

    ``T_y = (N_H/(2 H_H)) (1+alpha)^2 m (A omega)^2 / [N_C^2/(H_C d_h) pi sigma g_2
    (1 - r^2)/2 (1 + 1/R_T)^{3/2} + 2 (N_H/H_H) (1 - alpha^2)]``,

    the root of injection (12) = dissipation (5).  ``a_omega`` (m/s, > 0) and ``ratio_yx``
    (``R_T = T_y/T_x > 0``) broadcast against each other; ``n_hot`` = N_H in [0, N/2].
    ``effective_restitution=True`` (the paper's Fig. 11) replaces ``r`` by ``r_e`` of
    Eq. (14); ``g2_at`` as in :func:`dissipated_flux`.  The printed (13) coincides with this
    derivation (``docs/fluxbalance.md``).  ``wall_model="moving"`` balances (5) with the
    moving-wall injection of :func:`injected_flux` instead (a numerical root; still
    ``T_y ∝ m (A omega)^2``, the only velocity scale).
    """
    a_omega = _positive("a_omega", a_omega)
    n_hot = _check_n_hot(cell, n_hot)
    coefficient = _temperature_coefficient(
        cell,
        n_hot=n_hot,
        ratio_yx=ratio_yx,
        effective=effective_restitution,
        g2_at=g2_at,
        wall_model=wall_model,
    )
    with np.errstate(over="ignore"):
        temperature = coefficient * cell.mass * a_omega**2
    finite = np.isfinite(temperature)
    if not np.all(finite):
        bad = float(np.broadcast_to(a_omega, finite.shape)[~finite].flat[0])
        raise ParameterError("a_omega", bad, "speeds whose T_y = m (A omega)^2 is finite")
    return temperature


# --------------------------------------------------------------------------- defaults
def default_n_hot(cell: Cell) -> float:
    """The uniform-density hot-layer occupancy ``N_H = N H_H / d_v`` (disks per layer).

    The paper measures N_H from its density profiles but does not print it; its Fig. 8 shows
    the hot layers *depleted*, so this is an upper estimate -- pass the measured value.
    """
    return cell.n_particles * cell.hot_layer / cell.height


def default_ratio_yx(cell: Cell) -> float:
    """The mean ``R_T = T_y/T_x`` of the paper's Table 1 runs with ``cell.n_particles`` disks
    (3.127 for 24 disks, 5.930 for 12); :class:`~granmf.ParameterError` for other N."""
    ratios = [run.ty_over_tx for run in TABLE1 if run.n_particles == cell.n_particles]
    if not ratios:
        raise ParameterError(
            "ratio_yx", None, "required: Table 1 gives R_T only for N = 12 and 24 disks"
        )
    return float(np.mean(ratios))


class _Balance:
    """Eq. (13) at the parameters stored in a prediction or a fit."""

    def predict(self, a_omega, ratio_yx=None):
        """``T_y`` (J) at peak wall velocities ``a_omega`` (m/s) and ``ratio_yx`` (default:
        the stored ``R_T``, a scalar or one per stored point)."""
        return cold_zone_temperature(
            self.cell,
            a_omega,
            n_hot=self.n_hot,
            ratio_yx=self.ratio_yx if ratio_yx is None else ratio_yx,
            effective_restitution=self.effective_restitution,
            g2_at=self.g2_at,
            wall_model=self.wall_model,
        )


@dataclass(frozen=True)
class FluxBalancePrediction(_Balance):
    """``T_y`` (J) of Eq. (13) at the peak wall velocities ``a_omega`` (m/s) of ``cell``.

    ``coefficient = T_y/(A omega)^2`` (J s^2/m^2; an array if ``ratio_yx`` is),
    ``restitution`` the disk-disk restitution used (``r`` or ``r_e``).
    """

    cell: Cell
    n_hot: float
    ratio_yx: np.ndarray
    effective_restitution: bool
    g2_at: str
    wall_model: str
    a_omega: np.ndarray
    temperature_y: np.ndarray
    restitution: float

    @property
    def coefficient(self):
        return self.temperature_y / self.a_omega**2

    @property
    def temperature_x(self):
        """``T_x = T_y/R_T`` (J)."""
        return self.temperature_y / self.ratio_yx

    def parameters(self) -> dict:
        """JSON-ready description of the inputs."""
        ratio = self.ratio_yx
        return {
            "phi": self.cell.area_fraction,
            "n_particles": self.cell.n_particles,
            "n_hot": self.n_hot,
            "ratio_yx": float(ratio) if ratio.ndim == 0 else ratio.tolist(),
            "hot_layer": self.cell.hot_layer,
            "effective_restitution": self.effective_restitution,
            "restitution_used": self.restitution,
            "g2_at": self.g2_at,
            "wall_model": self.wall_model,
        }


def predict(
    cell: Cell,
    a_omega,
    *,
    n_hot: float | None = None,
    ratio_yx=None,
    effective_restitution: bool = True,
    g2_at: str = "cold",
    wall_model: str = "fixed-plane",
) -> FluxBalancePrediction:
    """:func:`cold_zone_temperature` bundled with its inputs; ``n_hot=None`` takes
    :func:`default_n_hot`, ``ratio_yx=None`` :func:`default_ratio_yx`."""
    n_hot = default_n_hot(cell) if n_hot is None else n_hot
    ratio = np.asarray(default_ratio_yx(cell) if ratio_yx is None else ratio_yx, dtype=float)
    a_omega = _positive("a_omega", a_omega)
    options = dict(effective_restitution=bool(effective_restitution), g2_at=g2_at)
    t_y = cold_zone_temperature(
        cell, a_omega, n_hot=n_hot, ratio_yx=ratio, wall_model=wall_model, **options
    )
    used = float(_cell_effective_restitution(cell)) if effective_restitution else cell.restitution
    return FluxBalancePrediction(
        cell=cell,
        n_hot=float(n_hot),
        ratio_yx=ratio,
        wall_model=wall_model,
        a_omega=a_omega,
        temperature_y=t_y,
        restitution=used,
        **options,
    )


def _cell_effective_restitution(cell: Cell) -> float:
    """:func:`effective_restitution` of the cell's disks (0.462 for the paper's)."""
    return float(effective_restitution(cell.restitution, cell.beta0, cell.q))


# --------------------------------------------------------------------------- fitting
@dataclass(frozen=True)
class FluxBalanceFit(_Balance):
    """Least-squares fit of Eq. (13) to measured ``(A omega, T_y)`` points.

    ``estimates``/``stderr``: dicts over the ``free`` parameter names (``n_hot`` in disks,
    ``hot_layer`` in m, ``wall_restitution``); ``covariance`` in the order of ``free``;
    ``residuals`` = data - model (J); ``chi2``: sum of squared residuals divided by ``sigma``
    (with ``sigma``; else in J^2),
    ``dof`` = points - free parameters; ``cell``/``n_hot``: the fitted model, whose
    :meth:`predict` gives ``T_y`` (J) at other ``A omega``; ``at_bound``: free parameters
    that ended on a bound (their standard errors are then not meaningful).
    """

    free: tuple[str, ...]
    estimates: dict
    stderr: dict
    covariance: np.ndarray
    residuals: np.ndarray
    chi2: float
    dof: int
    cell: Cell
    n_hot: float
    ratio_yx: np.ndarray
    effective_restitution: bool
    g2_at: str
    wall_model: str
    absolute_sigma: bool
    at_bound: tuple[str, ...]


def _fit_bounds(cell: Cell, name: str):
    """Box of a free parameter; ``H_H`` must stay strictly inside ``(0, d_v/2)``."""
    half = cell.height / 2
    return {
        "n_hot": (0.0, cell.n_particles / 2),
        "hot_layer": (1e-9 * half, (1 - 1e-9) * half),
        "wall_restitution": (0.0, 1.0),
    }[name]


def _inside(lo, hi, x):
    """``x`` moved strictly inside ``(lo, hi)`` (least_squares needs an interior start)."""
    eps = 1e-6 * (hi - lo)
    return min(max(x, lo + eps), hi - eps)


def fit_flux_balance(
    cell: Cell,
    a_omega,
    temperature_y,
    *,
    ratio_yx,
    free=("n_hot",),
    n_hot: float | None = None,
    sigma=None,
    effective_restitution: bool = True,
    g2_at: str = "cold",
    wall_model: str = "fixed-plane",
) -> FluxBalanceFit:
    """Fit the hot-layer parameters of Eq. (13) to ``(A omega, T_y)`` points by least squares.

    ``a_omega`` (m/s) and ``temperature_y`` (J) are the measured (or simulated) points,
    ``ratio_yx`` their ``R_T = T_y/T_x`` (scalar or one per point).  ``free``: a subset of
    ``("n_hot", "hot_layer", "wall_restitution")``; the other parameters are held at
    ``n_hot`` (default :func:`default_n_hot`, also the initial guess) and the ``cell``
    values.  Since ``T_y/(A omega)^2`` is the only thing Eq. (13) predicts at fixed
    ``R_T``, fitting two parameters needs points at different ``R_T``, and even then only
    ``alpha`` and one of ``N_H``, ``H_H`` (``T_y/(A omega)^2 = 1/(b (1 + 1/R_T)^{3/2} + c)``
    with ``c`` fixed by ``alpha``); a singular problem raises
    :class:`~granmf.ParameterError`.

    ``sigma``: standard errors of ``T_y`` (J, scalar or per point), used as absolute
    weights; if None, unit weights and the covariance is scaled by ``chi2/dof`` (as
    :func:`scipy.optimize.curve_fit`).  Standard errors are the square roots of the
    diagonal of ``(J^T J)^{-1}`` (times ``chi2/dof`` without ``sigma``), bounds: ``N_H`` in
    [0, N/2], ``H_H`` in (0, d_v/2), ``alpha`` in [0, 1].
    """
    from scipy.optimize import least_squares

    free = (free,) if isinstance(free, str) else tuple(free)
    if not free or len(set(free)) != len(free) or any(f not in FIT_PARAMETERS for f in free):
        raise ParameterError("free", free, f"a non-empty subset of {FIT_PARAMETERS}")
    a_omega = _positive("a_omega", a_omega).ravel()
    data = _positive("temperature_y", temperature_y).ravel()
    if a_omega.shape != data.shape:
        raise ParameterError("temperature_y", data.shape, f"one per a_omega, {a_omega.shape}")
    ratio_given = _positive("ratio_yx", ratio_yx)
    ratio = np.broadcast_to(ratio_given, data.shape).astype(float)
    absolute = sigma is not None
    weights = 1 / np.broadcast_to(_positive("sigma", sigma), data.shape) if absolute else None
    dof = data.size - len(free)
    if dof < (0 if absolute else 1):
        raise ParameterError("a_omega", data.size, f">= {len(free) + (not absolute)} points")
    if weights is None:
        weights = np.full(data.shape, 1 / np.median(data))  # conditioning only
    n_hot0 = default_n_hot(cell) if n_hot is None else _check_n_hot(cell, n_hot)

    def model(x):
        values = dict(zip(free, x, strict=True))
        trial = cell.replace(**{k: v for k, v in values.items() if k != "n_hot"})
        return cold_zone_temperature(
            trial,
            a_omega,
            n_hot=values.get("n_hot", n_hot0),
            ratio_yx=ratio,
            effective_restitution=effective_restitution,
            g2_at=g2_at,
            wall_model=wall_model,
        )

    bounds = [_fit_bounds(cell, name) for name in free]
    start = {"n_hot": n_hot0, **cell.as_dict()}
    x0 = [_inside(lo, hi, start[name]) for name, (lo, hi) in zip(free, bounds, strict=True)]
    result = least_squares(
        lambda x: (model(x) - data) * weights,
        x0,
        bounds=tuple(zip(*bounds, strict=True)),
        jac="3-point",
        x_scale="jac",
        xtol=1e-14,
        ftol=1e-14,
        gtol=1e-14,
    )
    jac = result.jac
    s = np.linalg.svd(jac, compute_uv=False)
    if s[-1] <= 1e-8 * s[0]:
        raise ParameterError(
            "free",
            free,
            "an identifiable set: Eq. (13) gives T_y/(A omega)^2 = 1/(b (1 + 1/R_T)^1.5 + c) "
            "with c fixed by alpha, so n_hot and hot_layer are never separable and a second "
            "parameter needs points at different ratio_yx",
        )
    covariance = np.linalg.inv(jac.T @ jac)
    if not absolute:
        covariance = covariance * np.sum(result.fun**2) / dof
    residuals = data - model(result.x)
    chi2 = float(np.sum((residuals * weights) ** 2 if absolute else residuals**2))
    fitted = dict(zip(free, (float(v) for v in result.x), strict=True))
    fitted_cell = cell.replace(**{k: v for k, v in fitted.items() if k != "n_hot"})
    return FluxBalanceFit(
        free=free,
        estimates=fitted,
        stderr={n: float(np.sqrt(covariance[i, i])) for i, n in enumerate(free)},
        covariance=covariance,
        residuals=residuals,
        chi2=chi2,
        dof=dof,
        cell=fitted_cell,
        n_hot=fitted.get("n_hot", n_hot0),
        ratio_yx=ratio_given,
        effective_restitution=bool(effective_restitution),
        g2_at=g2_at,
        wall_model=wall_model,
        absolute_sigma=absolute,
        at_bound=tuple(
            name
            for name, x, (lo, hi) in zip(free, result.x, bounds, strict=True)
            if min(x - lo, hi - x) <= 1e-6 * (hi - lo)
        ),
    )
