"""The motor in time (physics/transient.py) on the USR60's operating-point map (built by ``make maps``)."""

import copy
import dataclasses

import numpy as np
import pytest
import scipy.linalg

from twm_model.physics.drive import Drive
from twm_model.physics.realtime import opmap, thermal, transient
from twm_model.physics.realtime.transient import MotorSimulator
from twm_model.physics.steady_state import performance
from twm_model.physics.structure.presets import load_preset


@pytest.fixture(scope="module")
def usr60():
    return opmap.load_or_build("usr60", "nom")


def _simulator(m, dt=1e-3, **kwargs):
    return MotorSimulator(m, thermal.load_parameters(load_preset("usr60")), dt=dt, **kwargs)


def _drive(m, voltage=150.0, offset=400.0):
    """Symmetric drive ``offset`` [Hz] above the lowest stable frequency (the speed peak), 150 V."""
    return Drive.symmetric(voltage, m.constants["lowest_stable_hz"] + offset)


def _force_and_torque(sim, x, temperature, passive=False):
    """(F_c, F_s) as a real 4-vector and the interface torque τ at x = (Re Z_c, Im Z_c, Re Z_s, Im Z_s, Ω)."""
    zc, zs, speed = x[0] + 1j * x[1], x[2] + 1j * x[3], x[4]
    k_plus, k_minus, torque, _ = transient._contact(sim._maps, sim.frequency, temperature, zc, zs, speed, sim._crest,
                                                    sim._a_min, sim._fric, passive, np.zeros(transient.N_OUT),
                                                    np.empty((0, 0)), transient._WAVE_CHANNELS, opmap.NO_CACHE)
    fp, fm = k_plus * 0.5 * (zc + 1j * zs), k_minus * 0.5 * (zc - 1j * zs)  # F± = k± a±
    fc, fs = fp + fm, -1j * (fp - fm)  # Z_c = a+ + a-, Z_s = -i a+ + i a-
    return np.array([fc.real, fc.imag, fs.real, fs.imag, torque])


@pytest.mark.parametrize("norm", [1e-3, 0.3, 5.0, 60.0])
def test_step_phi1_matches_scipy(norm):
    """The step's φ₁(A) = Σ A^k/(k+1)! of a 6x6 matrix (scaling, Paterson-Stockmeyer, squaring) against the
    upper right block of scipy.linalg.expm([[A, I], [0, 0]]); a singular A (the angle column) included."""
    rng = np.random.default_rng(3)
    for trial in range(10):
        a = rng.standard_normal((6, 6))
        if trial % 2:
            a[:, 5] = 0.0  # θ does not act on the state without a spring load
        a *= norm / np.abs(a).sum(axis=1).max()
        out = np.empty((6, 6))
        transient._phi1(a, out, np.empty((5, 6, 6)))
        ref = scipy.linalg.expm(np.block([[a, np.eye(6)], [np.zeros((6, 12))]]))[:6, 6:]
        np.testing.assert_allclose(out, ref, rtol=0, atol=1e-11 * np.abs(ref).max())


def test_reusing_the_step_jacobian_changes_the_motion_by_a_few_millionths(usr60):
    """Keeping J and expanding the contact about where it was taken while the state stays within
    JACOBIAN_REUSE (an error of order JACOBIAN_REUSE²), against a new J and a map lookup every step: start-up,
    a load step, a frequency step, off and on again, at 1, 10 and 100 ms per call. (Measured: 2.5e-6 of the
    scale, in the start-up, where the two take different steps under the energy control.)"""
    runs = []
    for reuse in (0.0, transient.JACOBIAN_REUSE):
        sim = _simulator(usr60)
        sim.jacobian_reuse = reuse
        record = []
        for drive, load, calls, per in [(_drive(usr60), transient.Load(), 100, 1),
                                        (_drive(usr60), transient.Load(constant=0.3), 30, 10),
                                        (_drive(usr60, offset=1000.0), transient.Load(viscous=0.01), 30, 10),
                                        (None, transient.Load(), 10, 10),
                                        (_drive(usr60, offset=200.0), transient.Load(), 30, 100)]:
            sim.set_drive(drive)
            sim.set_load(load)
            for _ in range(calls):
                sim.step(per)
                record.append([sim.snapshot().speed, *np.abs(sim.stator_modal)])
        runs.append(np.array(record))
    fresh, reused = runs
    scale = np.abs(fresh).max(axis=0)
    assert scale[0] > 10.0  # it runs [rad/s]
    assert np.all(np.abs(reused - fresh) <= 5e-6 * scale)


