"""Property-based fuzz of every input, in process: the model's and the driver's runtimes (what the nodes run
between their messages) and the scenario parser, fed nasty values (tests/fuzz_values.py).

Each example is a fresh plant (twm_tools.engine.Plant: the motor and the driver ticking in lockstep) and a
random sequence of inputs between ticks. Nothing may raise but the declared refusal (Refused, a ValueError,
from SetLoad; RunError from a refused parameter set; ScenarioError from the parser); a refused input keeps
the last good state; the counts are exact (taken + refused + repeated = sent, per input); no output field is NaN or
infinite but those the message files declare NaN-able. The example counts are bounded (the file: well under 90 s).
"""

import math

import yaml
from fuzz_values import nan_able, nasty, non_finite, wire_float
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from twm_driver_emu.driver import Command, Feedback
from twm_driver_emu.driver.settings import SETTINGS
from twm_driver_emu.interface import NODE_PARAMETERS as DRIVER_PARAMETERS
from twm_model.interface import PARAMETERS as MODEL_PARAMETERS
from twm_model.interface import SET_LOAD
from twm_tools import scenario
from twm_tools.engine import Plant
from twm_tools.scenario_runner import RunError

FUZZ = settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True)
NAN_ABLE = {topic: nan_able(kind) for topic, kind in (
    ("/twm/motor_state", "twm_msgs/msg/MotorState"), ("/twm/electrical_feedback", "twm_msgs/msg/ElectricalFeedback"),
    ("/twm/driver_status", "twm_msgs/msg/DriverStatus"), ("/twm/drive_command", "twm_msgs/msg/DriveCommand"))}
GOOD_COMMAND = {"enable": True, "direction": 1, "speed_setpoint": 10.0, "tracking_mode": 0, "speed_mode": 0,
                "fixed_frequency": 0.0}

number = st.floats(0.0, 200.0)
model_inputs = st.one_of(
    st.tuples(st.just("drive_command"), st.fixed_dictionaries({
        "enable": st.booleans(), "amplitude_a": wire_float(number), "amplitude_b": wire_float(number),
        "frequency": wire_float(st.floats(39e3, 45e3)), "phase_b": wire_float(st.floats(-3.0, 3.0))})),
    st.tuples(st.just("load_torque"), nasty(st.floats(-0.3, 0.3))),
    st.tuples(st.just("set_load"), st.dictionaries(st.sampled_from([f.name for f in SET_LOAD] + ["inertial"]),
                                                   nasty(st.floats(0.0, 0.2)), max_size=3)),
    st.tuples(st.just("parameters"), st.dictionaries(st.sampled_from([f.name for f in MODEL_PARAMETERS]
                                                                     + ["ambiant_temperature"]),
                                                     nasty(st.floats(10.0, 40.0)), min_size=1, max_size=2)),
)
driver_inputs = st.one_of(
    st.tuples(st.just("driver_command"), st.fixed_dictionaries({
        "t": nasty(st.floats(0.0, 0.5)), "enable": nasty(st.booleans()), "direction": nasty(st.sampled_from([-1, 0, 1])),
        "speed_setpoint": nasty(st.floats(0.0, 30.0)), "tracking_mode": nasty(st.sampled_from([0, 1, 2])),
        "speed_mode": nasty(st.sampled_from([0, 1, 2, 3])), "fixed_frequency": nasty(st.floats(40e3, 44e3))})),
    st.tuples(st.just("inject_fault"), st.tuples(nasty(st.sampled_from(range(5))), nasty(st.booleans()),
                                                 nasty(st.floats(0.0, 1.0)))),
    st.tuples(st.just("electrical_feedback"), st.fixed_dictionaries(
        {"sensor_available": st.booleans(), "sensor_amplitude": nasty(number), "sensor_phase": nasty(number),
         "current_amplitude_a": nasty(number), "current_phase_a": nasty(number),
         "current_amplitude_b": nasty(number), "current_phase_b": nasty(number), "input_power": nasty(number)})),
    st.tuples(st.just("temperature"), nasty(st.floats(0.0, 80.0))),
    st.tuples(st.just("joint_states"), nasty(st.floats(-10.0, 10.0))),
    st.tuples(st.just("parameters"), st.dictionaries(
        st.sampled_from([f.name for f in DRIVER_PARAMETERS] + [f.name for f in SETTINGS] + ["encodr"]),
        nasty(st.floats(0.0, 2.0)), min_size=1, max_size=2)),
)


