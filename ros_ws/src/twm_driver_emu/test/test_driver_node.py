"""The driver node on a real ROS graph (FastDDS, one process) against a stepping stand-in of the model.

The stand-in publishes /clock, electrical_feedback, joint_states and temperature stamped t from the
unit-test double (driver_plant_double.py, not the product's model), then waits for the DriveCommand stamped
t, as the model node does in stepping mode; the test is the upstream and publishes DriverCommand stamped t.
The tests with the real model node are in tests/test_driver_with_model.py.
"""

import math
import time

import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from driver_plant_double import PlantDouble
from rcl_interfaces.srv import SetParameters
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState, Temperature

from twm_driver_emu.driver import Applied, Fault, Injection, SpeedMode, State, TrackingMode
from twm_driver_emu.node import DriverNode
from twm_msgs.msg import DriveCommand, DriverCommand, DriverStatus, ElectricalFeedback
from twm_msgs.srv import InjectFault

pytestmark = pytest.mark.ros
TIMEOUT = 20.0
DT = 0.01


def to_stamp(t):
    sec = int(math.floor(t + 1e-12))
    return sec, int(round((t - sec) * 1e9))


class Harness:
    """A driver node plus a test node that plays the stepping model and the upstream."""

    def __init__(self, overrides=(), sim_time=True):
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        params = [Parameter("use_sim_time", value=sim_time), *overrides]
        self.driver = DriverNode(context=self.context, namespace="/twm", parameter_overrides=params)
        self.node = rclpy.create_node("driver_test", context=self.context, namespace="/twm")
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.driver)
        self.executor.add_node(self.node)
        n = self.node
        self.pub_clock = n.create_publisher(Clock, "/clock", 10)
        self.pub_fb = n.create_publisher(ElectricalFeedback, "electrical_feedback", 10)
        self.pub_js = n.create_publisher(JointState, "joint_states", 10)
        self.pub_temp = n.create_publisher(Temperature, "temperature", 10)
        self.pub_cmd = n.create_publisher(DriverCommand, "driver_command", 10)
        self.drive, self.status, self.diag = [], [], []
        n.create_subscription(DriveCommand, "drive_command", self.drive.append, 100)
        n.create_subscription(DriverStatus, "driver_status", self.status.append, 100)
        n.create_subscription(DiagnosticArray, "/diagnostics", self.diag.append, 100)
        self.inject = n.create_client(InjectFault, "inject_fault")
        self.set_params = n.create_client(SetParameters, "twm_driver/set_parameters")
        self.plant = PlantDouble(k_hz=800.0)
        self.applied = Applied(False, 0.0, 0.0, 44000.0, math.pi / 2)
        self.t = 0.0
        self.spin_until(lambda: self.pub_fb.get_subscription_count() > 0 and self.pub_cmd.get_subscription_count() > 0
                        and (self.pub_clock.get_subscription_count() > 0 or not sim_time)
                        and self.inject.service_is_ready()
                        and self.node.count_publishers("drive_command") > 0, "discovery")

    def close(self):
        self.executor.shutdown()
        self.driver.destroy_node()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)

    def spin_until(self, predicate, what, timeout=TIMEOUT):
        deadline = time.monotonic() + timeout
        while not predicate():
            if time.monotonic() > deadline:
                pytest.fail(f"timed out waiting for {what}")
            self.executor.spin_once(timeout_sec=0.01)

    def call(self, client, request):
        future = client.call_async(request)
        self.spin_until(future.done, "a service response")
        return future.result()

    def publish_command(self, t, **kw):
        msg = DriverCommand(enable=True, direction=1, speed_setpoint=20.0, **kw)
        msg.header.stamp.sec, msg.header.stamp.nanosec = to_stamp(t)
        self.pub_cmd.publish(msg)

    def step(self, command=None, publish_command=True, **kw):
        """One model step: outputs stamped t, upstream command stamped t, wait for the DriveCommand stamped t."""
        fb = self.plant.step(self.applied, DT)
        self.t = fb.t
        sec, nsec = to_stamp(self.t)
        clock = Clock()
        clock.clock.sec, clock.clock.nanosec = sec, nsec
        self.pub_clock.publish(clock)
        msg = ElectricalFeedback(sensor_available=True, sensor_amplitude=fb.sensor_amplitude,
                                 sensor_phase=fb.sensor_phase, current_amplitude_a=fb.current_amplitude_a,
                                 current_phase_a=fb.current_phase_a, current_amplitude_b=fb.current_amplitude_b,
                                 current_phase_b=fb.current_phase_b, input_power=fb.input_power)
        js = JointState(name=["twm_shaft"], position=[self.plant.position], velocity=[self.plant.speed], effort=[0.0])
        temp = Temperature(temperature=self.plant.temperature)
        for m in (msg, js, temp):
            m.header.stamp.sec, m.header.stamp.nanosec = sec, nsec
        self.pub_fb.publish(msg)
        self.pub_js.publish(js)
        self.pub_temp.publish(temp)
        n = len(self.drive)
        if publish_command:
            self.publish_command(self.t, **(command or {}), **kw)
        self.spin_until(lambda: len(self.drive) > n, f"the DriveCommand of t={self.t:.2f}")
        d = self.drive[-1]
        assert (d.header.stamp.sec, d.header.stamp.nanosec) == (sec, nsec)
        self.applied = Applied(d.enable, d.amplitude_a, d.amplitude_b, d.frequency, d.phase_b)
        self.spin_until(lambda: self.status and self.status[-1].header.stamp == d.header.stamp, "its status")
        return d, self.status[-1]

    def run(self, seconds, **kw):
        for _ in range(int(round(seconds / DT))):
            d, s = self.step(**kw)
        return d, s