def test_cached_lookups_equal_fresh_ones(usr60):
    """The time step's lookup cache (nodes contracted over f and T) changes nothing but the rounding, and
    starts over when f or T changes."""
    arrays = usr60.kernel_arrays()
    cache = opmap.new_cache(arrays[0], arrays[5])
    rng = np.random.default_rng(7)
    lo, hi = np.log(usr60.amplitude[0]), np.log(usr60.amplitude[-1])
    for f, temperature in [(40.8e3, 300.0), (40.8e3, 300.0), (41.5e3, 300.0), (41.5e3, 330.0)]:
        for u, rho, s in rng.uniform((lo, 0.0, -0.5), (hi, 0.9, 3.0), (20, 3)):
            results = []
            for c in (opmap.NO_CACHE, cache):
                out, grads = np.zeros(opmap.N_OUT), np.zeros((3, opmap.N_OUT))
                opmap.lookup_kernel(*arrays, f, temperature, u, rho, s, opmap.ALL_CHANNELS, out, grads, c)
                results.append(np.concatenate([out, grads.ravel()]))
            np.testing.assert_allclose(results[1], results[0], rtol=1e-12, atol=1e-12 * np.abs(results[0]).max())


@pytest.mark.parametrize("rho, size, passive", [(0.0, 0.53, False), (0.37, 0.53, False), (0.2, 2.7, False),
                                               (0.2, 0.53, True)])
def test_contact_jacobian_matches_finite_differences(usr60, rho, size, passive):
    """The (F, τ) Jacobian w.r.t. (Z, Ω) the integrator linearises with, against central differences (at a
    point off every grid node of the map's piecewise-linear axes): inside the map, above it (``size`` > 1:
    the crest-contact extrapolation) and without a drive (``passive``: the pumped backward wave's clamp)."""
    sim = _simulator(usr60)
    sim.set_drive(_drive(usr60))
    temperature = 308.0
    a = size * usr60.amplitude[-1] * np.exp(0.4j)
    plus, minus = a, rho * a * np.exp(1.1j)  # forward-dominant wave with a standing part
    crest = 2 * np.pi * sim.frequency * sim._crest * abs(a)
    x0 = np.array([(plus + minus).real, (plus + minus).imag, (-1j * (plus - minus)).real,
                   (-1j * (plus - minus)).imag, -0.73 * crest])  # motoring: the forward wave turns it to -θ
    jac = np.empty((5, 5))
    transient._contact(sim._maps, sim.frequency, temperature, x0[0] + 1j * x0[1], x0[2] + 1j * x0[3], x0[4],
                       sim._crest, sim._a_min, sim._fric, passive, np.zeros(transient.N_OUT), jac,
                       transient._WAVE_CHANNELS, sim._cache)
    steps = np.array([1e-6 * abs(a)] * 4 + [1e-6 * crest])
    fd = np.empty((5, 5))
    for j in range(5):
        dx = np.zeros(5)
        dx[j] = steps[j]
        fd[:, j] = (_force_and_torque(sim, x0 + dx, temperature, passive)
                    - _force_and_torque(sim, x0 - dx, temperature, passive)) / (2 * steps[j])
    scale = np.abs(fd).max(axis=1, keepdims=True)  # per row: the force rows and the torque row
    assert np.all(np.abs(jac - fd) <= 1e-4 * scale)


def _start_up(m, dt, duration=0.03, load=0.1):
    """Speeds [rad/s] every millisecond of a start-up from rest at 150 V under a constant load [N m]."""
    sim = _simulator(m, dt=dt)
    sim.set_load(transient.Load(constant=load))
    sim.set_drive(_drive(m))
    speeds = []
    for _ in range(int(round(duration / 1e-3))):
        sim.step(int(round(1e-3 / dt)))
        speeds.append(sim.snapshot().speed)
    return np.array(speeds), sim


