"""Fixtures shared by the test files."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest


@pytest.fixture(autouse=True, scope="session")
def sb3_log_folder(tmp_path_factory: pytest.TempPathFactory):
    """SB3 makes a folder for every ``learn`` of a model without a TensorBoard log (``/tmp/SB3-<time>`` unless
    ``SB3_LOGDIR`` names one): the session's tests make theirs under pytest's temporary folder instead."""
    before = os.environ.get("SB3_LOGDIR")
    os.environ["SB3_LOGDIR"] = str(tmp_path_factory.mktemp("sb3_logs"))
    yield
    if before is None:
        os.environ.pop("SB3_LOGDIR", None)
    else:
        os.environ["SB3_LOGDIR"] = before


@pytest.fixture
def dead_pid() -> int:
    """The pid of a process that has exited: the writer of a temporary file a killed run left."""
    proc = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, check=True)
    return int(proc.stdout)
