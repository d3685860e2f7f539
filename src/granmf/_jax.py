"""The one place granmf imports JAX: float64 on, CPU-friendly defaults.

Modules that need JAX do ``from ._jax import jax, jnp``; importing :mod:`granmf` itself never
imports JAX.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

jax.config.update("jax_enable_x64", True)

__all__ = ["jax", "jnp"]