def test_start_up_converges_with_the_step_size(usr60):
    """Start-up from rest (the wave builds up and rings at the detuning for a few ms) at several steps, against
    a 7.8 µs reference: within 0.1 % of the speed at 62.5 and 31.25 µs (there the energy control, not the step,
    sets the error: measured 5.6e-4 and 3.4e-4), and at the node's default 1 ms step the ringing is within
    10 % and the settled speed within 0.01 %."""
    ref, _ = _start_up(usr60, 7.8125e-6)
    scale = abs(ref[-1])
    assert scale > 1.0  # it runs [rad/s]
    err = {dt: np.abs(_start_up(usr60, dt)[0] - ref) / scale for dt in (31.25e-6, 62.5e-6, 1e-3)}
    assert err[62.5e-6].max() < 1e-3
    assert err[31.25e-6].max() < 1e-3
    assert err[1e-3].max() < 0.1
    assert err[1e-3][20:].max() < 1e-4  # settled after 20 ms


def test_steady_state_power_balance(usr60):
    """Settled under load: electrical input = every loss + shaft output (the map's loss channels and the
    electrical side are computed independently)."""
    speeds, sim = _start_up(usr60, 1e-3, duration=0.3, load=0.15)
    assert abs(speeds[-1] - speeds[-20]) < 1e-3 * abs(speeds[-1])  # settled
    p_in = sim.electrical()["input_power"]
    p_out = sim.snapshot().speed * sim.snapshot().load_torque
    assert p_out > 0.1 * p_in  # a real operating point, not a stalled one
    assert abs(p_in - sim.losses().total - p_out) <= 0.03 * p_in


def test_electrical_side_agrees_with_the_general_power_formulas(usr60):
    """The compiled fundamental-only electrical side equals :mod:`performance` (2.61, 2.74, 5.18-5.24)."""
    sim = _simulator(usr60)
    sim.set_drive(_drive(usr60))
    sim.step(50)
    sim.step(0)  # the electrical side at the present temperatures (a step computes it before heating)
    lam, theta, cp, sensor, c_sensor = sim.linear()
    z, v, omega = sim.stator_modal, sim.voltages(), 2 * np.pi * sim.frequency
    e = sim.electrical()
    p_em = performance.electromechanical_power(omega, v, theta, z)
    p_diel = performance.dielectric_power(omega, v, cp)
    tol = {"rel": 1e-10, "abs": 1e-12 * abs(p_em)}
    np.testing.assert_allclose(e["current"], performance.currents(omega, v, theta, cp, z)[0], rtol=1e-10)
    assert e["sensor"] == pytest.approx(complex(performance.sensor_voltage(sensor, c_sensor, z)), rel=1e-10)
    assert e["input_power"] == pytest.approx(p_em + p_diel, **tol)
    assert e["dielectric"] == pytest.approx(p_diel, **tol)
    assert e["piezoelectric"] == pytest.approx(p_em - performance.coupling_work(omega, v, theta, z), **tol)
    assert e["stator_loss"] == pytest.approx(performance.vibration_power(omega, lam, z), **tol)
    np.testing.assert_allclose(e["lam"], lam, rtol=1e-14)


def test_resonance_falls_as_the_stator_heats(usr60):
    sim = _simulator(usr60)
    sim.set_drive(_drive(usr60))
    cold = sim.linear()[0].real
    sim.thermal.temperatures[0] = 333.15
    hot = sim.linear()[0].real
    assert np.all(hot < cold)


def test_unpowered_shaft_holds_below_the_friction_torque_and_slides_above(usr60):
    fric = usr60.constants["friction_torque"]
    sim = _simulator(usr60)
    sim.set_load(transient.Load(constant=0.95 * fric))
    sim.step(200)
    assert sim.snapshot().speed == 0.0
    sim.set_load(transient.Load(constant=1.2 * fric))
    sim.step(10)
    expected = -(1.2 - 1.0) * fric / sim.inertia * 10e-3  # J dΩ/dt = τ_friction - τ_load
    assert sim.snapshot().speed == pytest.approx(expected, rel=0.02)


