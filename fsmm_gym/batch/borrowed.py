"""Borrowed views: the kernel's arrays without a reference count, for its tick loop.

Numba keeps a reference count on every array it owns or views (the ``meminfo`` of the buffer), and
changes it with an atomic add wherever compiled code copies an array into a variable: at each row
view, each field read from a named tuple, each argument of a called or inlined function. The
kernel's tick loop does that about forty times a tick, and the atomic adds (``NRT_incref`` and
``NRT_decref``) took about a tenth of a leaderboard worker's time, more than all of the kernel's
own arithmetic (measured with ``perf``, issue 17). An array made by ``numba.carray`` from a data
pointer has no ``meminfo``: its counts are a null test, not an atomic add, and so are those of
every view of it.

``borrowed_fields(values)`` is a named tuple of the same type as ``values`` with each of its arrays
replaced by such a view of the same buffer. The views do not keep their buffers alive: they are
for arrays that the caller of the kernel owns (the core's tables), used only during the call.
The arrays must be C-contiguous (the core's are; anything else is refused when the kernel is
compiled, not viewed wrongly).
"""

from __future__ import annotations

from typing import Any

from numba import carray, njit, types
from numba.core.errors import TypingError
from numba.extending import overload

from fsmm_gym.sim.native import void_pointer


@njit(cache=True, inline="always")
def borrowed(a):
    """The C-contiguous array ``a`` viewed from its data pointer (the same buffer, no reference count)."""
    return carray(void_pointer(a.ctypes.data), a.shape, a.dtype)


def borrowed_fields(values: Any) -> Any:
    """``values`` (a named tuple) with every array field a borrowed view of it; in Python, ``values`` itself."""
    return values


@overload(borrowed_fields)
def _borrowed_fields(values):
    if not isinstance(values, types.BaseNamedTuple):
        raise TypingError(f"borrowed_fields takes a named tuple, not {values}")
    fields = []
    for i, (name, kind) in enumerate(zip(values.fields, values.types)):
        if isinstance(kind, types.Array):
            if kind.layout != "C":
                raise TypingError(f"borrowed_fields: field {name} of {values.instance_class.__name__} is {kind}, "
                                  "not C-contiguous")
            fields.append(f"borrowed(values[{i}])")
        else:
            fields.append(f"values[{i}]")
    namespace = {"cls": values.instance_class, "borrowed": borrowed}
    exec(f"def impl(values):\n    return cls({', '.join(fields)})\n", namespace)  # one field list per tuple type
    return namespace["impl"]
