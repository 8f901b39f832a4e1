"""Every script of examples/ runs from another folder, and the notebook's code cells run in order."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
EXPECTED = {  # what each script prints, in part
    "quickstart.py": "contact force",
    "vector_env.py": "mean relative force error",
    "leaderboard_quick.py": "| robust_force_fig4_7 |",
    "analysis.py": "without Q 1733-2455",
}


def test_every_script_is_listed():
    assert {p.name for p in EXAMPLES.glob("*.py")} == set(EXPECTED)


@pytest.mark.timeout(300)
@pytest.mark.parametrize("script", sorted(EXPECTED))
def test_the_script_runs(script, tmp_path):
    proc = subprocess.run([sys.executable, str(EXAMPLES / script)], cwd=tmp_path, capture_output=True, text=True,
                          timeout=280)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert EXPECTED[script] in proc.stdout


@pytest.mark.timeout(300)
def test_the_notebook_runs(tmp_path, monkeypatch, capsys):
    notebook = json.loads((EXAMPLES / "stiffness_sweep.ipynb").read_text())
    assert notebook["nbformat"] == 4
    code = "\n\n".join("".join(c["source"]) for c in notebook["cells"] if c["cell_type"] == "code")
    monkeypatch.chdir(tmp_path)
    exec(compile(code, "stiffness_sweep.ipynb", "exec"), {"__name__": "__main__"})
    assert "1e+03" in capsys.readouterr().out
