"""Structure (thesis 2.1, 2.2.1-2.2.2, 2.2.4, 5.1.1, 5.3): materials, Rayleigh-Ritz stator and rotor, presets.

``materials`` (complex constants, 2.7) → ``shape_functions`` (5.1-5.8) → ``cross_section`` (the bodies'
radial profiles) → ``rayleigh_ritz`` (M, K, Θ, C_p: 2.33-2.34) → ``presets`` (the motors' YAML files) →
``motor`` (``build_motor``: the B0,N modal model with the (5.10) update, the contract the contact uses).
"""
