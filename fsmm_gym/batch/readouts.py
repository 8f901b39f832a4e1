"""What one step of the batched core reads out: ``StepResult`` (the kernel's output rows) and the
per-step info of every slot, whose keys and columns are stated once here (``info_layout``).
"""

from __future__ import annotations

import operator
from dataclasses import dataclass
from typing import Any

import numpy as np

from fsmm_gym.batch.kernel import (I_BASE_ACCELERATION, I_CLIPPED, I_CONTACT, I_DIVERGED, I_IN_CONTACT, I_MEASURED,
                                   I_PENETRATION, I_SATURATION, I_TARGET, I_TERMS, I_TIME, O_DIVERGED, O_REWARD, O_TICKS)
from fsmm_gym.tasks.contact_terms import COST_TERMS, REWARD_TERMS

STEP_TERMS = (*REWARD_TERMS, "cost", *COST_TERMS)  # in the order of fsmm_gym.tasks.force_step.step_reward
# the info of every step: readouts after it, then STEP_TERMS (BatchedCore.step_info, built once)
INFO_KEYS = ("time_s", "target_force", "contact_force", "measured_force", "penetration", "base_acceleration",
             "in_contact", "diverged", "action_clipped", "actuator_saturation_fraction", "commanded_force", *STEP_TERMS)
IMPEDANCE_INFO_KEYS = ("desired_damping", "desired_stiffness")  # the applied (b_d, k_d), variable impedance only
SUPERVISOR_INFO_KEY = "residual_supervisor_gate"  # with a residual supervisor only: 1 open, 0 switched off


@dataclass
class StepResult:
    """What one ``BatchedCore.step`` produced, per slot (rows of inactive slots are zero or stale).
    Its arrays are the core's buffers, written again by the next step: copy what you keep.

    Attributes:
        observation: (B, obs size) float32 observations after the step.
        out: (B, ``kernel.N_OUT``) the kernel's step outputs (reward, terms, costs, counters).
        info: (B, ``kernel.info_width(d)``) the per-step info rows (``BatchedCore.step_info``).
    """

    observation: np.ndarray
    out: np.ndarray
    info: np.ndarray
    terminated: np.ndarray  # (B,) bool: the task ended the episode (Task.terminated; a divergence by default)
    task_info: dict[str, np.ndarray]  # the task's extra info keys (Task.info), (B,) each

    @property
    def reward(self) -> np.ndarray:
        return self.out[:, O_REWARD]

    @property
    def diverged(self) -> np.ndarray:
        return self.out[:, O_DIVERGED] != 0.0

    @property
    def valid_ticks(self) -> np.ndarray:
        """(B,) ticks recorded in the core's trace buffers (all but a diverged one)."""
        return (self.out[:, O_TICKS] - self.out[:, O_DIVERGED]).astype(np.int64)


def info_layout(task_dim: int, variable_impedance: bool,
                supervised: bool = False) -> tuple[tuple[str, int, int, type], ...]:
    """Where each info key sits in a kernel info row: ``(key, column, width, type)``, width 0 for a
    scalar of that Python type, else a vector of ``width`` floats; in the order of ``INFO_KEYS``
    (then ``IMPEDANCE_INFO_KEYS`` in the variable-impedance mode, or ``SUPERVISOR_INFO_KEY`` with a
    residual supervisor, in the same column)."""
    d = task_dim
    layout = (("time_s", I_TIME, 0, float), ("target_force", I_TARGET, 0, float), ("contact_force", I_CONTACT, 0, float),
              ("measured_force", I_MEASURED, 0, float), ("penetration", I_PENETRATION, 0, float),
              ("base_acceleration", I_BASE_ACCELERATION, d, float), ("in_contact", I_IN_CONTACT, 0, bool),
              ("diverged", I_DIVERGED, 0, bool), ("action_clipped", I_CLIPPED, 0, int),
              ("actuator_saturation_fraction", I_SATURATION, 0, float),
              ("commanded_force", I_BASE_ACCELERATION + d, d, float),
              *((name, I_TERMS + i, 0, float) for i, name in enumerate(STEP_TERMS)))
    if variable_impedance:
        layout += tuple((name, I_BASE_ACCELERATION + 2 * d + i, 0, float) for i, name in enumerate(IMPEDANCE_INFO_KEYS))
    elif supervised:
        layout += ((SUPERVISOR_INFO_KEY, I_BASE_ACCELERATION + 2 * d, 0, float),)
    return layout


class InfoReader:
    """The per-step info of a core's slots, read from the kernel's info rows by ``info_layout``
    (for task dimension ``task_dim``, with the variable-impedance or supervisor column)."""

    def __init__(self, task_dim: int, variable_impedance: bool, supervised: bool) -> None:
        self.layout = info_layout(task_dim, variable_impedance, supervised)
        # slot_infos' plan: the float scalars picked at once, the other scalars converted, the vectors sliced
        scalars = [(key, col) for key, col, width, kind in self.layout if not width and kind is float]
        self._columns = (
            ([key for key, _ in scalars], operator.itemgetter(*[col for _, col in scalars])),
            [(key, col, kind) for key, col, width, kind in self.layout if not width and kind is not float],
            [(key, col, width) for key, col, width, kind in self.layout if width])

    def step_info(self, r: StepResult) -> dict[str, np.ndarray]:
        """The per-step info (``INFO_KEYS``, then ``IMPEDANCE_INFO_KEYS`` in the variable-impedance
        mode, then the task's keys) of every slot, as arrays (B, ...), from the kernel's info rows."""
        info = {key: (r.info[:, col:col + width].copy() if width else r.info[:, col].astype(kind))
                for key, col, width, kind in self.layout}
        info.update({key: value.copy() for key, value in r.task_info.items()})
        return info

    def slot_infos(self, r: StepResult) -> list[dict[str, Any]]:
        """The per-step info of each slot (``step_info``) as plain Python values (vectors as tuples)."""
        floats, converted, vectors = self._columns
        infos = []
        for row in r.info.tolist():
            info = dict(zip(floats[0], floats[1](row)))
            for key, col, kind in converted:
                info[key] = kind(row[col])
            for key, col, width in vectors:
                info[key] = tuple(row[col:col + width])
            infos.append(info)
        for key, value in r.task_info.items():
            for b, v in enumerate(value.tolist()):
                infos[b][key] = v
        return infos
