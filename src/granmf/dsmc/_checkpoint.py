"""Chunked run loop with atomic checkpoints, resume, and a Ctrl-C-safe exit.

A long simulation is cut into ``n_chunks`` chunks, each a call of a (typically jitted)
function ``step_chunk(state, i) -> (state, output)``.  :func:`run_chunked` calls it for
``i = start, ..., n_chunks - 1`` and

* keeps every chunk's ``output``: a dict ``{name: array}`` (time series, tallies,
  histograms...; ``None`` for nothing);
* every ``checkpoint_every`` chunks, and on exit, writes ``state``, the outputs so far, the
  number of completed chunks and a user ``meta`` dict to ``checkpoint`` atomically (a
  temporary file in the same directory, flushed and ``fsync``-ed, then ``os.replace``), so a
  crash or a kill leaves the previous complete checkpoint intact;
* if ``checkpoint`` already exists, resumes from it: the state and outputs saved there replace
  the ``state`` argument (which then only serves as the template of the pytree structure,
  shapes and dtypes) and the loop continues at the first missing chunk.  Because the state
  (including the ``jax.random`` key) is saved exactly, a resumed run gives bit-identical
  numbers to an uninterrupted one.  ``meta`` must match the saved one (else
  :class:`~granmf.ParameterError`), so a checkpoint is never silently reused for other
  parameters.  Asking for more chunks than a finished checkpoint holds extends the run;
* on ``KeyboardInterrupt`` (Ctrl-C) stops after the last completed chunk, saves the
  checkpoint and returns a :class:`ChunkedRun` with ``interrupted=True`` (nothing computed is
  lost; rerunning the same command resumes).  The interrupt is deferred while a checkpoint is
  being written.

Example (a jitted ``lax.scan`` per chunk)::

    @jax.jit
    def step_chunk(state, i):
        state, series = jax.lax.scan(one_step, state, None, length=1000)
        return state, {"T_tr": series}

    res = run_chunked(step_chunk, state0, 50, checkpoint="run.ckpt.npz", meta={"N": 10000})
    res.state                    # final state (numpy leaves)
    res.outputs                  # dict, each array stacked: shape (n_done, *chunk_shape)
    res.completed, res.interrupted

States are pytrees (dicts, tuples, NamedTuples, dataclasses registered as pytrees, equinox
modules) of numpy/JAX arrays or scalars; typed ``jax.random.key`` arrays are saved by their key
data.  Outputs are flat dicts of arrays with the same names and shapes in every chunk.
``meta`` must be JSON-serialisable.  ``step_chunk`` may be plain numpy code (JAX is used only
for pytree flattening).
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import threading
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._atomic import atomic_path
from .._progress import progress_bar
from ..params import ParameterError

__all__ = ["ChunkedRun", "load_checkpoint", "run_chunked", "save_checkpoint"]

_FORMAT = "granmf-checkpoint-1"


@dataclass(frozen=True)
class ChunkedRun:
    """Result of :func:`run_chunked`.

    ``state``: the state after the last completed chunk (same pytree as the input, numpy
    leaves, typed random keys kept as keys); ``outputs``: dict of the chunk outputs, each
    stacked along a new leading axis of length ``completed`` (empty if no chunk ran);
    ``completed``: number of chunks done;
    ``interrupted``: True if stopped by Ctrl-C; ``resumed_from``: chunks loaded from the
    checkpoint (0 for a fresh run); ``checkpoint``: its path or ``None``.
    """

    state: Any
    outputs: dict
    completed: int
    interrupted: bool
    resumed_from: int
    checkpoint: str | None


def _tree():
    from .._jax import jax

    return jax


def _is_key(leaf) -> bool:
    jax = _tree()
    return hasattr(leaf, "dtype") and jax.dtypes.issubdtype(leaf.dtype, jax.dtypes.prng_key)


def _to_numpy(leaf):
    if _is_key(leaf):
        return np.asarray(_tree().random.key_data(leaf))
    return np.asarray(leaf)


def _flatten(tree):
    leaves, treedef = _tree().tree_util.tree_flatten(tree)
    return leaves, treedef


@contextlib.contextmanager
def _deferred_interrupt():
    """Hold back SIGINT while the body runs (main thread only); re-raise it afterwards."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught = []
    previous = signal.signal(signal.SIGINT, lambda *a: caught.append(a))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
    if caught:
        raise KeyboardInterrupt


def save_checkpoint(path, state, outputs, completed: int, meta=None) -> str:
    """Atomically write a checkpoint (see the module docstring); returns the path.

    ``outputs`` is a list of per-chunk output dicts, or a dict of stacked arrays, or ``None``.
    """
    path = os.fspath(path)
    s_leaves, _ = _flatten(state)
    arrays = {f"state_{k}": _to_numpy(x) for k, x in enumerate(s_leaves)}
    if isinstance(outputs, list):
        outputs = _stack(outputs)
    arrays.update({f"out_{name}": np.asarray(x) for name, x in (outputs or {}).items()})
    header = {"format": _FORMAT, "completed": int(completed), "meta": meta}
    arrays["header"] = np.array(json.dumps(header, sort_keys=True))
    with _deferred_interrupt(), atomic_path(path, prefix=".ckpt-", suffix=".npz") as tmp:
        with open(tmp, "wb") as f:
            np.savez(f, **arrays)
            f.flush()
            os.fsync(f.fileno())
    return path