def test_without_contact_the_wave_builds_up_and_decays_with_the_modal_time_constant(usr60):
    """With the contact force removed (a map of zeros) the envelope equation is linear: the wave settles at
    the harmonic balance Z* = (Λ - ω²)⁻¹ Θ̃ V (5.17) and, switched off, decays as exp(-t Im λ / 2ω)."""
    free = dataclasses.replace(usr60, fine=np.zeros_like(usr60.fine), coarse=np.zeros_like(usr60.coarse))
    sim = _simulator(free, dt=1e-3)
    sim.set_load(transient.Load(inertia=1e3))  # the shaft does not matter here
    drive = _drive(free)
    sim.set_drive(drive)
    lam, theta = sim.linear()[:2]
    omega = 2 * np.pi * drive.frequency
    tau = 2 * omega / lam.imag.max()  # [s]
    assert 1e-3 < tau.item() < 0.1  # milliseconds
    sim.step(int(round(20 * tau / sim.dt)))
    settled = np.linalg.solve(np.diag(lam) - omega**2 * np.eye(2), theta @ drive.phasors())
    np.testing.assert_allclose(sim.stator_modal, settled, rtol=1e-6)
    sim.set_drive(None)
    lam_off = sim.linear()[0]  # Λ at zero drive level
    amplitude = []
    for _ in range(20):
        sim.step(1)
        amplitude.append(np.abs(sim.stator_modal))
    expected = np.abs(settled)[None, :] * np.exp(-np.arange(1, 21)[:, None] * sim.dt * lam_off.imag / (2 * omega))
    np.testing.assert_allclose(amplitude, expected, rtol=1e-6)


def test_switched_off_under_contact_the_shaft_stops_within_milliseconds_without_reversing(usr60):
    """Off, the rotor's friction quenches the wave (Coulomb damping: a finite-time, not exponential, decay) and
    the shaft stops; it is then held."""
    sim = _simulator(usr60, dt=1e-4)
    sim.set_drive(_drive(usr60))
    sim.step(1000)
    running = sim.snapshot().speed
    assert running > 1.0
    sim.set_drive(None)
    speeds = []
    for _ in range(100):
        sim.step(1)
        speeds.append(sim.snapshot().speed)
    # no reversal: at most a rounding-level undershoot, far below one step's deceleration (~2 % of the speed)
    assert min(speeds) >= -1e-5 * running
    assert speeds[-1] == 0.0 and np.abs(sim.stator_modal).max() == 0.0  # stopped and quiet within 10 ms
    assert sim.snapshot().held


def test_switched_off_while_back_driven_the_rotor_holds_below_the_friction_torque(usr60):
    """A load below the friction torque that back-drives the running motor (the contact feeds its backward
    wave: the contact instability near stall) and then the drive switching off: without a drive the contact
    only takes energy from the waves, so the wave dies, the shaft stops and static friction holds it
    (thesis 1.1.1: "even higher holding torque is maintained when unpowered"). The model used to keep the
    backward wave growing beyond the map, the rotor accelerating to -41,000 rad/s and the stator at 32,000 degC."""
    fric = usr60.constants["friction_torque"]
    sim = _simulator(usr60)
    sim.set_drive(_drive(usr60, offset=1000.0))
    sim.step(2000)
    running = sim.snapshot().speed
    sim.set_load(transient.Load(constant=0.43 * fric))
    sim.step(30)  # back-driven: the backward wave takes over
    assert sim.snapshot().speed < 0.0
    sim.set_drive(None)
    speeds = []
    for _ in range(50):
        sim.step(10)
        speeds.append(sim.snapshot().speed)
    assert max(abs(v) for v in speeds) < 10.0 * abs(running)
    assert speeds[-1] == 0.0 and sim.snapshot().held
    assert np.abs(sim.stator_modal).max() == 0.0
    assert sim.snapshot().stator_temperature < sim.thermal.ambient + 1.0


