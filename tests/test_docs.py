"""The docs site builds with warnings as errors, the README links to its pages, and the env kwargs are typed."""

from __future__ import annotations

import inspect
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from fsmm_gym.envs import base
from fsmm_gym.envs.contact_1d_v0 import FSMMContact1DEnv
from fsmm_gym.envs.contact_v0 import FSMMContactRigEnv
from fsmm_gym.envs.typed import TypedContactEnv

ROOT = Path(__file__).resolve().parents[1]
mkdocs = pytest.importorskip("mkdocs", reason="mkdocs is not installed (the dev extra: pip install -e '.[dev]')")


def _build(config: Path, site: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--config-file", str(config),
                           "--site-dir", str(site)], capture_output=True, text=True, timeout=280,
                          env={"NO_MKDOCS_2_WARNING": "1", "PATH": "/usr/bin:/bin"})


@pytest.mark.timeout(300)
def test_the_site_builds_strict_with_every_page_and_the_api_reference(tmp_path):
    proc = _build(ROOT / "mkdocs.yml", tmp_path / "site")
    assert proc.returncode == 0, proc.stderr[-3000:]
    for page in yaml.safe_load((ROOT / "mkdocs.yml").read_text())["nav"]:
        name = next(iter(page.values()))
        assert (tmp_path / "site" / ("index.html" if name == "index.md" else f"{name[:-3]}/index.html")).is_file()
    api = (tmp_path / "site" / "api" / "index.html").read_text()
    assert "residual_energy_tank_j" in api and "resolve_config" in api and "unstable_stiffness_ranges" in api


@pytest.mark.timeout(300)
def test_an_optional_page_joins_the_navigation_once_it_exists(tmp_path):
    shutil.copytree(ROOT / "docs", tmp_path / "docs")
    (tmp_path / "docs" / "safe_rl.md").unlink(missing_ok=True)
    (tmp_path / "docs" / "safe_rl.md").write_text("# Safe RL\n\nA page written later.\n")
    config = (ROOT / "mkdocs.yml").read_text().replace("paths: [.]", f"paths: [{ROOT}]")
    (tmp_path / "mkdocs.yml").write_text(config)
    proc = _build(tmp_path / "mkdocs.yml", tmp_path / "site")
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert 'href="safe_rl/"' in (tmp_path / "site" / "index.html").read_text()


def test_the_readme_links_every_docs_page_and_each_link_exists():
    readme = (ROOT / "README.md").read_text()
    links = re.findall(r"\]\((docs/[^)#]+)", readme)
    assert all((ROOT / link).exists() for link in links), links
    nav = {next(iter(p.values())) for p in yaml.safe_load((ROOT / "mkdocs.yml").read_text())["nav"]}
    assert {f"docs/{page}" for page in nav - {"index.md"}} <= set(links)


def test_the_typed_env_signature_is_every_option_field_and_the_face_s_own_kwargs():
    from dataclasses import fields

    typed = inspect.signature(TypedContactEnv.__init__).parameters
    options = {f.name: f.default for group in base.OPTION_GROUPS for f in fields(group)}
    face = {n: p.default for n, p in inspect.signature(base.FSMMContactEnv.__init__).parameters.items()
            if p.kind is inspect.Parameter.KEYWORD_ONLY}
    assert {n: p.default for n, p in typed.items() if p.kind is inspect.Parameter.KEYWORD_ONLY} == {**options, **face}
    assert set(base.env_kwarg_names()) == set(options)  # each kwarg is a field of exactly one group
    assert len(base.env_kwarg_names()) == len(set(base.env_kwarg_names()))
    for cls in (FSMMContactRigEnv, FSMMContact1DEnv):
        assert "residual_scale" in inspect.signature(cls).parameters
