"""The task layer: what an episode asks of the model (as dm_control's suite: one file per task).

``parameters`` and ``randomization`` (the per-episode parameter space), ``models`` (what the batched
core needs of each contact model) and the tasks themselves: ``force_step`` (``ContactTask``: press
on the wall and follow a force step, the task of ``FSMMContact-v0``).
"""
