"""Atomic file output: write to a temporary file beside the target, then rename onto it."""

from __future__ import annotations

import contextlib
import os
import tempfile


@contextlib.contextmanager
def atomic_path(path, *, prefix: str = ".tmp-", suffix: str | None = None):
    """Yield a temporary path in ``path``'s folder; on success rename it onto ``path``.

    The rename is atomic on POSIX, so readers see the old file or the complete new one,
    never a partial write; on any exception (Ctrl-C included) the temporary file is removed
    and ``path`` is left untouched.
    """
    path = os.fspath(path)
    directory = os.path.dirname(os.path.abspath(path))
    os.makedirs(directory, exist_ok=True)
    if suffix is None:
        suffix = os.path.splitext(path)[1]
    fd, tmp = tempfile.mkstemp(dir=directory, prefix=prefix, suffix=suffix)
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)  # an ordinary file's mode, not mkstemp's private 0600
    try:
        yield tmp
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.remove(tmp)
        raise
