"""Physical invariants of the motor and its driver in time, property-tested (hypothesis) on the in-process engine.

Random sequences of DriverCommands (enable, direction, speed, tracking mode), loads (constant torque up to
beyond the friction torque, viscous, spring, inertia), drive-electronics faults and ambient changes drive
the motor and its driver (twm_tools.engine, the nodes' own logic), each from one of a few running or resting
states; the motor alone takes random terminal voltages (amplitudes, frequency, phase of B, on and off). At every
10 ms step:

* the speed is bounded by the motor's physics: its kinetic energy at most that of the no-load speed at the
  largest drive (×1.25) plus the work the load has done on the shaft, its spring's release counted: a spring
  the motor winds up slowly holds the motor's work and may give it back at any speed (a spring at the
  contact's stall torque of ~0.5 N m holds ~2.5 J, a thousand times the rotor's no-load kinetic energy);
* unpowered, with no wave left on the stator and a load below the friction torque μ F_p r̄, the shaft
  decelerates by Coulomb's friction, at least (μ F_p r̄ - |τ_load|) / J, and once stopped it is held (speed
  exactly 0). Not "held after 50 ms": the stator rings down with its modal time constant 2ω / Im λ (~11 ms),
  and a wave a back-driven or overrunning rotor has pumped beyond the drive (the contact instability) takes
  several of them to die, the rotor riding it meanwhile;
* temperatures stay between the coldest boundary (ambient, cooling air) - 1 K and the driver's shutdown + 10 K,
  raised by the load's work on the shaft over the smallest thermal capacity: a constant load beyond the
  friction torque overhauls even an unpowered motor without bound (Coulomb's friction cannot balance it), and
  the friction turns its work into heat;
* the input power the terminals draw (its mean over the step, as a power meter shows) is >= 0 under the
  driver (its output is slew-limited; arbitrary terminal voltages can return the wave's energy), unless the
  load does work on the shaft: a load beyond the friction torque that overhauls the rotor past the wave's
  crests makes the friction pump the wave, and the piezoelectric coupling returns that to the terminals
  (a generator); then the terminals return at most what the load gave in that step;
* the contact never gives energy (its dissipation over each step >= 0), and over each sequence (<= 1 s) the
  energy balance closes within 1 %: electrical in = work on the load + heat + Δ(rotor kinetic + load spring +
  stator wave), and heat = heat given off + Δ(thermal capacities) (:class:`~transient.StoredEnergy`).

The counts (sequences, steps) are printed; ``--hypothesis-show-statistics`` shows hypothesis's own.
"""

import copy
import math
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from twm_driver_emu.driver import load_config
from twm_model.physics.drive import Drive
from twm_model.physics.realtime.transient import ANGLE, NO_WAVE, Load
from twm_msgs.msg import DriverCommand
from twm_msgs.srv import InjectFault
from twm_tools.engine import Session

pytestmark = [pytest.mark.timeout(1800)]

ROTOR = "0.115"
DT = 0.01  # s: the engine's step (the model's publish period)
SEQUENCE_S = 0.8  # s of each driven sequence
BENCH_INERTIA = 1e-5  # kg m^2 (scripts/calibrate_driver.py)
CFG = load_config("usr60", ROTOR)
T_MAX = CFG.protection.temperature_limit_c + 10.0  # degC
#: Random sequences per property: 60 in make test (~1 min each); TWM_INVARIANT_EXAMPLES=2000 for a thorough run.
EXAMPLES = int(os.environ.get("TWM_INVARIANT_EXAMPLES", "60"))
SLOW = [HealthCheck.function_scoped_fixture, HealthCheck.too_slow]  # one engine step is ~1 ms
COUNTS = {"sequences": 0, "steps": 0}


# -- the states the sequences start from -----------------------------------------------------------------------


def _session(rotor=ROTOR, inertia=0.0, ambient=22.0, speed=None, direction=1, load=0.0, seconds=3.0):
    g = Session({"rotor": rotor, "ambient_temperature": ambient, "load_inertia": inertia}, {"rotor": rotor})
    if speed is not None:
        g.set_command(enable=True, direction=direction, speed_setpoint=speed,
                      tracking_mode=DriverCommand.TRACK_AMPLITUDE_HOLD, speed_mode=DriverCommand.SPEED_OPEN_LOOP)
    g.run(seconds, actions=[(1.0, lambda g: g.set_load(constant_torque=load))] if load else ())
    g.samples.clear()
    g.diagnostics.clear()
    return g


