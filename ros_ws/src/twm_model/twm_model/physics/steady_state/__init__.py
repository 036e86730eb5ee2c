"""Steady state (thesis 2.2.5-2.2.7, 5.1.3, 5.5, 5.6): harmonic balance by alternating frequency/time.

``ideal_solver`` / ``nonideal_solver`` (the residuals and Newton iterations of 2.76) → ``ideal`` (operating
points and speed-torque curves of an ideal traveling wave) and ``nonideal`` (split modes, phase and amplitude
control, harmonics) → ``performance`` (metrics 2.67-2.75 and the loss breakdown 5.19-5.40).
"""
