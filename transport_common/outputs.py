"""Output paths that cannot destroy anything, checked before any work.

``./transport plan --out FILE`` and ``--figure FILE`` write one regular file
(atomically, through a temporary file beside it); ``./transport run --out
DIR`` writes a run's results into a directory. Both are refused, with one
line naming the flag, the path and the problem, when writing there could
replace something that is not a previous output: an input file, a device,
a FIFO or a directory where a file is meant, a system directory, the root,
current (for ``./transport``, the project's) or home directory, or a
directory holding other files.
"""
from __future__ import annotations

import os
from pathlib import Path

#: Written into every run directory: a later run may replace its contents.
RUN_MARKER = '.coop_transport_run'
_SYSTEM = (Path('/proc'), Path('/sys'), Path('/dev'))


class OutputError(ValueError):
    """An output path that must not be written; the message is one line."""


def _under_system(path: Path) -> bool:
    return any(path == s or s in path.parents for s in _SYSTEM)


def _resolved(flag: str, path: Path) -> Path:
    """``path`` resolved, or OutputError for a loop of symbolic links."""
    try:
        return path.resolve()
    except (OSError, RuntimeError):
        raise OutputError(f'{flag}: {str(path)!r}: a loop of symbolic links') from None


def check_output_file(flag: str, value: str, inputs: tuple[Path, ...] = ()) -> Path:
    """The path to write ``flag``'s file to, or OutputError."""
    if not value:
        raise OutputError(f'{flag}: an empty path')
    path = Path(value).expanduser()
    where = _resolved(flag, path)
    if _under_system(where):
        raise OutputError(f"{flag}: {value!r} is under /{where.parts[1]}, "
                          'not a place for results')
    for source in inputs:
        if where == _resolved(flag, Path(source)):
            raise OutputError(f'{flag}: {value!r} is an input of this command; it would be '
                              'overwritten')
    if path.exists() or path.is_symlink():
        if path.is_dir():
            raise OutputError(f'{flag}: {value!r} is a directory; give a file name')
        if not where.is_file():
            raise OutputError(f'{flag}: {value!r} exists and is not a regular file '
                              '(a device, FIFO or socket); refusing to replace it')
    parent = where.parent
    if not parent.is_dir():
        raise OutputError(f'{flag}: {value!r}: the directory {str(parent)!r} does not exist')
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OutputError(f'{flag}: {value!r}: the directory {str(parent)!r} is not writable')
    return path


def check_run_directory(value: str, outputs: tuple[str, ...]) -> Path:
    """The directory ``./transport run --out`` may write into, or OutputError.

    Accepted: a path that does not exist yet (its parent must be a writable
    directory), an empty directory, or one that holds only a previous run's
    results (its marker, or nothing but the names a run writes)."""
    if not value:
        raise OutputError('--out: an empty path')
    path = Path(value).expanduser()
    where = _resolved('--out', path)
    forbidden = {Path('/'): 'the root directory', Path.cwd().resolve(): 'the current directory',
                 Path.home().resolve(): 'the home directory'}
    if where in forbidden:
        raise OutputError(f'--out: {value!r} is {forbidden[where]}; give a directory of its own '
                          '(for example runs/NAME)')
    if _under_system(where):
        raise OutputError(f'--out: {value!r} is under /{where.parts[1]}, not a place for results')
    if path.exists() and not path.is_dir():
        raise OutputError(f'--out: {value!r} exists and is not a directory')
    if not path.exists():
        parent = next((p for p in where.parents if p.exists()), Path('/'))
        if not parent.is_dir():
            raise OutputError(f'--out: {value!r}: {str(parent)!r} is not a directory')
        if not os.access(parent, os.W_OK | os.X_OK):
            raise OutputError(f'--out: {value!r}: {str(parent)!r} is not writable')
        return path
    if not os.access(where, os.W_OK | os.X_OK):
        raise OutputError(f'--out: {value!r} is not writable')
    names = {p.name for p in where.iterdir()}
    known = set(outputs) | {'logs', RUN_MARKER} | {f'{n}.part' for n in outputs}
    if RUN_MARKER not in names and not names <= known:
        extra = sorted(names - known)[:3]
        raise OutputError(f'--out: {value!r} holds other files ({", ".join(extra)}...) and no '
                          'previous run; give an empty or new directory')
    for name in outputs:
        if (where / name).is_dir():
            raise OutputError(f'--out: {value!r}: {name} there is a directory')
    if (where / 'logs').exists() and not (where / 'logs').is_dir():
        raise OutputError(f'--out: {value!r}: logs there is not a directory')
    return path
