"""File output: atomic (a reader never sees a half-written file), onto regular files only,
and with one clear message when the disk is full or the target is not writable."""

import errno
import json
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any, Callable

from cotograsp_sdk.errors import CotoError

_UMASK = os.umask(0)
os.umask(_UMASK)

#: Free space an output folder must have before a long computation starts (bytes): the
#: largest single output (a dataset task, a checkpoint) is a few MB; a disk with less than
#: this is full in practice, and an empty probe file would still succeed on it.
MIN_FREE_BYTES = 64 * 1024 * 1024


def _why(err: OSError) -> str:
    if err.errno in (errno.ENOSPC, errno.EDQUOT):
        return "the disk is full (or over quota); free some space or choose another output path"
    if err.errno == errno.EFBIG:
        return "the file is larger than this system allows; choose another output path"
    return f"{err.strerror or err}; choose a writable output path"


def check_target(path: Path) -> None:
    """An output file may be new or a regular file: never a folder, device, pipe or socket
    (an atomic rename would replace a device node such as /dev/null with a plain file)."""
    if path.is_dir():
        raise CotoError(f"cannot write {path}: it is a folder; give a file name")
    if path.exists() and not path.is_file():
        raise CotoError(f"cannot write {path}: it is not a regular file (a device, pipe or socket); give a file name")


def atomic_write(path: str | os.PathLike, write: Callable[[str], None]) -> Path:
    """Call `write(tmp_path)` then rename tmp_path onto `path` (same folder, so the rename is atomic)."""
    path = Path(path)
    check_target(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
        os.close(fd)
    except OSError as err:
        raise CotoError(f"cannot write {path}: {_why(err)}") from None
    try:
        write(tmp)
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600 files; give the usual permissions
        os.replace(tmp, path)
    except OSError as err:
        _remove(tmp)
        raise CotoError(f"cannot write {path}: {_why(err)}") from None
    except BaseException:
        _remove(tmp)
        raise
    return path


def _remove(tmp: str) -> None:
    try:
        os.unlink(tmp)
    except OSError:
        pass


def cached_arrays(path: str | os.PathLike | None, build: Callable[[], dict],
                  usable: Callable[[dict], bool] | None = None) -> dict:
    """The arrays of the .npz cache file `path` when it exists and reads back (and, given
    `usable`, passes it), else build()'s (a dict of name -> numpy array), then stored there
    atomically. path None: build() only, nothing stored. A cache file that does not read back
    (cut short by a full disk or a copy, overwritten by hand, written by another numpy) or is not
    usable is built again and replaced, with a warning: a cache never decides whether a command
    works."""
    import warnings
    import zipfile

    import numpy as np  # here: `coto --help` imports this module and should not load numpy

    if path is not None and Path(path).is_file():
        try:
            with np.load(path) as d:
                arrays = {k: d[k] for k in d.files}
            if usable is None or usable(arrays):
                return arrays
            why = "its arrays are not the ones expected"
        except (OSError, ValueError, EOFError, zipfile.BadZipFile) as err:
            why = f"{err.__class__.__name__}: {err}"
        warnings.warn(f"cache file {path} does not read back ({why}); building it again", stacklevel=2)
    arrays = build()
    if path is not None:
        atomic_write_npz(path, arrays)
    return arrays


def atomic_write_npz(path: str | os.PathLike, arrays: dict) -> Path:
    """Store the numpy arrays `arrays` (name -> array) as one .npz file, atomically."""
    import numpy as np

    def write(tmp: str) -> None:
        with open(tmp, "wb") as f:
            np.savez(f, **arrays)

    return atomic_write(path, write)


def atomic_write_text(path: str | os.PathLike, text: str) -> Path:
    def write(tmp: str) -> None:
        with open(tmp, "w") as f:
            f.write(text)

    return atomic_write(path, write)


def atomic_write_json(path: str | os.PathLike, data: Any) -> Path:
    return atomic_write_text(path, json.dumps(data, indent=2, sort_keys=False) + "\n")


def ensure_writable(path: str | os.PathLike) -> None:
    """Fail early (before any long work) when the file `path` cannot be written: not a
    regular file, a folder that cannot be created or written, or under MIN_FREE_BYTES free."""
    path = Path(path)
    check_target(path)
    _probe(path.parent, path)


def output_folder(path: str | os.PathLike, flag: str = "--out") -> Path:
    """Create (or reuse) the output folder of a run, after the same checks as ensure_writable."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise CotoError(f"{flag} {path} is a file, not a folder; give a folder (it is created if missing)")
    _probe(path, path)
    return path


def _probe(folder: Path, shown: Path) -> None:
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=".coto.", suffix=".probe", dir=folder)
        os.close(fd)
        os.unlink(tmp)
        free = shutil.disk_usage(folder).free
    except OSError as err:
        raise CotoError(f"cannot write {shown}: {_why(err)}") from None
    if free < MIN_FREE_BYTES:
        raise CotoError(f"cannot write {shown}: only {free // 1024 // 1024} MB free on its disk (at least "
                        f"{MIN_FREE_BYTES // 1024 // 1024} MB needed); free some space or choose another output path")
