"""requirements.lock: what `make install` installs, and what results record of it."""

from __future__ import annotations

import re
import tomllib
from importlib import metadata
from pathlib import Path

from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

from fsmm_gym.cli import build_parser
from fsmm_gym.evaluation.report import provenance

ROOT = Path(__file__).resolve().parents[1]
LOCK = (ROOT / "requirements.lock").read_text()
PINS = {canonicalize_name(m[0]): m[1] for m in re.findall(r"^([A-Za-z0-9._-]+)==(\S+) \\$", LOCK, flags=re.M)}


def test_every_locked_package_is_pinned_and_hashed():
    entries = re.findall(r"^([A-Za-z0-9._-]+)==\S+ \\\n((?:    --hash=sha256:[0-9a-f]{64}(?: \\)?\n)+)", LOCK, flags=re.M)
    assert len(entries) == len(PINS) > 100
    requirement_lines = [line for line in LOCK.splitlines() if line and not line.startswith((" ", "#"))]
    assert len(requirement_lines) == len(PINS)  # nothing unpinned, no path or URL requirement


def test_the_lock_covers_every_dependency_of_pyproject_within_its_ranges():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    extras = project["optional-dependencies"]
    for text in project["dependencies"] + [r for name, reqs in extras.items() if name != "all" for r in reqs]:
        req = Requirement(text)
        name = canonicalize_name(req.name)
        if name == "torch":  # installed first, by version (test below)
            assert req.specifier.contains("2.13.0"), req
            continue
        assert name in PINS, f"{req.name} is not in requirements.lock"
        assert req.specifier.contains(PINS[name], prereleases=True), f"{name}=={PINS[name]} is outside {req}"


def test_torch_is_installed_by_version_not_by_the_lock_and_nothing_pulls_cuda():
    """torch's build differs by machine (the CPU wheel here, CUDA elsewhere), so no hash of it fits every
    machine: the lock leaves it out and `make` installs torch==2.13.0 first."""
    assert "torch" not in PINS and "\n# torch\n" in LOCK
    assert not [name for name in PINS if name.startswith(("nvidia-", "triton", "cuda-"))]
    makefile = (ROOT / "Makefile").read_text()
    assert "$(addprefix --unsafe-package ,$(UNSAFE_PACKAGES))" in makefile
    # `make lock` leaves out torch, its CUDA build's packages, and pip and setuptools (the venv's own)
    unsafe = re.search(r"^UNSAFE_PACKAGES := ((?:.*\\\n)*.*)$", makefile, flags=re.M).group(1)
    assert {"torch", "pip", "setuptools", "triton", "cuda-toolkit"} <= set(unsafe.replace("\\", " ").split())


def test_make_installs_torch_first_then_the_hash_checked_lock_then_the_package():
    recipe = (ROOT / "Makefile").read_text().split("$(STAMP):", 1)[1].split("\ninstall:", 1)[0]
    torch = recipe.index("pip install --quiet torch==2.13.0")
    lock = recipe.index("--require-hashes -r $(LOCK)")
    package = recipe.index("--no-deps -e .")
    assert torch < lock < package


def test_this_environment_is_the_locked_one():
    for name in ("mujoco", "numba", "llvmlite", "numpy", "scipy", "gymnasium", "stable-baselines3"):
        assert metadata.version(name) == PINS[name], name
    assert metadata.version("torch").split("+")[0] == "2.13.0"


def test_reports_record_the_simulation_libraries_and_the_platform():
    doc = provenance()
    for name in ("mujoco", "numba", "llvmlite", "numpy", "gymnasium", "torch"):
        assert doc["packages"][name] == metadata.version(name)
    assert {"cpu", "cpu_features", "libc", "mujoco", "numba"} <= set(doc["platform"])


def test_leaderboard_without_out_writes_outside_the_committed_results():
    out = Path(build_parser().parse_args(["leaderboard"]).out)
    assert out.parts[0] != "results" and out.parts[0] in (ROOT / ".gitignore").read_text().replace("/", "").split()
    assert "--out results" in (ROOT / "Makefile").read_text()