@pytest.fixture
def harness():
    h = Harness()
    yield h
    h.close()


def test_message_constants_match_the_pure_core():
    for s in State:
        assert getattr(DriverStatus, f"STATE_{s.name}") == s.value
    for f in Fault:
        if f.name != "NONE":
            assert getattr(DriverStatus, f"FAULT_{f.name}") == f.value
    for m in TrackingMode:
        assert getattr(DriverCommand, f"TRACK_{m.name}") == m.value
    assert DriverCommand.SPEED_OPEN_LOOP == SpeedMode.OPEN_LOOP
    for m in SpeedMode:
        if m is not SpeedMode.OPEN_LOOP:
            assert getattr(DriverCommand, f"SPEED_{m.name}") == m.value
    for i in Injection:
        assert getattr(InjectFault.Request, i.name) == i.value


def test_lockstep_start_up_and_tracking_over_the_graph(harness):
    d, s = harness.run(5.0)
    assert s.state == DriverStatus.STATE_TRACKING and s.state_name == "tracking"
    assert d.enable and d.amplitude_a == pytest.approx(150.0) and d.phase_b == pytest.approx(math.pi / 2)
    assert harness.plant.amplitude == pytest.approx(s.sensor_amplitude_target, rel=0.02)
    assert s.motor_temperature == pytest.approx(harness.plant.temperature, abs=0.01)
    assert math.isnan(s.speed_measured)  # encoder off by default
    assert harness.diag and harness.diag[-1].status[0].name == "twm_driver: driver"
    assert harness.diag[-1].status[0].level == b"\x00"
    values = {kv.key: kv.value for kv in harness.diag[-1].status[0].values}
    assert values["state"] == "tracking" and "resonance_source" in values


def test_the_update_waits_for_the_upstream_command(harness):
    harness.run(0.05)
    n = len(harness.drive)
    # publish the model outputs of the next step but not the command: no DriveCommand may come
    fb = ElectricalFeedback(sensor_available=True, sensor_amplitude=1.0, sensor_phase=0.0)
    fb.header.stamp.sec, fb.header.stamp.nanosec = to_stamp(harness.t + DT)
    harness.pub_fb.publish(fb)
    deadline = time.monotonic() + 0.3
    while time.monotonic() < deadline:
        harness.executor.spin_once(timeout_sec=0.01)
    assert len(harness.drive) == n
    assert harness.driver.runtime.gate.waiting_for() == ["driver_command", "temperature"]  # encoder off: not waited for
    temp = Temperature(temperature=22.0)
    temp.header.stamp = fb.header.stamp
    harness.pub_temp.publish(temp)
    harness.spin_until(lambda: harness.driver.runtime.gate.waiting_for() == ["driver_command"], "the temperature")
    assert len(harness.drive) == n
    harness.publish_command(harness.t + DT)
    harness.spin_until(lambda: len(harness.drive) > n, "the DriveCommand after the command")


