"""Compiled access to MuJoCo for the physics layer: ``mj_step`` and ``MjData`` arrays in numba.

The batched core advances every episode of a batch in one compiled call (``fsmm_gym.batch.core``),
so MuJoCo is called from numba, not from Python: ``MJ_STEP`` is the address of the C function
``mj_step`` of the ``libmujoco`` that the ``mujoco`` package itself loaded (an integer, called by
``call_at``: an integer argument costs nothing to pass, where a ctypes function object costs
about 5 us a call to unbox), and a slot's arrays (``qpos``,
``qvel`` ...) are reached through their addresses (``slot_pointers``, ``f64_view``). The physics
layer (``fsmm_gym.sim.physics``) and the batched kernel use this module; ``void_pointer`` also
serves the kernel's borrowed views (``fsmm_gym.batch.borrowed``).

``mjData.warning[mjWARN_BADQACC].number`` (MuJoCo's own divergence counter) has no array
view in the bindings; its byte offset follows from the layout of ``struct mjData_`` in
``mjdata.h`` and is verified against the bindings once at import (``PhysicsBindingError``
if a MuJoCo release moved it).

MuJoCo's profiling timers (``mjData.timer``) read the clock through the callback ``mjcb_time``,
which the Python bindings install: about thirty clock reads per ``mj_step``, a third of this
benchmark's physics time. No result of the benchmark reads the timers, so the compiled loops run
with the callback paused (``MujocoTimersPaused``) and put it back after each call: a user's own
``mujoco.mj_step`` keeps its timers, and ``data.timer`` of an env's slot does not count the
env's steps.
"""

from __future__ import annotations

import ctypes
import glob
import os

import mujoco
import numpy as np
from numba import carray, njit, types
from llvmlite import ir
from numba.core import cgutils
from numba.extending import intrinsic

from fsmm_gym.errors import PhysicsBindingError

# columns of a slot's pointer row
P_MODEL, P_DATA, P_QPOS, P_QVEL, P_QACC, P_QFRC, P_CTRL, P_BADQACC = range(8)
N_POINTERS = 8


def _load_library() -> ctypes.CDLL:
    folder = os.path.dirname(mujoco.__file__)
    found = sorted(glob.glob(os.path.join(folder, "libmujoco.so*")) + glob.glob(os.path.join(folder, "libmujoco*.dylib")))
    if not found:
        raise PhysicsBindingError(f"no libmujoco shared library beside the mujoco package in {folder}")
    return ctypes.CDLL(found[0])


_LIB = _load_library()
# passed to compiled code as an argument (not a global), so that cached kernels hold no address
MJ_STEP: int = ctypes.cast(_LIB.mj_step, ctypes.c_void_p).value


_MJCB_TIME = ctypes.c_void_p.in_dll(_LIB, "mjcb_time")  # MuJoCo's timer callback (a global of libmujoco)


class MujocoTimersPaused:
    """``with MujocoTimersPaused():`` runs its block with MuJoCo's timer callback unset (no clock
    reads inside ``mj_step``) and puts the callback back on leaving, exceptions included."""

    __slots__ = ("_saved",)

    def __enter__(self) -> "MujocoTimersPaused":
        self._saved = _MJCB_TIME.value
        _MJCB_TIME.value = None
        return self

    def __exit__(self, *exc: object) -> None:
        _MJCB_TIME.value = self._saved


def _badqacc_offset() -> int:
    """Byte offset of ``warning[mjWARN_BADQACC].number`` in ``mjData`` (mjdata.h layout)."""
    solver_stats = 20 * 200  # mjNISLAND * mjNSOLVER mjSolverStat of 3 doubles + 4 ints (40 bytes)
    offset = 88 + solver_stats * 40 + 20 * 4 + 20 * 4  # ... solver, solver_niter, solver_nnz
    offset = (offset + 7) // 8 * 8 + 16  # solver_fwdinv[2] (doubles)
    return offset + 8 * int(mujoco.mjtWarning.mjWARN_BADQACC) + 4  # mjWarningStat {lastinfo, number}


BADQACC_OFFSET = _badqacc_offset()


def slot_pointers(model: mujoco.MjModel, data: mujoco.MjData, out: np.ndarray) -> None:
    """Write the addresses that compiled code needs for one ``(model, data)`` into ``out``."""
    out[P_MODEL] = model._address
    out[P_DATA] = data._address
    out[P_QPOS] = data.qpos.ctypes.data
    out[P_QVEL] = data.qvel.ctypes.data
    out[P_QACC] = data.qacc.ctypes.data
    out[P_QFRC] = data.qfrc_applied.ctypes.data
    out[P_CTRL] = data.ctrl.ctypes.data
    out[P_BADQACC] = data._address + BADQACC_OFFSET


def _verify_badqacc_offset() -> None:
    model = mujoco.MjModel.from_xml_string("<mujoco><worldbody/></mujoco>")
    data = mujoco.MjData(model)
    stat = data.warning[mujoco.mjtWarning.mjWARN_BADQACC]
    cell = ctypes.c_int32.from_address(data._address + BADQACC_OFFSET)
    for probe in (123457, 0):
        stat.number = probe
        if cell.value != probe:
            raise PhysicsBindingError(f"mujoco {mujoco.__version__}: mjData.warning is not at byte {BADQACC_OFFSET - 4 - 8 * int(mujoco.mjtWarning.mjWARN_BADQACC)}; update fsmm_gym.sim.native for this MuJoCo release")


_verify_badqacc_offset()


@intrinsic
def void_pointer(typingctx, address):  # noqa: ARG001 (numba's intrinsic signature)
    """The integer ``address`` as a C ``void*`` (for ``numba.carray``)."""
    def codegen(context, builder, signature, args):  # noqa: ARG001
        return builder.inttoptr(args[0], cgutils.voidptr_t)

    return types.voidptr(types.int64), codegen


@intrinsic
def call_at(typingctx, function, first, second):  # noqa: ARG001 (numba's intrinsic signature)
    """Call the C function ``void f(void*, void*)`` at address ``function`` with two addresses."""
    def codegen(context, builder, signature, args):  # noqa: ARG001
        fnty = ir.FunctionType(ir.VoidType(), [cgutils.voidptr_t, cgutils.voidptr_t])
        fn = builder.inttoptr(args[0], fnty.as_pointer())
        builder.call(fn, [builder.inttoptr(args[1], cgutils.voidptr_t), builder.inttoptr(args[2], cgutils.voidptr_t)])
        return context.get_dummy_value()

    return types.none(types.int64, types.int64, types.int64), codegen


@njit(cache=True, inline="always")
def f64_view(address, n):
    """The ``n`` doubles at ``address`` as an array (no copy)."""
    return carray(void_pointer(address), (n,), np.float64)


@njit(cache=True, inline="always")
def i32_at(address):
    """The int at ``address``."""
    return carray(void_pointer(address), (1,), np.int32)[0]
