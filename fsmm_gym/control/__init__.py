"""The control layer: the controller protocol, each law stated once, its discrete blocks and runtime.

``controller`` (``Controller``, ``RigSpec``: what a law may know of the rig), ``observation`` (the
observation vector's layout), ``discrete`` (linear blocks and their Tustin discretization), ``law``
(the impedance laws' compiled runtime), ``impedance`` (the variable-impedance action mode) and
``passivity`` (the residual's energy tank). It reads the simulation layer's readouts, never a task.
"""