def test_inject_fault_service_and_diagnostics(harness):
    harness.run(3.0)
    r = harness.call(harness.inject, InjectFault.Request(fault=InjectFault.Request.AMPLIFIER_FAULT, active=True))
    assert r.success
    d, s = harness.step()
    assert s.state == DriverStatus.STATE_FAULT and not d.enable
    assert s.fault_flags & DriverStatus.FAULT_AMPLIFIER and list(s.active_faults) == ["amplifier"]
    harness.spin_until(lambda: harness.diag[-1].status[0].level == b"\x02", "an ERROR diagnostic")
    r = harness.call(harness.inject, InjectFault.Request(fault=InjectFault.Request.PHASE_LOST, active=True,
                                                         magnitude=0.7))
    assert not r.success and "phase" in r.message
    r = harness.call(harness.inject, InjectFault.Request(fault=InjectFault.Request.AMPLIFIER_FAULT, active=False))
    assert r.success
    d, s = harness.step()
    assert s.state == DriverStatus.STATE_SWEEPING


def test_parameters_override_the_configuration_at_start_and_at_run_time():
    h = Harness(overrides=[Parameter("frequency.start_hz", value=43000.0), Parameter("encoder", value=True),
                           Parameter("joint_name", value="twm_shaft")])
    try:
        d, s = h.step()
        assert d.frequency == 43000.0
        h.run(3.0)
        assert h.status[-1].speed_measured == pytest.approx(h.plant.speed, abs=0.5)
        req = SetParameters.Request(parameters=[Parameter("tracking.amplitude_gain_hz_per_s", value=1000.0)
                                                .to_parameter_msg()])
        assert h.call(h.set_params, req).results[0].successful
        assert h.driver.runtime.driver.cfg.tracking.amplitude_gain_hz_per_s == 1000.0
        bad = SetParameters.Request(parameters=[Parameter("frequency.start_hz", value=99000.0).to_parameter_msg()])
        result = h.call(h.set_params, bad).results[0]
        assert not result.successful and "band" in result.reason
        ro = SetParameters.Request(parameters=[Parameter("preset", value="one_sided").to_parameter_msg()])
        assert not h.call(h.set_params, ro).results[0].successful
    finally:
        h.close()


def test_speed_loop_with_the_encoder_over_the_graph():
    h = Harness(overrides=[Parameter("encoder", value=True)])
    try:
        d, s = h.run(8.0, command=dict(speed_mode=DriverCommand.SPEED_VIA_FREQUENCY))
        assert s.speed_mode == DriverCommand.SPEED_VIA_FREQUENCY
        assert h.plant.speed == pytest.approx(20.0, rel=0.03)
    finally:
        h.close()


def test_command_timeout_in_simulated_time(harness):
    harness.run(2.0)
    harness.driver.runtime.set_sync(False)  # no upstream any more: the model steps on its own
    for _ in range(60):
        d, s = harness.step(publish_command=False)
    assert s.state == DriverStatus.STATE_TIMEOUT and not d.enable


def test_feedback_loss_turns_the_output_off_in_realtime():
    h = Harness(overrides=[Parameter("feedback_timeout", value=0.2)], sim_time=False)
    try:
        for _ in range(5):
            h.step()
        n = len(h.status)
        h.spin_until(lambda: len(h.status) > n, "a status after the feedback stopped", timeout=5.0)
        s = h.status[-1]
        assert s.state == DriverStatus.STATE_FAULT
        h.spin_until(lambda: "no electrical feedback" in h.diag[-1].status[0].message, "the diagnostics", timeout=5.0)
        assert not h.drive[-1].enable
    finally:
        h.close()


def test_same_inputs_same_drive_commands():
    def once():
        h = Harness()
        try:
            h.call(h.inject, InjectFault.Request(fault=InjectFault.Request.SENSOR_NOISY, active=True, magnitude=2.0))
            return [(d.frequency, d.amplitude_a, d.phase_b) for d, _ in (h.step() for _ in range(150))]
        finally:
            h.close()

    assert once() == once()