@pytest.fixture(scope="module")
def starts():
    """Running and resting states: tracking either way at low and high speed, under load, idle, at rest, and
    the bare nom rotor at 20 rad/s."""
    idle = _session(speed=10.0)
    idle.set_command(speed_setpoint=0.0)
    idle.run(idle.next_ns * 1e-9 + 1.0)
    idle.samples.clear()
    return [_session(), _session(speed=6.0), _session(speed=25.0, direction=-1, inertia=BENCH_INERTIA),
            _session(speed=15.0, load=0.2), _session(speed=30.0, ambient=40.0), idle,
            _session(rotor="nom", speed=20.0)]


@pytest.fixture(scope="module")
def no_load_speed_max():
    """The no-load speed at the largest drive [rad/s]: the stage's voltage limit at the lowest frequency the
    driver allows (its floor on the hottest motor these tests reach), for either rotor, the larger."""
    fastest = 0.0
    for rotor in (ROTOR, "nom"):
        g = Session({"rotor": rotor, "ambient_temperature": 45.0, "load_inertia": BENCH_INERTIA}, {"rotor": rotor})
        sim, cfg = g.plant.motor.sim, load_config("usr60", rotor)
        scale = 1.0 + cfg.frequency.temp_coeff_per_k * (45.0 - cfg.frequency.reference_temperature_c)
        sim.set_drive(Drive.symmetric(cfg.output.voltage_limit_peak, cfg.lowest_stable_hz * scale))
        sim.step(3000)
        fastest = max(fastest, abs(sim.snapshot().speed))
    return fastest


def fork(obj, sim):
    """A deep copy of ``obj`` (a Session or a MotorSimulator) sharing ``sim``'s read-only tables (the map)."""
    shared = [sim.map, *sim._maps, *sim._tables, sim._g_v, sim._g_ts, sim._lam_r_mean, sim._cache, *sim._cache,
              sim.thermal.params]
    return copy.deepcopy(obj, {id(x): x for x in shared})


# -- the checks ------------------------------------------------------------------------------------------------


