"""Atomic file writes (a reader sees the old file or the new one, never half of one), and the
check of every command's output-folder option."""

from __future__ import annotations

import argparse
import json
import os
import re
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Iterator

from fsmm_gym.errors import OutputWriteError


_UMASK = os.umask(0)
os.umask(_UMASK)
TEMPORARY_SUFFIX = ".tmp"
# ``atomic_path``'s temporary file: ``.<name>.pid<writer's pid>.<random>.tmp``
_TEMPORARY_NAME = re.compile(r"^\..+\.pid(\d+)\.[^.]+\.tmp$")


@contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success it replaces ``path`` atomically.

    Raises:
        OutputWriteError: Naming ``path``, for an ``OSError`` while making the folder or
            the temporary file, writing it (the ``with`` body) or renaming it; ``path``
            is then unchanged and the temporary file removed.
    """
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.pid{os.getpid()}.", suffix=TEMPORARY_SUFFIX)
        os.close(fd)
    except OSError as exc:
        raise OutputWriteError(str(path), exc.strerror or str(exc)) from exc
    try:
        yield Path(tmp)
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600; give the file the usual mode
        os.replace(tmp, path)
    except OSError as exc:
        raise OutputWriteError(str(path), exc.strerror or str(exc)) from exc
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def _process_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # alive, someone else's
        return True
    return True


def remove_orphaned_temporaries(folder: str | Path) -> list[Path]:
    """Remove, under ``folder`` (recursively), the temporary files of ``atomic_path`` whose writer
    is no longer running: what a writer killed between creating and renaming its file leaves
    behind. A live writer's file (another process writing there now) is kept. Returns what it removed.

    Resuming work calls this on its output folder, so that a killed and resumed run leaves the
    same files as an uninterrupted one.
    """
    folder = Path(folder)
    removed = []
    if not folder.is_dir():
        return removed
    for path in sorted(folder.rglob(f".*{TEMPORARY_SUFFIX}")):
        match = _TEMPORARY_NAME.match(path.name)
        if match and path.is_file() and not _process_alive(int(match.group(1))):
            path.unlink(missing_ok=True)
            removed.append(path)
    return removed


def atomic_write_text(path: str | Path, text: str) -> None:
    with atomic_path(path) as tmp:
        tmp.write_text(text)


def atomic_write_json(path: str | Path, data: Any) -> None:
    atomic_write_text(path, json.dumps(data, indent=2, sort_keys=True, default=float) + "\n")


def output_folder(text: str) -> Path:
    """The argparse ``type`` of every output-folder option (``--out``): refuses an empty or blank
    path, which would write into the current directory (name it ``.`` to mean that)."""
    if not text.strip():
        raise argparse.ArgumentTypeError(f"{text!r} names no folder (it would write into the current directory; "
                                         "pass . to mean that)")
    return Path(text)
