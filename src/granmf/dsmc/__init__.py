"""Direct simulation Monte Carlo (DSMC) of rough inelastic granular gases.

* :mod:`granmf.dsmc.homogeneous` -- the spatially homogeneous gas (free cooling or
  white-noise driving), for the cross-check of the mean-field models A-E.
* :mod:`granmf.dsmc.cell` -- the paper's vibrated cell.
* :mod:`granmf.dsmc._checkpoint` -- the chunked, checkpointed, Ctrl-C-safe run loop shared by
  the samplers (:func:`run_chunked`).
"""

from __future__ import annotations

from ._checkpoint import (
    CheckpointError,
    ChunkedRun,
    load_checkpoint,
    run_chunked,
    save_checkpoint,
)

__all__ = ["CheckpointError", "ChunkedRun", "load_checkpoint", "run_chunked", "save_checkpoint"]
