"""Exact event-driven molecular dynamics (EDMD) of rough inelastic disks.

Compiled with numba; ``import granmf`` does not import this package.
"""
