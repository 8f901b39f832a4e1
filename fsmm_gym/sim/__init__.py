"""The simulation layer: MuJoCo access, the physics with its wall law, kinematics, the rig, sensors, frames.

``rig`` (the report's Table 4.1 and Appendix A numbers), ``kinematics`` (the two-link arm in closed
form, compiled), ``native`` (MuJoCo's C step and pointers for compiled code), ``physics`` (the only
code touching ``MjData``: the wall law written once), ``sensors`` (encoders, F/T, accelerometer)
and ``rendering`` (frames of a slot). Nothing here knows a controller, a task or a batch.
"""