class Watch:
    """The invariants, checked after every step of a sequence on ``sim`` (a MotorSimulator).

    ``lag``: how many steps ``sim`` is ahead of the states checked (1 on the engine, whose motor has integrated
    the step after the tick it published when the tick's messages are read; 0 for the motor alone).
    """

    def __init__(self, sim, speed_max, powered_only=False, lag=0):
        self.sim, self.speed_max = sim, speed_max
        self.fric = sim.map.constants["friction_torque"]
        self.no_wave = NO_WAVE * sim.map.amplitude[-1]  # [m kg^½]: below it the rotor meets plain friction
        self.e0, self.s0 = copy.copy(sim.energy), sim.stored_energy()
        self.contact = sim.energy.contact
        self.t_low = sim.thermal.ambient - 273.15
        p = sim.thermal.params
        self.capacity = min(p.c_stator, p.c_rotor, p.c_housing)  # [J/K]
        self.powered_only = powered_only
        self.load, self.angle = sim.energy.load, sim.state[ANGLE]
        self.released = 0.0  # [J]: the energy the load's spring has given to the shaft
        self.works = [0.0] * (lag + 1)  # [J]: the load's work on the shaft in the last steps of sim
        self.last = None  # (speed [rad/s], |τ_load| [N m], unpowered and no wave) of the last state checked
        self.crest_factor = sim.map.constants["crest_factor"]
        self.crest = 0.0  # [rad/s]: the largest crest speed of the wave so far (2π f crest factor |Z|)

    def boundary(self):
        net = self.sim.thermal
        self.t_low = min(self.t_low, net.ambient - 273.15, *([net.air_temperature - 273.15] if net.forced_air else []))

    def _load_work(self):
        """The load's work on the shaft [J] over sim's last step: its constant, viscous and external parts (the
        ledger) and its spring, whose energy changes with the shaft's angle (a spring set at the step's start
        is relaxed there)."""
        sim, e = self.sim, self.sim.energy
        ld, angle = sim.load, sim.state[ANGLE]
        spring = 0.5 * ld.stiffness * ((self.angle - ld.spring_zero) ** 2 - (angle - ld.spring_zero) ** 2)
        work = -(e.load - self.load) + spring
        self.released += max(spring, 0.0)
        self.load, self.angle = e.load, angle
        self.works = [*self.works[1:], work]
        return work

    def step(self, state, input_power, enabled, modal, kelvin=False):
        """``state``: a MotorState (temperatures in degC) or, with ``kelvin``, a simulator snapshot (in K);
        ``modal``: its stator envelope |Z| [m kg^½]."""
        sim, e = self.sim, self.sim.energy
        self.boundary()
        speed = state.speed
        assert math.isfinite(speed) and math.isfinite(input_power)
        self._load_work()
        load_work = max(-(e.load - self.e0.load), 0.0) + self.released
        t_max = T_MAX + load_work / self.capacity
        for name in ("stator_temperature", "rotor_temperature", "housing_temperature"):
            value = getattr(state, name) - (273.15 if kelvin else 0.0)  # degC
            assert self.t_low - 1.0 <= value <= t_max, (name, value, self.t_low, t_max)
        if self.powered_only:  # what the terminals return, the load has given in that step
            assert input_power * DT >= -max(self.works[0], 0.0) - 1e-6 * DT, (input_power, self.works[0])
        # the contact never gives energy
        assert e.contact - self.contact >= -1e-6 * max(1.0, abs(e.contact)), e.contact - self.contact
        self.contact = e.contact
        # the speed: the drive alone reaches the no-load speed at the largest drive, or, where the contact is
        # unstable and the wave swings above its steady amplitude, at most the crest speed of the largest wave
        # (the contact cannot drive the rotor past the crests); a load may push further
        self.crest = max(self.crest, 2.0 * math.pi * state.drive_frequency * self.crest_factor * modal)
        kinetic_max = 0.5 * sim.inertia * max(1.25 * self.speed_max, self.crest) ** 2 + load_work
        assert 0.5 * sim.inertia * speed * speed <= kinetic_max, (speed, load_work)
        # unpowered with no wave, below the friction torque: Coulomb's deceleration, then held
        torque = abs(state.load_torque)
        still = not enabled and modal < self.no_wave
        if still and self.last is not None and self.last[2] and max(torque, self.last[1]) < 0.95 * self.fric:
            slowest = max(abs(self.last[0]) - (self.fric - max(torque, self.last[1])) * DT / sim.inertia, 0.0)
            assert abs(speed) <= slowest * (1.0 + 1e-9), (speed, self.last, state.load_torque)
        self.last = (speed, torque, still)
        COUNTS["steps"] += 1

    def balance(self):
        """The energy balance over the sequence: mechanical and thermal, within 1 % of the throughput."""
        sim, e0, s0 = self.sim, self.e0, self.s0
        e, s = sim.energy, sim.stored_energy()
        d = {k: getattr(e, k) - getattr(e0, k) for k in ("electrical", "load", "dissipated", "environment", "external")}
        scale = max(d["electrical"], abs(d["load"]), d["dissipated"], 0.05)  # J; a resting motor moves none
        mechanical = d["electrical"] - d["load"] - d["dissipated"] - (s.mechanical - s0.mechanical) + d["external"]
        thermal = d["dissipated"] - d["environment"] - (s.thermal - s0.thermal)
        assert abs(mechanical) <= 0.01 * scale, (mechanical, d)
        assert abs(thermal) <= 0.01 * scale, (thermal, d)
        COUNTS["sequences"] += 1


# -- the motor and its driver -----------------------------------------------------------------------------------

FAULTS = (InjectFault.Request.SUPPLY_SAG, InjectFault.Request.AMPLIFIER_FAULT, InjectFault.Request.SENSOR_NOISY,
          InjectFault.Request.PHASE_LOST)
commands = st.fixed_dictionaries({
    "enable": st.booleans(), "direction": st.sampled_from([1, -1]), "speed_setpoint": st.floats(0.0, 35.0),
    "tracking_mode": st.sampled_from([DriverCommand.TRACK_AMPLITUDE_HOLD, DriverCommand.TRACK_PHASE_LOCK,
                                      DriverCommand.TRACK_FIXED_FREQUENCY]),
    "fixed_frequency": st.floats(40500.0, 44000.0)})
loads = st.fixed_dictionaries({
    "constant_torque": st.floats(-0.3, 1.0), "viscous": st.sampled_from([0.0, 0.002]),
    "stiffness": st.sampled_from([0.0, 0.05]), "inertia": st.sampled_from([0.0, BENCH_INERTIA])})
