"""The adaptation-gap gate of issue 18: does adapting the report's law to the episode pay, per task?

For each task (env id), with the candidates of ``configs/gap/grid.yaml`` (``gap_config``):

* **fixed**: the one candidate ranked best (stability rate, then IQM of ``force_error_rel``) on the
  training episodes, scored on the held-out evaluation episodes;
* **oracle**: per evaluation episode, the candidate best on its *twin* (the episode's true
  parameters pinned with ``reset(options=...)``, another noise seed), scored on the episode itself:
  it knows the wall and the base, not the noise;
* **gap** = IQM(fixed) - IQM(oracle), absolute and relative to IQM(fixed), with paired bootstrap
  95% CIs over the evaluation episodes, and both stability rates with Wilson CIs (``gap_stats``);
* the reference entries (the soft set-point, a PI residual on it) on the same episodes: a task
  they solve ranks nobody;
* the verdict (``gap_stats.gate_verdict``).

Compute with ``compute_gap`` (a ``GapTable``), then write or draw it (``GapTable.write``, ``.plot``).
docs/gap.md states the design; ``fsmm gap`` runs it.
"""

from __future__ import annotations

import dataclasses
import json
import time
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym

from fsmm_gym.errors import InvalidParameterError
from fsmm_gym.evaluation.entries import load_entry
from fsmm_gym.evaluation.gap_config import GapConfig, check_stability
from fsmm_gym.evaluation.gap_run import (Arm, Job, candidate_law, episode_parameters, episode_specs, pinning_options,
                                         run_jobs)
from fsmm_gym.evaluation.gap_stats import (ADMIT, ArmScore, PairedGap, gate_verdict, paired_gap, rank_candidates,
                                           select_fixed, select_oracle, strata_labels)
from fsmm_gym.io import atomic_write_json, atomic_write_text


@dataclass(frozen=True)
class GapRow:
    """One task's gap (module docstring)."""

    env_id: str
    fixed: ArmScore  # the fixed candidate on the evaluation episodes
    fixed_train: ArmScore  # the same on the training episodes (where it was chosen)
    oracle: ArmScore
    oracle_picks: dict[str, int]
    gap: PairedGap
    references: tuple[ArmScore, ...]
    verdict: str
    reasons: tuple[str, ...]
    train_ranking: tuple[tuple[str, float, float], ...] = ()

    @property
    def admitted(self) -> bool:
        return self.verdict == ADMIT

    def to_dict(self) -> dict[str, Any]:
        return {"env_id": self.env_id, "fixed": self.fixed.to_dict(), "fixed_train": self.fixed_train.to_dict(),
                "oracle": self.oracle.to_dict(), "oracle_picks": dict(self.oracle_picks), **self.gap.to_dict(),
                "references": [r.to_dict() for r in self.references], "verdict": self.verdict,
                "reasons": list(self.reasons),
                "train_ranking": [{"name": n, "stability_rate": s, "iqm_force_error_rel": e}
                                  for n, s, e in self.train_ranking]}


def _ci(lo_hi: Sequence[float], fmt: str = "{:.3f}") -> str:
    return "[" + ", ".join(fmt.format(x) for x in lo_hi) + "]"


