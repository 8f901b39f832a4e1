"""Which frequencies of the force error each rival leaves: its spectrum on a task's episodes (issue 19).

Runs every member of each entry on the episodes of a task's suite (``lockstep_rollouts``, as the
leaderboard runs them) and splits the relative force error ``e(t) = (F - F*) / F*`` over the
leaderboard's error window (``[t_s + FORCE_ERROR_DELAY_S, t_end]``, the window of
``force_error_rel``) into its mean (the static offset) and frequency bands (Parseval: the bands'
mean squares and the mean's square add up to ``force_error_rel``'s square). The JSON holds, per
entry, each band's RMS (root of the mean over member-episodes of its mean square) and the mean
Welch spectrum of the mean-free error; the plot draws the spectra. Diverged episodes are left out
(their error has no spectrum) and counted.

Usage::

    python scripts/error_spectra.py --task base_shaker --entries robust_force_tuned \\
        residual_ppo_integral_tuned_base_shaker --out results/rivals/spectra
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import numpy as np

import fsmm_gym  # noqa: F401  (registers the envs)
from fsmm_gym.evaluation.entries import load_entry
from fsmm_gym.evaluation.metrics import FORCE_ERROR_DELAY_S
from fsmm_gym.evaluation.rollout import lockstep_rollouts
from fsmm_gym.evaluation.suites import load_suite
from fsmm_gym.evaluation.trace import EpisodeTrace
from fsmm_gym.io import atomic_path, atomic_write_json, atomic_write_text

BANDS_HZ = ((0.0, 2.0), (2.0, 20.0), (20.0, np.inf))  # slow tracking; base modes (3-14 Hz) and shakers; contact modes
WELCH_SEGMENT_S = 1.0  # s: ~1 Hz resolution


def relative_error(trace: EpisodeTrace) -> np.ndarray:
    """``(F - F*) / F*`` over the window of ``force_error_rel``."""
    window = trace.since(trace.step_time_s + FORCE_ERROR_DELAY_S)
    return (trace.contact_force[window] - trace.target_force[window]) / trace.target_force[window]


def band_mean_squares(error: np.ndarray, dt_s: float) -> tuple[float, list[float]]:
    """The square of ``error``'s mean and its mean-free part's mean square in each of ``BANDS_HZ``
    (from the periodogram, so they add up to ``mean(error**2)``)."""
    mean = float(np.mean(error))
    spectrum = np.fft.rfft(error - mean)
    freqs = np.fft.rfftfreq(error.size, dt_s)
    power = np.abs(spectrum) ** 2 / error.size**2
    power[1:] *= 2.0  # one-sided
    if error.size % 2 == 0:
        power[-1] /= 2.0  # the Nyquist bin has no mirror
    return mean**2, [float(power[(freqs >= lo) & (freqs < hi)].sum()) for lo, hi in BANDS_HZ]


def entry_spectrum(name: str, suite_name: str, task: str) -> dict[str, Any]:
    """Band RMS and mean Welch spectrum of ``name``'s relative force error on ``task``'s suite."""
    from scipy.signal import welch

    suite = load_suite(suite_name, task=task)
    entry = load_entry(name).for_task(suite.env_id)
    offsets, bands, psds, diverged, freqs = [], [], [], 0, None
    for member in entry.members:
        env = entry.make_env(suite.env_id)
        try:
            policy = entry.make_policy(env, member)
        finally:
            env.close()
        for _, trace in lockstep_rollouts(suite.env_id, entry.env_config(), suite.episodes, policy):
            if trace.diverged:
                diverged += 1
                continue
            error = relative_error(trace)
            offset, band = band_mean_squares(error, trace.control_dt_s)
            offsets.append(offset)
            bands.append(band)
            nperseg = min(error.size, int(round(WELCH_SEGMENT_S / trace.control_dt_s)))
            freqs, psd = welch(error - error.mean(), fs=1.0 / trace.control_dt_s, nperseg=nperseg)
            psds.append(psd)
    band_ms = np.mean(bands, axis=0)
    return {"entry": name, "env_id": suite.env_id, "suite": suite.name, "member_episodes": len(bands),
            "diverged": diverged, "static_offset_rms": float(np.sqrt(np.mean(offsets))),
            "bands_hz": [[lo, None if np.isinf(hi) else hi] for lo, hi in BANDS_HZ],
            "band_rms": [float(np.sqrt(v)) for v in band_ms],
            "total_rms": float(np.sqrt(np.mean(offsets) + band_ms.sum())),
            "welch_freq_hz": [float(f) for f in freqs], "welch_psd_per_hz": [float(v) for v in np.mean(psds, axis=0)]}


def markdown(task: str, rows: list[dict[str, Any]]) -> str:
    heads = [f"{lo:g}–{'∞' if hi is None else f'{hi:g}'} Hz" for lo, hi in rows[0]["bands_hz"]]
    lines = [f"# Relative force error by frequency on {task} ({rows[0]['suite']} suite; `scripts/error_spectra.py`)", "",
             "RMS over member-episodes of the error's parts; their squares add up to the total's square.", "",
             f"| entry | member-episodes (diverged) | static offset | {' | '.join(heads)} | total |",
             "|---|---|---|" + "---|" * len(heads) + "---|"]
    for r in rows:
        lines.append(f"| {r['entry']} | {r['member_episodes']} ({r['diverged']}) | {r['static_offset_rms']:.3f} | "
                     + " | ".join(f"{v:.3f}" for v in r["band_rms"]) + f" | {r['total_rms']:.3f} |")
    return "\n".join(lines) + "\n"


def plot(task: str, rows: list[dict[str, Any]], path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.2))
    for r in rows:
        f, p = np.asarray(r["welch_freq_hz"]), np.asarray(r["welch_psd_per_hz"])
        ax.loglog(f[1:], p[1:], lw=1.2, label=f"{r['entry']} (offset {r['static_offset_rms']:.3f})")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("PSD of (F - F*)/F* (1/Hz)")
    ax.set_title(f"{task}: mean spectrum of the mean-free relative force error")
    ax.legend(fontsize=7)
    ax.grid(True, which="both", alpha=0.3)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", required=True, help="task slug or env id (its shipped suites)")
    parser.add_argument("--entries", nargs="+", required=True, help="entry names or YAML paths")
    parser.add_argument("--suite", default="standard", help="the task's suite (default: %(default)s)")
    parser.add_argument("--out", type=Path, default=Path("results/rivals/spectra"), help="output folder")
    args = parser.parse_args(argv)
    rows = []
    for k, name in enumerate(args.entries, start=1):
        print(f"[{k}/{len(args.entries)}] {name}", file=sys.stderr, flush=True)
        rows.append(entry_spectrum(name, args.suite, args.task))
    slug = args.task.replace("/", "_")
    atomic_write_json(args.out / f"{slug}.json", {"task": args.task, "entries": rows})
    atomic_write_text(args.out / f"{slug}.md", markdown(args.task, rows))
    plot(args.task, rows, args.out / f"{slug}.png")
    print(markdown(args.task, rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
