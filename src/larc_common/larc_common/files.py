"""Atomic file output: a result file is either complete or absent, never half-written."""

from __future__ import annotations

from collections.abc import Callable
import os
from pathlib import Path
import tempfile

from larc_common.errors import UserError


class OutputExistsError(UserError, FileExistsError):
    """The output exists and overwriting it was not asked for."""


def write_atomically(path: Path, write: Callable[[Path], None], *,
                     overwrite: bool = False) -> None:
    """
    Create ``path`` by calling ``write`` on a temporary file beside it, then renaming.

    The temporary file lives in the same directory, so the final ``os.replace`` is atomic on
    POSIX file systems; if ``write`` raises, the temporary file is removed and ``path`` is
    left as it was.

    Raises
    ------
    OutputExistsError
        If ``path`` exists and ``overwrite`` is false.

    """
    if path.exists() and not overwrite:
        raise OutputExistsError(f'{path} exists; pass --force to overwrite it or choose '
                                'another output path')
    descriptor, temporary = tempfile.mkstemp(dir=path.parent, prefix=f'.{path.name}.',
                                             suffix='.tmp')
    os.close(descriptor)
    try:
        write(Path(temporary))
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(temporary, 0o666 & ~umask)
        os.replace(temporary, path)
    except BaseException:
        if os.path.exists(temporary):
            os.unlink(temporary)
        raise