@dataclass(frozen=True)
class GapTable:
    """The gate's result over tasks, with what produced it."""

    rows: tuple[GapRow, ...]
    config: dict[str, Any]
    protocol: dict[str, Any]
    predicted_unstable: dict[str, list[list[float]]] = field(default_factory=dict)
    wall_s: float = 0.0
    provenance: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {"rows": [r.to_dict() for r in self.rows], "config": self.config, "protocol": self.protocol,
                "predicted_unstable": self.predicted_unstable, "wall_s": self.wall_s, **self.provenance}

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2, sort_keys=True, default=float) + "\n"

    def csv_rows(self) -> list[dict[str, Any]]:
        out = []
        for r in self.rows:
            row = {"env_id": r.env_id, "fixed": r.fixed.name}
            for arm, s in (("fixed", r.fixed), ("oracle", r.oracle), *((ref.name, ref) for ref in r.references)):
                row.update({f"{arm}_stable": s.stability_rate, f"{arm}_stable_lo": s.stability_ci[0],
                            f"{arm}_stable_hi": s.stability_ci[1], f"{arm}_iqm": s.iqm,
                            f"{arm}_iqm_lo": s.iqm_ci[0], f"{arm}_iqm_hi": s.iqm_ci[1]})
            g = r.gap
            row.update({"gap": g.gap, "gap_lo": g.gap_ci[0], "gap_hi": g.gap_ci[1], "rel_gap": g.rel_gap,
                        "rel_gap_lo": g.rel_gap_ci[0], "rel_gap_hi": g.rel_gap_ci[1],
                        "stability_gap": g.stability_gap, "verdict": r.verdict, "reasons": "; ".join(r.reasons)})
            out.append(row)
        return out

    def to_markdown(self) -> str:
        p, gate = self.protocol, self.config["gate"]
        refs = [ref.name for ref in self.rows[0].references] if self.rows else []
        lines = [f"# Adaptation gap ({self.config['name']}, {len(self.config['candidates'])} candidates)", "",
                 f"{p['train_episodes']} training and {p['eval_episodes']} evaluation episodes per task (seeds "
                 f"{p['train_seed']}+, {p['eval_seed']}+; oracle twins {p['twin_seed']}+). Gate: admit if the "
                 f"relative gap's 95% CI low >= {gate['rel_gap_ci_low_min']:g}, the fixed law is not near-perfect "
                 f"(IQM < {gate['near_perfect_iqm']:g} at stability 1.0), no reference entry solves the task "
                 f"(IQM < {gate['solved_iqm']:g} at stability 1.0) and the oracle is stable on at least "
                 f"{gate['oracle_stability_min']:g} of the episodes. IQM = IQM of force_error_rel; [95% CI].", "",
                 "| task | fixed tuning | fixed stable | fixed IQM | oracle stable | oracle IQM | gap | rel. gap | "
                 + " | ".join(f"{n} stable / IQM" for n in refs) + " | verdict | why |",
                 "|---" * (10 + len(refs)) + "|"]
        for r in self.rows:
            cells = [r.env_id, f"`{r.fixed.name}`",
                     f"{r.fixed.stability_rate:.3f} {_ci(r.fixed.stability_ci, '{:.2f}')}",
                     f"{r.fixed.iqm:.3f} {_ci(r.fixed.iqm_ci)}",
                     f"{r.oracle.stability_rate:.3f} {_ci(r.oracle.stability_ci, '{:.2f}')}",
                     f"{r.oracle.iqm:.3f} {_ci(r.oracle.iqm_ci)}", f"{r.gap.gap:.3f} {_ci(r.gap.gap_ci)}",
                     f"{r.gap.rel_gap:.2f} {_ci(r.gap.rel_gap_ci, '{:.2f}')}",
                     *(f"{s.stability_rate:.3f} / {s.iqm:.3f}" for s in r.references),
                     f"**{r.verdict}**", "; ".join(r.reasons)]
            lines.append("| " + " | ".join(cells) + " |")
        lines += ["", "Oracle picks (evaluation episodes per candidate, most first):", ""]
        for r in self.rows:
            picks = ", ".join(f"`{n}` {k}" for n, k in sorted(r.oracle_picks.items(), key=lambda x: (-x[1], x[0])))
            lines.append(f"* {r.env_id}: {picks}; stability gain {r.gap.stability_gap:+.3f} "
                         f"{_ci(r.gap.stability_gap_ci)}")
        lines += ["", "Candidates (robust_force_based; predicted unstable walls on the nominal rig, 1e2-1e7 N/m):", "",
                  "| candidate | m_d kg | b_d N·s/m | k_d N/m | tau1 s | tau2 s | unstable walls N/m |",
                  "|---|---|---|---|---|---|---|"]
        for c in self.config["candidates"]:
            ranges = self.predicted_unstable.get(c["name"])
            shown = "not checked" if ranges is None else (", ".join(f"{a:.3g}-{b:.3g}" for a, b in ranges) or "none")
            lines.append(f"| `{c['name']}` | {c['m_d']:.4g} | {c['b_d']:.4g} | {c['k_d']:.4g} | {c['tau1']:.3g} | "
                         f"{c['tau2']:.3g} | {shown} |")
        lines += ["", f"Wall time: {self.wall_s:.0f} s."]
        return "\n".join(lines) + "\n"

    def plot(self, path: str | Path) -> Path:
        """The figure (``gap_plot.plot_gap``): IQM per arm and the relative gap per task."""
        from fsmm_gym.evaluation.gap_plot import plot_gap

        return plot_gap(self, path)

    def write(self, out_dir: str | Path, plots: bool = True) -> dict[str, Path]:
        """``gap.md``, ``gap.json``, ``gap.csv`` (and ``gap.png``) under ``out_dir``, atomically."""
        from fsmm_gym.evaluation.report import csv_text

        out = Path(out_dir)
        paths = {"md": out / "gap.md", "json": out / "gap.json", "csv": out / "gap.csv"}
        atomic_write_text(paths["md"], self.to_markdown())
        atomic_write_json(paths["json"], self.to_dict())
        atomic_write_text(paths["csv"], csv_text(self.csv_rows()) if self.rows else "")
        if plots:
            paths["png"] = self.plot(out / "gap.png")
        return paths


