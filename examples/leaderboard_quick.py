"""The `quick` suite (10 episodes) for one baseline entry, written to a temporary folder."""

import subprocess
import sys
import tempfile
from pathlib import Path

with tempfile.TemporaryDirectory() as out:
    subprocess.run([sys.executable, "-m", "fsmm_gym.cli", "leaderboard", "--suite", "quick", "--entries",
                    "robust_force_fig4_7", "--out", out, "--no-progress", "--no-plots"], check=True)
    table = (Path(out) / "leaderboard.md").read_text()
    print(next(line for line in table.splitlines() if "| robust_force_fig4_7 |" in line))
