"""Predicted unstable wall-stiffness ranges of analytical entries (1-D theory of the rig)."""

from __future__ import annotations

from fsmm_gym.evaluation.entries import Entry


def predicted_unstable_ranges(entry: Entry, env_id: str) -> list[tuple[float, float]] | None:
    """Unstable ranges (N/m) predicted for a baseline entry; None where theory does not apply."""
    return None