def _candidate_arm(config: GapConfig, name: str) -> Arm:
    cand = next(c for c in config.candidates if c.name == name)
    return Arm(cand.name, law=dict(cand.parameters))


def compute_gap(config: GapConfig, env_ids: Sequence[str], out_dir: str | Path, *, workers: int = 1,
                progress: bool = True, train_episodes: int | None = None, eval_episodes: int | None = None,
                provenance: dict[str, Any] | None = None) -> GapTable:
    """The gate on every task of ``env_ids`` (module docstring); jobs are cached under ``out_dir``.

    Raises:
        InvalidParameterError: No tasks, or episode counts whose seed sets overlap.
        ConfigFileError: A candidate predicted unstable (``gap_config.check_stability``).
    """
    started = time.perf_counter()
    if not env_ids:
        raise InvalidParameterError("tasks", env_ids, "must name at least one env id")
    proto = dataclasses.replace(config.protocol, **{k: v for k, v in (("train_episodes", train_episodes),
                                                                       ("eval_episodes", eval_episodes)) if v})
    if (problem := proto.overlap()) is not None:
        raise InvalidParameterError("episodes", (proto.train_episodes, proto.eval_episodes), problem)
    predicted = check_stability(config)
    arms = [Arm(c.name, law=dict(c.parameters)) for c in config.candidates]
    refs = [Arm(load_entry(r).name, entry=r) for r in config.reference_entries]
    sets = {}
    for env_id in env_ids:
        for arm in arms:  # a law that does not fit the task's rig fails here, before any episode
            gym.make(env_id, controller=candidate_law(arm.law)).close()
        train = episode_specs("train", proto.train_seed, proto.train_episodes)
        evals = episode_specs("eval", proto.eval_seed, proto.eval_episodes)
        twins = episode_specs("twin", proto.twin_seed, proto.eval_episodes,
                              pinning_options(env_id, episode_parameters(env_id, evals)))
        sets[env_id] = (train, evals, twins)
    first = [Job(e, a, s) for e in env_ids for a in arms for s in sets[e][::2]]  # train and twin sets
    first += [Job(e, a, sets[e][1]) for e in env_ids for a in refs]
    results = dict(zip(((j.env_id, j.arm.name, j.episodes[0].part) for j in first),
                       run_jobs(first, out_dir, workers, progress, "gap: candidates")))
    picks, fixed, second = {}, {}, []
    for env_id in env_ids:
        fixed[env_id] = select_fixed({a.name: results[env_id, a.name, "train"] for a in arms})
        picks[env_id] = select_oracle({a.name: results[env_id, a.name, "twin"] for a in arms})
        evals = sets[env_id][1]
        second.append(Job(env_id, _candidate_arm(config, fixed[env_id]), evals))
        for name in sorted(set(picks[env_id]) - {fixed[env_id]}):
            second.append(Job(env_id, _candidate_arm(config, name),
                              tuple(ep for ep, p in zip(evals, picks[env_id]) if p == name)))
    done = run_jobs(second, out_dir, workers, progress, "gap: fixed and oracle")
    by_seed = {(j.env_id, j.arm.name, ep.seed): rec
               for j, recs in zip(second, done) for ep, rec in zip(j.episodes, recs)}
    rows = []
    for env_id in env_ids:
        evals = sets[env_id][1]
        fixed_recs = [by_seed[env_id, fixed[env_id], ep.seed] for ep in evals]
        oracle_recs = [by_seed[env_id, p, ep.seed] for ep, p in zip(evals, picks[env_id])]
        labels = strata_labels(fixed_recs)
        f_score, o_score = ArmScore.of(fixed[env_id], fixed_recs, labels), ArmScore.of("oracle", oracle_recs, labels)
        gap = paired_gap([r["force_error_rel"] for r in fixed_recs], [r["force_error_rel"] for r in oracle_recs],
                         [r["stable"] for r in fixed_recs], [r["stable"] for r in oracle_recs], labels)
        ref_scores = tuple(ArmScore.of(a.name, results[env_id, a.name, "eval"], labels) for a in refs)
        verdict, reasons = gate_verdict(f_score, o_score, gap, ref_scores, config.gate)
        train_recs = {a.name: results[env_id, a.name, "train"] for a in arms}
        rows.append(GapRow(env_id, f_score, ArmScore.of(fixed[env_id], train_recs[fixed[env_id]]), o_score,
                           dict(Counter(picks[env_id])), gap, ref_scores, verdict, tuple(reasons),
                           tuple(rank_candidates(train_recs))))
    return GapTable(tuple(rows), config.to_dict(), dataclasses.asdict(proto), predicted,
                    time.perf_counter() - started, provenance or {})