events = st.one_of(
    st.tuples(st.just("command"), commands), st.tuples(st.just("load"), loads),
    st.tuples(st.just("fault"), st.tuples(st.sampled_from(FAULTS), st.booleans(), st.floats(0.1, 0.6))),
    st.tuples(st.just("ambient"), st.tuples(st.floats(5.0, 45.0), st.sampled_from(["natural", "forced_air"]))))


def _apply(g, kind, args):
    if kind == "command":
        g.set_command(**args)
    elif kind == "load":
        g.set_load(spring_zero=g.plant.motor.sim.state[5], **args)  # a spring relaxed where the shaft is
    elif kind == "fault":
        fault, active, magnitude = args
        # each fault's magnitude as declared (twm_driver_emu.interface.FAULT_MAGNITUDE)
        magnitude = {InjectFault.Request.PHASE_LOST: float(magnitude > 0.35),  # phase A or B
                     InjectFault.Request.SENSOR_NOISY: 5.0 * magnitude,  # [V]
                     InjectFault.Request.SUPPLY_SAG: magnitude}.get(fault, 0.0)
        g.inject_fault(fault, active, magnitude)
    else:
        g.set_model_parameters(ambient_temperature=args[0], cooling=args[1])


@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=SLOW)
@given(start=st.integers(0, 6), plan=st.lists(st.tuples(st.floats(0.0, 0.6), events), min_size=1, max_size=4))
def test_the_driven_motor_keeps_its_physical_invariants(starts, no_load_speed_max, start, plan):
    g = fork(starts[start], starts[start].plant.motor.sim)
    t0 = g.next_ns * 1e-9
    watch = Watch(g.plant.motor.sim, no_load_speed_max, powered_only=True, lag=1)
    actions = [(t0 + t, lambda g, k=kind, a=args: _apply(g, k, a)) for t, (kind, args) in plan]
    for k in range(int(round(SEQUENCE_S / DT))):
        g.run(t0 + k * DT, actions=[a for a in actions if t0 + (k - 1) * DT < a[0] <= t0 + k * DT])
        s = g.samples[max(g.samples)]
        watch.step(s.state, s.feedback.input_power, s.drive.enable, float(np.linalg.norm(s.state.stator_modal)))
    watch.balance()


# -- the motor alone, under arbitrary terminal voltages ---------------------------------------------------------

drives = st.one_of(st.none(), st.builds(
    Drive, st.floats(0.0, 200.0), st.floats(0.0, 200.0), st.floats(*CFG.frequency.band_hz),
    st.floats(-math.pi, math.pi)))
motor_events = st.one_of(st.tuples(st.just("drive"), drives), st.tuples(st.just("load"), loads),
                         st.tuples(st.just("ambient"), st.floats(5.0, 45.0)))


@pytest.fixture(scope="module")
def motor(starts):
    return starts[1].plant.motor.sim  # running at 6 rad/s


@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=SLOW)
@given(plan=st.lists(st.tuples(st.integers(0, 99), motor_events), min_size=1, max_size=6))
def test_the_motor_alone_keeps_its_physical_invariants(motor, no_load_speed_max, plan):
    sim = fork(motor, motor)
    watch = Watch(sim, no_load_speed_max)
    for k in range(100):  # 1 s
        for at, (kind, value) in plan:
            if at == k:
                if kind == "drive":
                    sim.set_drive(value)
                elif kind == "load":
                    sim.set_load(Load(spring_zero=sim.state[5], **{"constant" if n == "constant_torque" else n: v
                                                                   for n, v in value.items()}))
                else:
                    sim.set_thermal_boundary(ambient=value + 273.15)
        sim.step(10)
        snapshot = sim.snapshot()
        watch.step(snapshot, snapshot.input_power, sim.drive is not None, float(np.linalg.norm(snapshot.stator_modal)),
                   kelvin=True)
    watch.balance()


def test_counts(record_property):
    """Runs last in this module: the sequences and steps the properties were checked on."""
    print(f"  physical invariants: {COUNTS['sequences']} sequences, {COUNTS['steps']} steps checked")
    record_property("invariant_sequences", COUNTS["sequences"])
    record_property("invariant_steps", COUNTS["steps"])
    assert COUNTS["sequences"] > 0 and np.isfinite(COUNTS["steps"])
