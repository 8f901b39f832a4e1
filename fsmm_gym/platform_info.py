"""What a floating-point result depends on besides the code and its inputs: the platform fingerprint.

The same seed gives the same trajectory bit for bit on one machine, but not across machines:
numba compiles the kernels for the host CPU (LLVM picks FMA and vector instructions by CPU
name and features), glibc's libm selects its ``sin``/``cos``/``exp`` implementation by the
CPU's features at load time, and NumPy and MuJoCo dispatch on them too. Recorded data that
is compared bit for bit (``tests/data/reference_trajectories.npz``) stores this fingerprint;
elsewhere it is compared with stated tolerances. Leaderboard reports store it as provenance.
"""

from __future__ import annotations

import os
import platform
from importlib import metadata

import llvmlite.binding as llvm
import numba

# CPU features that change which floating-point instructions or libm paths run
_MATH_FEATURES = ("sse4.2", "avx", "avx2", "fma", "avx512f", "avx512vl", "neon", "sve")
# environment variables that override those choices (numba's target, glibc's hwcaps, NumPy's dispatch)
_OVERRIDES = ("NUMBA_CPU_NAME", "NUMBA_CPU_FEATURES", "GLIBC_TUNABLES", "NPY_DISABLE_CPU_FEATURES")
_PACKAGES = ("numpy", "numba", "llvmlite", "mujoco")


def _version(package: str) -> str:
    try:
        return metadata.version(package)
    except metadata.PackageNotFoundError:
        return "absent"


def platform_fingerprint() -> dict[str, str]:
    """The machine and library facts that can change the last bits of a simulation, as strings.

    Two runs whose fingerprints are equal may be compared bit for bit; otherwise only with a
    tolerance.
    """
    features = llvm.get_host_cpu_features()
    enabled = [name for name in _MATH_FEATURES if features.get(name, False)]
    libc, libc_version = platform.libc_ver()
    return {
        "machine": platform.machine(),
        "cpu": numba.config.CPU_NAME or llvm.get_host_cpu_name(),
        "cpu_features": ",".join(enabled),
        "libc": f"{libc} {libc_version}".strip() or platform.system(),
        "python": platform.python_version(),
        **{package: _version(package) for package in _PACKAGES},
        **{name: os.environ[name] for name in _OVERRIDES if name in os.environ},
    }
