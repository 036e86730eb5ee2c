"""Real time (beyond the thesis): the motor in time, fast enough for a 1 kHz physics step.

``opmap`` (the contact response tabulated from the full model, cached) → ``transient`` (stator envelope,
rotor speed and angle integrated on the map) with ``thermal`` (the three-node temperature network).
"""
