"""Reading pickles without running their code: the restricted unpickler of model and statistics files.

Unpickling can run any code a file's author chose. ``RestrictedUnpickler`` rebuilds only plain
data, an allow-list of ``callables`` (harmless with any arguments), inert markers of classes a
pickle may name by reference only (``Reference``), and ``Record`` objects for classes whose
instances it may rebuild as their pickled state alone; anything else stops the decoding.
``read_capped`` reads a file only if its size is under a cap. Used by
``fsmm_gym.evaluation.model_files`` (SB3 model zips) and ``fsmm_gym.evaluation.vecnormalize_files``.
"""

from __future__ import annotations

import io
import pickle
from pathlib import Path
from typing import Any

from fsmm_gym.errors import ModelMismatchError


def byte_count(n: int) -> str:
    """A byte count for a message: exact, and in MiB."""
    return f"{n} bytes ({n / 2**20:.1f} MiB)"


def read_capped(path: Path, cap: int, what: str) -> bytes:
    """The bytes of the ``what`` at ``path`` if it is a file of at most ``cap`` bytes, else ModelMismatchError."""
    try:
        size = path.stat().st_size
        if size > cap:
            raise ModelMismatchError(f"{path}: the file is {byte_count(size)}, over the {byte_count(cap)} cap for a {what}")
        return path.read_bytes()
    except FileNotFoundError:
        raise ModelMismatchError(f"{path}: {what} not found") from None
    except IsADirectoryError:
        raise ModelMismatchError(f"{path}: is a folder, not a {what}") from None


class Reference:
    """What a pickle gets for a class it may name but not call or fill (no ``__call__``, no attributes)."""

    __slots__ = ()


def with_numpy_aliases(table: dict[tuple[str, str], Any]) -> dict[tuple[str, str], Any]:
    """``table`` with each numpy entry under both module names: numpy 2 pickles say numpy._core, numpy < 2 numpy.core."""
    for (module, name), obj in list(table.items()):
        for old, new in (("numpy._core.", "numpy.core."), ("numpy.core.", "numpy._core.")):
            if module.startswith(old):
                table[(new + module[len(old):], name)] = obj
    return table


def numpy_modules() -> tuple[Any, Any]:
    """numpy's ``multiarray`` and ``numeric`` modules (``numpy._core``, or ``numpy.core`` before numpy 2)."""
    try:
        from numpy._core import multiarray, numeric
    except ImportError:  # numpy < 2
        from numpy.core import multiarray, numeric
    return multiarray, numeric


class Record:
    """What a pickle gets for a class or function it may name as a record: calling or instantiating
    it gives an object that holds the pickled state as attributes and runs none of the named
    code (``record_type`` says what it stood for)."""

    record_type: tuple[str, str] = ("", "")

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        """Ignore the arguments: a record's content is its pickled state."""

    def __setstate__(self, state: Any) -> None:
        """A pickled attribute dict becomes the attributes; any other state is kept as ``state``."""
        if isinstance(state, dict) and all(isinstance(k, str) for k in state):
            vars(self).update(state)
        else:
            self.state = state


def record_class(module: str, name: str) -> type[Record]:
    """A ``Record`` subclass standing for ``module.name``."""
    return type(f"{name}Record", (Record,), {"record_type": (module, name)})


class RestrictedUnpickler(pickle.Unpickler):
    """Unpickles only plain data, ``callables``, inert markers of ``references`` and ``records``
    (instances of the classes they name rebuilt as ``Record`` objects); see the module docstring."""

    def __init__(self, blob: bytes, callables: dict[tuple[str, str], Any], references: tuple[type, ...],
                 records: frozenset[tuple[str, str]] = frozenset()) -> None:
        super().__init__(io.BytesIO(blob))
        self.callables = callables
        self.references = {(c.__module__, c.__name__): c for c in references}
        self.records = {key: record_class(*key) for key in records}
        self.markers: dict[Reference, type] = {}

    def find_class(self, module: str, name: str) -> Any:
        if (module, name) in self.callables:
            return self.callables[(module, name)]
        if (module, name) in self.records:
            return self.records[(module, name)]
        if (module, name) in self.references:
            marker = Reference()
            self.markers[marker] = self.references[(module, name)]
            return marker
        raise pickle.UnpicklingError(f"{module}.{name} is not on fsmm_gym's list of safe values")

    def decode(self) -> Any:
        """The unpickled value; a marker standing alone is its class."""
        value = self.load()
        return self.markers.get(value, value) if isinstance(value, Reference) else value
