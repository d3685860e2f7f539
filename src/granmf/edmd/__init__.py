"""Exact event-driven molecular dynamics (EDMD) of rough inelastic disks.

:mod:`granmf.edmd.cell`: the paper's vibrated cell with its real N disks (``run_cell``).
The event loop is compiled with numba, imported on the first run; ``import granmf`` does
not import this package.
"""

from .cell import (
    CellFrames,
    CellParams,
    CellState,
    EDMDCellResult,
    cell_params,
    init,
    max_disks,
    run_cell,
    run_table1,
    run_table1_case,
    step,
)

__all__ = [
    "CellFrames",
    "CellParams",
    "CellState",
    "EDMDCellResult",
    "cell_params",
    "init",
    "max_disks",
    "run_cell",
    "run_table1",
    "run_table1_case",
    "step",
    "wall_hit_time",
]


def __getattr__(name: str):
    if name == "wall_hit_time":  # compiled: import numba only when asked
        from ._engine import wall_hit_time

        return wall_hit_time
    raise AttributeError(f"module 'granmf.edmd' has no attribute {name!r}")
