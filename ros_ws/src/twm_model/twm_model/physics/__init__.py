"""twm_model.physics: the ROS-free numpy/scipy motor model (thesis: T. S. Glenn, MIT 2002).

Sub-packages in the order of the thesis: ``structure`` (materials, Rayleigh-Ritz stator and rotor, presets,
``build_motor``) → ``contact`` (the stick-slip polymer interface in the time domain) → ``steady_state``
(harmonic balance, operating points, curves, losses) → ``realtime`` (the operating-point map, the motor in
time, temperatures). Shared by all: ``drive`` (the commanded voltages), ``reference_data`` (the thesis's
tables) and ``jit`` (numba, optional). Modules are imported on demand.
"""