def load_checkpoint(path, state_template):
    """Read a checkpoint written by :func:`save_checkpoint`.

    ``state_template`` gives the pytree structure of the state; leaf counts, shapes and
    dtypes are checked against it.  Returns ``(state, outputs, completed, meta)`` with
    ``outputs`` a dict of stacked arrays (leading axis: chunk).
    """
    path = os.fspath(path)
    try:
        data = np.load(path, allow_pickle=False)
        header = json.loads(str(data["header"]))
    except (OSError, ValueError, KeyError) as exc:
        raise ParameterError("checkpoint", path, f"a granmf checkpoint file ({exc})") from None
    if header.get("format") != _FORMAT:
        raise ParameterError("checkpoint", path, f"a {_FORMAT} file")
    state = _restore(data, state_template, path)
    outputs = {k[4:]: data[k] for k in data.files if k.startswith("out_")}
    return state, outputs, header["completed"], header.get("meta")


def _restore(data, template, path):
    prefix = "state"
    leaves, treedef = _flatten(template)
    names = sorted((k for k in data.files if k.startswith(prefix + "_")), key=_index)
    if len(names) != len(leaves):
        raise ParameterError(
            "checkpoint",
            path,
            f"a checkpoint with {len(leaves)} {prefix} arrays (has {len(names)})",
        )
    jax = _tree()
    restored = []
    for name, ref in zip(names, leaves, strict=True):
        arr = data[name]
        want = _to_numpy(ref)
        if arr.shape != want.shape or arr.dtype != want.dtype:
            raise ParameterError(
                "checkpoint",
                path,
                f"{prefix} array {name} of shape {want.shape} and dtype {want.dtype} "
                f"(has {arr.shape}, {arr.dtype})",
            )
        if _is_key(ref):
            arr = jax.random.wrap_key_data(arr, impl=jax.random.key_impl(ref))
        restored.append(arr)
    return treedef.unflatten(restored)


def _index(name: str) -> int:
    return int(name.rsplit("_", 1)[1])


def _stack(outputs):
    """List of per-chunk output dicts -> dict of arrays stacked along a new leading axis."""
    if not outputs:
        return {}
    return {name: np.stack([np.asarray(o[name]) for o in outputs]) for name in outputs[0]}


def run_chunked(
    step_chunk,
    state,
    n_chunks: int,
    *,
    checkpoint=None,
    checkpoint_every: int = 1,
    meta=None,
    progress=None,
    desc: str | None = None,
    postfix=None,
) -> ChunkedRun:
    """Run ``state, out = step_chunk(state, i)`` for chunks ``i < n_chunks``, checkpointed.

    Parameters
    ----------
    step_chunk:
        ``(state, i) -> (state, output)`` with ``output`` a dict of arrays (or ``None``);
        ``i`` is the chunk index (a Python int), e.g. for ``jax.random.fold_in``.  Usually a
        jitted ``lax.scan``.
    state:
        Initial state pytree (and, when resuming, the template of the saved one).
    n_chunks:
        Total number of chunks (including those already in the checkpoint).
    checkpoint:
        Path of the checkpoint file (``.npz``), or ``None`` for none.  Resumed if it exists.
    checkpoint_every:
        Write the checkpoint every this many chunks (and always at the end / on Ctrl-C).
    meta:
        JSON-serialisable description of the run (parameters); must match when resuming.
    progress:
        ``None``: tqdm bar on a terminal only; ``True``/``False`` force it.
    desc:
        Label of the progress bar.
    postfix:
        Optional ``output -> dict`` whose result is shown on the bar after each chunk.

    Returns a :class:`ChunkedRun`.  See the module docstring for the guarantees.
    """
    n_chunks = int(n_chunks)
    if n_chunks < 0:
        raise ParameterError("n_chunks", n_chunks, "[0, inf)")
    if int(checkpoint_every) < 1:
        raise ParameterError("checkpoint_every", checkpoint_every, "[1, inf)")
    if meta is not None:
        meta = json.loads(json.dumps(meta, sort_keys=True))  # normalise (tuples -> lists)
    checkpoint = None if checkpoint is None else os.fspath(checkpoint)
    outputs: list = []
    start = 0
    resume = checkpoint is not None and os.path.exists(checkpoint)
    if resume:
        state, saved, start, saved_meta = load_checkpoint(checkpoint, state)
        outputs = [{name: x[k] for name, x in saved.items()} for k in range(start)]
        if saved_meta != meta:
            raise ParameterError(
                "checkpoint",
                checkpoint,
                f"a checkpoint of the same run (saved meta {saved_meta}, requested {meta})",
            )
        if start > n_chunks:
            raise ParameterError("n_chunks", n_chunks, f"[{start}, inf) (checkpoint has {start})")
    interrupted = False
    done_since_save = 0
    with progress_bar(n_chunks, desc=desc, initial=start, enabled=progress, unit="chunk") as bar:
        i = start
        try:
            while i < n_chunks:
                new_state, out = step_chunk(state, i)
                out = {} if out is None else {name: np.asarray(x) for name, x in out.items()}
                with _deferred_interrupt():  # commit state and output together
                    state = new_state
                    outputs.append(out)
                    i += 1
                    done_since_save += 1
                bar.update(1)
                if postfix is not None:
                    bar.set_postfix(postfix(out), refresh=False)
                if checkpoint is not None and done_since_save >= checkpoint_every:
                    save_checkpoint(checkpoint, state, outputs, i, meta)
                    done_since_save = 0
        except KeyboardInterrupt:
            interrupted = True
    if checkpoint is not None and done_since_save > 0:
        save_checkpoint(checkpoint, state, outputs, i, meta)
    state = _tree().tree_util.tree_map(lambda x: x if _is_key(x) else np.asarray(x), state)
    return ChunkedRun(
        state=state,
        outputs=_stack(outputs),
        completed=i,
        interrupted=interrupted,
        resumed_from=start,
        checkpoint=checkpoint,
    )
