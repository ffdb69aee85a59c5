"""
Atomic file output: a result file is either complete or absent, never half-written.

Every output a command writes is checked here before anything is written, so a bad ``--out``
(an existing result, a directory where a file goes, a folder that does not exist) is refused
in one line that names the path and the fix, instead of a traceback from ``open``.
"""

from __future__ import annotations

from collections.abc import Callable
import os
from pathlib import Path
import tempfile

from larc_common.errors import UserError


class OutputExistsError(UserError, FileExistsError):
    """The output exists and overwriting it was not asked for."""


class OutputPathError(UserError, ValueError):
    """The output cannot be written where it was asked for; the message names the path."""


def check_output_file(path: Path, *, overwrite: bool = False) -> None:
    """
    Refuse a file output that cannot be written, before any work is done for it.

    The parent folder must exist (a typo in it is not silently created), ``path`` must not be
    a directory (``--force`` replaces a file, never a directory), and an existing file needs
    ``overwrite``.

    Raises
    ------
    OutputPathError
        If the parent folder is missing or not a directory, or ``path`` is a directory.
    OutputExistsError
        If ``path`` exists and ``overwrite`` is false.

    """
    parent = path.parent
    if not parent.is_dir():
        problem = 'is not a directory' if parent.exists() else 'does not exist'
        raise OutputPathError(f'{parent} {problem}, so {path} cannot be written; create the '
                              'folder or choose another --out')
    if path.is_dir():
        raise OutputPathError(f'{path} is a directory; --force replaces files only: choose a '
                              'file path for --out')
    if path.exists() and not overwrite:
        raise OutputExistsError(f'{path} exists; pass --force to overwrite it or choose '
                                'another --out')


def check_output_directory(path: Path, *, overwrite: bool = False) -> None:
    """
    Refuse a directory output (a bag, a campaign) that cannot be created at ``path``.

    Missing parent folders are created by the writers (``--out runs/k0`` on a fresh
    checkout), but not through a file, and a file at ``path`` is never replaced.

    Raises
    ------
    OutputPathError
        If ``path`` or one of its parents is an existing file.
    OutputExistsError
        If ``path`` exists and ``overwrite`` is false.

    """
    if path.exists() and not path.is_dir():
        raise OutputPathError(f'{path} is a file; --force replaces directories only: choose '
                              'another --out')
    ancestor = next((parent for parent in path.parents if parent.exists()), None)
    if ancestor is not None and not ancestor.is_dir():
        raise OutputPathError(f'{ancestor} is a file, so {path} cannot be created; choose '
                              'another --out')
    if path.exists() and not overwrite:
        raise OutputExistsError(f'{path} exists; pass --force to overwrite it or choose '
                                'another --out')


def write_atomically(path: Path, write: Callable[[Path], None], *,
                     overwrite: bool = False) -> None:
    """
    Create ``path`` by calling ``write`` on a temporary file beside it, then renaming.

    The temporary file lives in the same directory, so the final ``os.replace`` is atomic on
    POSIX file systems; if ``write`` raises, the temporary file is removed and ``path`` is
    left as it was.

    Raises
    ------
    OutputPathError, OutputExistsError
        As :func:`check_output_file` raises them.

    """
    check_output_file(path, overwrite=overwrite)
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
