"""The kernel's borrowed views (fsmm_gym.batch.borrowed): the same buffers without a reference count."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pytest
from llvmlite import ir
from numba import njit, types
from numba.core.errors import TypingError
from numba.extending import intrinsic

from fsmm_gym.batch.borrowed import borrowed_fields


class _Rows(NamedTuple):
    ticks: np.ndarray
    table: np.ndarray
    flags: np.ndarray
    scale: float


@njit
def _write_through(rows):
    rows = borrowed_fields(rows)  # rebinding the name, as the kernel does
    for b in range(rows.ticks.shape[0]):
        rows.ticks[b] += 1
        row = rows.table[b]  # a view of a view
        row[1] += rows.scale * b
        rows.flags[b] = not rows.flags[b]
    return rows.scale


def test_borrowed_fields_write_into_the_callers_buffers_and_keep_the_other_fields():
    rows = _Rows(np.arange(3, dtype=np.int64), np.zeros((3, 2)), np.zeros(3, np.bool_), 2.5)
    assert _write_through(rows) == 2.5
    assert _write_through(rows) == 2.5  # twice: nothing was copied or freed
    assert rows.ticks.tolist() == [2, 3, 4]
    assert rows.table[:, 1].tolist() == [0.0, 5.0, 10.0] and rows.table[:, 0].tolist() == [0.0, 0.0, 0.0]
    assert rows.flags.tolist() == [False, False, False]
    assert borrowed_fields(rows) is rows  # in Python: the tuple itself


@intrinsic
def _meminfo_address(typingctx, array):  # noqa: ARG001 (numba's intrinsic signature)
    """The address of an array's meminfo (its reference count; 0: none)."""
    def codegen(context, builder, signature, args):  # noqa: ARG001
        view = context.make_array(signature.args[0])(context, builder, args[0])
        return builder.ptrtoint(view.meminfo, ir.IntType(64))

    return types.int64(array), codegen


@njit
def _meminfos(rows):
    view = borrowed_fields(rows)
    return _meminfo_address(rows.table), _meminfo_address(view.table), _meminfo_address(view.table[1])


def test_borrowed_views_and_their_views_have_no_reference_count():
    rows = _Rows(np.zeros(1, np.int64), np.ones((2, 2)), np.zeros(1, np.bool_), 1.0)
    owned, borrowed, row_of_borrowed = _meminfos(rows)
    assert owned != 0
    assert borrowed == 0 and row_of_borrowed == 0


def test_a_strided_array_is_refused_when_compiled_not_viewed_wrongly():
    @njit
    def touch(rows):
        return borrowed_fields(rows).table[0, 0]

    strided = _Rows(np.zeros(1, np.int64), np.ones((4, 4))[:, ::2], np.zeros(1, np.bool_), 1.0)
    with pytest.raises(TypingError, match="table of _Rows .* not C-contiguous"):
        touch(strided)


def test_only_named_tuples_are_borrowed():
    @njit
    def touch(a):
        return borrowed_fields(a)

    with pytest.raises(TypingError, match="takes a named tuple"):
        touch(np.zeros(2))