def test_switched_off_under_load_the_shaft_is_held_without_creeping(usr60):
    """Running, then loaded below the friction torque and switched off at once: the wave decays, the shaft
    stops and static friction holds it exactly (it used to creep on the friction smoothed over 1 mrad/s of
    the decaying wave, never held)."""
    fric = usr60.constants["friction_torque"]
    sim = _simulator(usr60)
    sim.set_drive(_drive(usr60, offset=1000.0))
    sim.step(2000)
    assert 0.3 < 0.5 * fric
    sim.set_load(transient.Load(constant=0.3))  # one where the old smoothing left the shaft creeping
    sim.set_drive(None)
    for _ in range(20):  # publish periods, as the node steps
        sim.step(10)
    assert sim.snapshot().speed == 0.0 and sim.snapshot().held
    angle = sim.snapshot().position
    for _ in range(100):
        sim.step(10)
    assert sim.snapshot().position == angle


def test_the_default_step_follows_the_ode_through_a_start_up(usr60):
    """From rest at 150 V, 40.8 kHz with the bench's inertia: the 1 ms default step and a 0.1 ms step give
    the same run-up (speed within 2 % of the final speed at every 10 ms), where the step's error used to
    damp or excite the contact's dynamics at random."""
    runs = {}
    for dt in (1e-3, 1e-4):
        sim = _simulator(usr60, dt=dt)
        sim.set_load(transient.Load(inertia=1e-5))
        sim.set_drive(Drive.symmetric(150.0, 40800.0))
        speeds = []
        for _ in range(100):
            sim.step(int(round(0.01 / dt)))
            speeds.append(sim.snapshot().speed)
        runs[dt] = np.array(speeds)
    coarse, fine = runs[1e-3], runs[1e-4]
    assert fine[-1] > 10.0  # it ran up
    assert np.abs(coarse - fine).max() < 0.02 * fine[-1]


def test_switched_off_under_a_load_within_the_friction_torque_the_shaft_is_held_not_creeping(usr60):
    """A load below the friction capacity (gravity on a joint) when the drive goes off: the shaft stops and
    sticks; the smoothed sliding friction alone would balance the load at a creep speed and never stop."""
    fric = usr60.constants["friction_torque"]
    sim = _simulator(usr60)
    sim.set_load(transient.Load(constant=0.1 * fric))
    sim.set_drive(_drive(usr60))
    sim.step(300)
    assert sim.snapshot().speed > 1.0
    sim.set_drive(None)
    sim.step(50)
    held = sim.snapshot()
    sim.step(1000)
    assert held.held and held.speed == 0.0 and sim.snapshot().position == held.position


@pytest.fixture(scope="module")
def overrun_start():
    """The 0.115 rotor at 150 V, 40.63 kHz turning at -29 rad/s with a 1e-5 kg m^2 load inertia (the state of
    tests/test_physical_invariants.py's counterexamples), and its map."""
    m = opmap.load_or_build("usr60", "0.115")
    sim = _simulator(m)
    sim.set_drive(Drive(150.0, 150.0, 40625.2, -0.5 * np.pi))
    sim.set_load(transient.Load(inertia=1e-5))
    sim.step(2000)
    assert -31.0 < sim.snapshot().speed < -27.0
    return m, sim


def _fork(start):
    m, sim = start
    return m, copy.deepcopy(sim)


def test_a_decoupled_load_inertia_leaves_the_rotor_speed_and_books_its_energy_as_external(overrun_start):
    """Removing the load's inertia keeps the rotor's speed (the removed inertia takes its kinetic energy away,
    booked as external work), and a spring the motor then winds up to its stall torque may fling the rotor
    back past the no-load speed (the contact instability near stall: the backward wave takes over) with no
    more kinetic energy than the spring has released."""
    m, sim = _fork(overrun_start)
    speed, external = sim.snapshot().speed, sim.energy.external
    sim.set_load(transient.Load(stiffness=0.05, spring_zero=sim.state[transient.ANGLE]))
    assert sim.snapshot().speed == speed
    assert sim.energy.external - external == pytest.approx(-0.5 * 1e-5 * speed**2, rel=1e-12)
    angle, released, fastest = sim.state[transient.ANGLE], 0.0, 0.0
    for _ in range(600):
        sim.step(1)
        new = sim.state[transient.ANGLE]
        released += max(0.5 * 0.05 * (angle**2 - new**2) - 0.05 * sim.load.spring_zero * (angle - new), 0.0)
        angle = new
        v = sim.snapshot().speed
        fastest = max(fastest, v)
        assert 0.5 * sim.inertia * v * v <= 0.5 * sim.inertia * (1.25 * abs(speed)) ** 2 + released
    assert fastest > 2.0 * abs(speed)  # flung back by the spring


