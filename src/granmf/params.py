"""Parameter objects and input validation shared by every granmf module.

Every public function validates its physical inputs with the helpers below and raises
:class:`ParameterError` (a :class:`ValueError` subclass) that names the parameter, its value
and the allowed range.  Validation is skipped for traced JAX values (inside ``jit``/``vmap``
nothing concrete is known), so the pure kernels stay transformable; the user-facing entry
points validate before tracing.

Conventions (see ``docs/conventions.md``):

* SI units throughout; temperatures are energies in joules, **per degree of freedom**:
  ``T_tr = m <v_x^2 + v_y^2> / 2`` in 2D (``m <|v|^2> / 3`` in 3D) and
  ``T_rot = I <omega^2>`` in 2D (``I <|omega|^2> / 3`` in 3D).
* ``q`` is the moment-of-inertia factor, ``I = q m a^2`` with ``a`` the radius
  (uniform disk ``q = 1/2``, uniform sphere ``q = 2/5``).
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

__all__ = [
    "CLOSE_PACKING",
    "Material",
    "ParameterError",
    "check_dim",
    "check_finite",
    "check_range",
]

#: Area (2D, hexagonal) and volume (3D, fcc) fractions of close packing.
CLOSE_PACKING = {2: math.pi / (2.0 * math.sqrt(3.0)), 3: math.pi / (3.0 * math.sqrt(2.0))}


class ParameterError(ValueError):
    """A physical parameter is outside its allowed range (or is NaN/inf).

    Attributes ``name``, ``value`` and ``allowed`` describe the offending input.
    """

    def __init__(self, name: str, value, allowed: str):
        self.name = name
        self.value = value
        self.allowed = allowed
        super().__init__(f"{name}={value!r} is outside the allowed range {allowed}")


def _is_concrete(value) -> bool:
    """True for Python/numpy numbers and arrays, False for JAX tracers."""
    return not type(value).__module__.startswith("jax")


def _values(value):
    """Flatten a number or array-like into a list of Python floats."""
    if isinstance(value, numbers.Number):
        return [value]
    import numpy as np

    return [float(v) for v in np.asarray(value, dtype=float).ravel()]


def check_finite(name: str, value):
    """Raise :class:`ParameterError` if ``value`` (number or array) contains NaN or inf."""
    if not _is_concrete(value):
        return value
    for v in _values(value):
        if isinstance(v, complex) or not math.isfinite(v):
            raise ParameterError(name, value, "of finite real numbers")
    return value


def check_range(
    name: str,
    value,
    lo: float = -math.inf,
    hi: float = math.inf,
    *,
    lo_open: bool = False,
    hi_open: bool = False,
    allow_inf: bool = False,
):
    """Check ``lo <= value <= hi`` (open ends with ``lo_open``/``hi_open``) and finiteness.

    NaN is always refused, and so are infinite values unless ``allow_inf`` (for ``mu = inf``,
    the no-sliding limit).  Works elementwise on arrays; returns ``value`` unchanged.  Traced
    JAX values pass.
    """
    if not _is_concrete(value):
        return value
    left = "[" if allow_inf and lo == -math.inf and not lo_open else "("
    left = left if lo == -math.inf else ("(" if lo_open else "[")
    right = "]" if allow_inf and hi == math.inf and not hi_open else ")"
    right = right if hi == math.inf else (")" if hi_open else "]")
    allowed = f"{left}{_fmt(lo)}, {_fmt(hi)}{right}"
    try:
        vals = _values(value)
    except (TypeError, ValueError):
        raise ParameterError(name, value, allowed) from None
    for v in vals:
        if isinstance(v, complex) or math.isnan(v):
            raise ParameterError(name, value, allowed)
        if math.isinf(v) and not (allow_inf and (v == lo or v == hi)):
            raise ParameterError(name, value, allowed)
        if v < lo or v > hi or (lo_open and v == lo) or (hi_open and v == hi):
            raise ParameterError(name, value, allowed)
    return value


def _fmt(x: float) -> str:
    if x == math.inf:
        return "inf"
    if x == -math.inf:
        return "-inf"
    return f"{x:g}"


def check_dim(dim) -> int:
    """Return ``dim`` as an int if it is 2 (disks) or 3 (spheres)."""
    if isinstance(dim, bool) or dim not in (2, 3):
        raise ParameterError("dim", dim, "{2, 3}")
    return int(dim)


def check_packing(phi, dim: int):
    """Check a packing fraction ``0 <= phi < phi_cp`` (close packing of ``dim``)."""
    return check_range("phi", phi, 0.0, CLOSE_PACKING[check_dim(dim)], hi_open=True)


@dataclass(frozen=True)
class Material:
    """Collision properties of identical rough inelastic particles.

    Parameters
    ----------
    e:
        Normal restitution coefficient, ``0 <= e <= 1`` (the paper's ``r``).
    beta0:
        Tangential restitution of sticking contacts, ``-1 <= beta0 <= 1``
        (``-1`` smooth, ``+1`` perfectly rough).
    mu:
        Coulomb friction coefficient, ``mu >= 0``; ``mu = inf`` means no sliding
        (constant ``beta = beta0``) and ``mu = 0`` smooth particles.
    q:
        Moment-of-inertia factor, ``I = q m a^2``, ``0 < q <= 1``.
    """

    e: float
    beta0: float
    mu: float = math.inf
    q: float = 0.5

    def __post_init__(self):
        check_range("e", self.e, 0.0, 1.0)
        check_range("beta0", self.beta0, -1.0, 1.0)
        check_range("mu", self.mu, 0.0, math.inf, allow_inf=True)
        check_range("q", self.q, 0.0, 1.0, lo_open=True)


#: The paper's measured brass disks: r = 0.64, beta0 = 0.7, mu = 0.14, uniform disks.
PAPER_MATERIAL = Material(e=0.64, beta0=0.7, mu=0.14, q=0.5)
