"""Contact (thesis 2.1.2, 2.2.3, 5.1.3, 5.4): the viscoelastic stick-slip interface in the time domain.

``interface`` (polymer springs, the stick-slip march 2.43-2.55) → ``ideal_wave`` (one trajectory per radius
for a pure traveling wave) and ``nonideal_wave`` (points per wavelength for a general wave) → ``wave_contact``
(the rotor and its height in equilibrium under a prescribed stator wave: what the real-time map tabulates).
"""