class Fuzzed:
    """A fresh plant, its inputs sent one by one with their counts, ticked with a good DriverCommand."""

    def __init__(self):
        self.plant = Plant({}, {"encoder": True})
        self.sent = {"model": dict.fromkeys(self.plant.motor.inputs.taken, 0),
                     "driver": dict.fromkeys(self.plant.driver.inputs.taken, 0)}
        self.t_ns = 0
        self.outputs = 0

    def tick(self):
        plant, driver = self.plant, self.plant.driver
        encoder = driver.driver.encoder_enabled
        tick = plant.begin(self.t_ns)
        plant.upstream(tick, GOOD_COMMAND)
        plant.finish(tick)
        for name in ("electrical_feedback", "temperature", "driver_command"):
            self.sent["driver"][name] += 1
        self.sent["driver"]["joint_states"] += encoder
        self.sent["model"]["drive_command"] += len(tick.updates)
        for topic, values in tick.messages:
            if topic in NAN_ABLE:
                self.outputs += 1
                assert not non_finite(values, NAN_ABLE[topic] | {"header"}), (topic, self.t_ns)
        self.t_ns += plant.period_ns

    def check_counts(self):
        for who, runtime in (("model", self.plant.motor), ("driver", self.plant.driver)):
            for name, n in self.sent[who].items():
                inputs = runtime.inputs  # a message sent again at its stamp unchanged is a repeat
                assert inputs.taken[name] + inputs.refused[name] + inputs.repeats[name] == n, (who, name)
                assert runtime.inputs.lost[name] == 0

    def model(self, kind, value):
        motor = self.plant.motor
        before = (list(motor.pending), motor.sim.drive, motor.sim.load, motor.command_timeout)
        refused_before = motor.inputs.refused[kind]
        self.sent["model"][kind] += 1
        if kind == "drive_command":
            v = value  # as the message carries them: a bool and float64s
            text = motor.command(self.t_ns, self.t_ns, v["enable"], v["amplitude_a"], v["amplitude_b"],
                                 v["frequency"], v["phase_b"])
            assert (text is not None) == (motor.inputs.refused[kind] > refused_before)
        elif kind == "load_torque":
            motor.load_torque(value)
        elif kind == "set_load":
            try:
                self.plant.set_load(**value)
            except RunError:
                pass
        else:
            try:
                self.plant.set_model_parameters(value)
            except RunError:
                pass
        if motor.inputs.refused[kind] > refused_before:
            assert (list(motor.pending), motor.sim.drive, motor.sim.load, motor.command_timeout) == before, kind

    def driver(self, kind, value):
        runtime = self.plant.driver
        core = runtime.driver
        before = (core.cmd, runtime.latest_feedback_t, self.plant.config, vars(core.faults).copy())
        refused_before = runtime.inputs.refused[kind]
        t = self.t_ns * 1e-9
        if kind == "joint_states" and not core.encoder_enabled:
            return
        self.sent["driver"][kind] += 1
        if kind == "driver_command":
            c = value
            if not isinstance(c["t"], float | int) or isinstance(c["t"], bool) or not math.isfinite(c["t"]):
                c = c | {"t": t}  # the node's stamp is two integers: always a finite time
            runtime.command(Command(**c), now=t)
        elif kind == "inject_fault":
            ok, message = runtime.inject(*value)
            assert ok or message
        elif kind == "electrical_feedback":
            runtime.feedback(Feedback(t=t, **value))
        elif kind == "temperature":
            runtime.temperature(t, value)
        elif kind == "joint_states":
            runtime.encoder(t, value)
        else:
            try:
                self.plant.set_driver_parameters(value)
            except RunError:
                pass
        if runtime.inputs.refused[kind] > refused_before:
            after = (core.cmd, runtime.latest_feedback_t, self.plant.config, vars(core.faults).copy())
            assert after[:3] == before[:3], kind
            assert {k: v for k, v in after[3].items() if k != "rng"} == {k: v for k, v in before[3].items()
                                                                          if k != "rng"}, kind


def _run(inputs, send):
    f = Fuzzed()
    f.tick()
    for (kind, value), ticks in inputs:
        send(f, kind, value)
        f.check_counts()
        for _ in range(ticks):
            f.tick()
    f.check_counts()
    return f


@FUZZ
@given(st.lists(st.tuples(model_inputs, st.integers(0, 3)), max_size=25))
def test_model_inputs_are_taken_or_refused_and_counted_with_finite_outputs(inputs):
    _run(inputs, Fuzzed.model)


@FUZZ
@given(st.lists(st.tuples(driver_inputs, st.integers(0, 3)), max_size=25))
def test_driver_inputs_are_taken_or_refused_and_counted_with_finite_outputs(inputs):
    _run(inputs, Fuzzed.driver)


_LEAF = st.one_of(nasty(st.floats(0.0, 10.0)), st.text(max_size=8), st.sampled_from(["usr60", "example", "1.0e+12"]))
_KEYS = st.sampled_from(["schema", "name", "duration", "model", "driver", "steps", "at", "speed", "enable", "load",
                         "preset", "ambient_temperature", "constant_torque", "inject", "fault", "magnitude",
                         "model_params", "driver_params", "direction", "tracking", "speed_mode", "every"])
_DOCUMENT = st.recursive(_LEAF, lambda inner: st.one_of(st.lists(inner, max_size=4),
                                                        st.dictionaries(_KEYS, inner, max_size=5)), max_leaves=20)


@settings(max_examples=300, deadline=None, derandomize=True)
@given(_DOCUMENT, st.booleans())
def test_scenario_parser_refuses_any_bad_document_with_a_scenario_error(document, with_schema):
    if with_schema and isinstance(document, dict):
        document = {"schema": "twm-scenario/1", "name": "fuzz", **document}
    try:
        scenario.parse(document, "fuzz.yaml")
    except scenario.ScenarioError as exc:
        assert str(exc).startswith("fuzz.yaml")


@settings(max_examples=200, deadline=None, derandomize=True)
@given(st.binary(max_size=200) | st.text(max_size=200))
def test_scenario_text_is_a_scenario_or_one_scenario_error(text):
    try:
        document = yaml.safe_load(text)
    except yaml.YAMLError:
        return
    try:
        scenario.parse(document, "fuzz.yaml")
    except scenario.ScenarioError:
        pass
