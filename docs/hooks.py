"""MkDocs hook: add the optional pages to the navigation where they exist.

Pages written beside this site (vector envs, entries, rl-zoo3, safe RL, the suite leaderboard) join
the navigation before the API reference once their file is in ``docs/``; until then the strict build passes
without them.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

OPTIONAL_PAGES = {
    "vector_envs.md": "Vector envs and SB3",
    "entries.md": "Leaderboard entries",
    "rl_zoo3.md": "rl-zoo3",
    "safe_rl.md": "Safe RL",
    "suite.md": "The suite leaderboard",
    "gap.md": "The adaptation-gap gate",
    "rivals.md": "Tuned, adaptive and learned rivals",
}


def on_config(config: Any) -> Any:
    """Insert each optional page that exists before the last nav item (the API reference)."""
    docs = Path(config["docs_dir"])
    extra = [{title: name} for name, title in OPTIONAL_PAGES.items() if (docs / name).is_file()]
    config["nav"][-1:-1] = extra
    return config