def test_an_overhauling_load_makes_the_terminals_return_no_more_than_the_load_gives(overrun_start):
    """A load beyond the friction torque overhauls the driven rotor past the crests: the friction pumps the
    wave, and the coupling returns energy to the terminals (negative input power), never more than the load
    has given the shaft meanwhile."""
    m, sim = _fork(overrun_start)
    assert 0.944 > m.constants["friction_torque"]
    sim.set_load(transient.Load(constant=0.944, stiffness=0.05, spring_zero=sim.state[transient.ANGLE]))
    returned = 0.0
    for _ in range(10):
        e0, a0 = dataclasses.replace(sim.energy), sim.state[transient.ANGLE]
        sim.step(1)
        spring = 0.5 * 0.05 * ((a0 - sim.load.spring_zero) ** 2 - (sim.state[transient.ANGLE] - sim.load.spring_zero) ** 2)
        given = -(sim.energy.load - e0.load) + spring
        electrical = sim.energy.electrical - e0.electrical
        returned = max(returned, -electrical)
        assert -electrical <= max(given, 0.0) + 1e-12
    assert returned > 0.0


def test_unpowered_the_rotor_rides_the_ring_down_of_a_pumped_wave_then_is_held(overrun_start):
    """An aiding load below the friction torque lets the rotor overrun the crests and pump the wave beyond the
    map; switched off, the wave rings down with the stator's modal time constant 2ω / Im λ (~11 ms), the rotor
    riding it, and once the wave is gone static friction holds the shaft at once."""
    m, sim = _fork(overrun_start)
    assert 0.503 < m.constants["friction_torque"]
    sim.set_load(transient.Load(constant=0.503))
    sim.step(30)
    assert np.abs(sim.stator_modal).max() > m.amplitude[-1]  # pumped beyond the map
    sim.set_drive(None)
    lam = sim.linear()[0]
    rate = 0.5 * lam.imag.mean() / (2.0 * np.pi * sim.frequency)  # 1/s
    z0 = np.linalg.norm(sim.stator_modal)
    sim.step(10)
    assert np.linalg.norm(sim.stator_modal) == pytest.approx(z0 * np.exp(-rate * 0.01), rel=0.05)
    assert sim.snapshot().speed < -50.0  # still riding it
    for _ in range(100):
        sim.step(1)
        if np.linalg.norm(sim.stator_modal) < transient.NO_WAVE * m.amplitude[-1]:
            break
    sim.step(1)
    assert sim.snapshot().speed == 0.0 and sim.snapshot().held


def test_a_weak_drive_far_off_resonance_lets_the_rotor_stop_and_the_energy_balance_close(usr60):
    """Running, then 2 V on one phase at the band's lower edge: the wave falls below the map, where the rotor
    meets friction alone. It stops, and the energy balance closes: the explicit step of the map's torque
    blended into friction (steep in Ω) used to make the speed jump across zero every step at the deepest split,
    dissipating ~0.14 W the wave never gave."""
    sim = _simulator(usr60)
    sim.set_drive(Drive.symmetric(150.0, 41300.0))
    sim.step(1000)
    assert sim.snapshot().speed > 1.0
    e0, s0 = copy.copy(sim.energy), sim.stored_energy()
    sim.set_drive(Drive(0.0, 2.0, 38500.0, 0.0))
    sim.step(1000)
    e, s = sim.energy, sim.stored_energy()
    assert sim.snapshot().speed == 0.0
    residual = (e.electrical - e0.electrical) - (e.load - e0.load) - (e.dissipated - e0.dissipated) - (
        s.mechanical - s0.mechanical) + (e.external - e0.external)
    assert abs(residual) <= 1e-4  # [J]: the wave and the rotor held ~0.8 mJ; the old run was 0.14 J off
