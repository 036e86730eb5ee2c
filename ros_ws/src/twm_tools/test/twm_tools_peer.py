"""A publisher process for the twm_tools tests (not a test itself).

It publishes twm-like traffic whose content is a pure function of the message index ``i`` (``expected``
below, shared with the tests), on MotorState, DriverStatus, ElectricalFeedback, DriverCommand, JointState,
Temperature and DiagnosticArray topics under ``/twm`` (and ``/diagnostics``), with header stamps
``T0 + i * PERIOD``.

    python twm_tools_peer.py COUNT RATE_HZ

COUNT > 0: wait until every publisher is matched, publish COUNT messages per topic at RATE_HZ, wait until
every subscriber acknowledged them (reliable QoS), print ``DONE`` and wait for stdin to close. COUNT = 0:
publish until stdin closes. It prints ``READY`` once its publishers exist.
"""

import math
import sys
import threading
import time

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.duration import Duration
from rclpy.executors import SingleThreadedExecutor
from sensor_msgs.msg import JointState, Temperature

from twm_msgs.msg import DriverCommand, DriverStatus, ElectricalFeedback, MotorState

T0 = 1_700_000_000 * 10**9  # header stamp of message 0 [ns]
PERIOD = 10_000_000  # ns between header stamps

TOPICS = {
    "/twm/motor_state": MotorState,
    "/twm/driver_status": DriverStatus,
    "/twm/electrical_feedback": ElectricalFeedback,
    "/twm/driver_command": DriverCommand,
    "/twm/joint_states": JointState,
    "/twm/temperature": Temperature,
    "/diagnostics": DiagnosticArray,
}


def stamp(msg, i):
    ns = T0 + i * PERIOD
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(ns, 10**9)
    msg.header.frame_id = f"f{i}"


def expected(topic, i):
    """The i-th message published on ``topic``."""
    cls = TOPICS[topic]
    msg = cls()
    stamp(msg, i)
    x = i * 0.01
    if cls is MotorState:
        msg.speed = 10.0 * math.sin(x)
        msg.position = 0.5 * i
        msg.load_torque = 0.1 + 0.001 * i
        msg.interface_torque = 0.2
        msg.input_power = 20.0 + math.cos(x)
        msg.output_power = 5.0
        msg.efficiency = msg.output_power / msg.input_power
        msg.stator_amplitude = 1.5e-6 * (1 + 0.1 * math.sin(x))
        msg.rotor_amplitude = 0.4e-6
        msg.stator_modal = [1e-6 * math.cos(x), -1e-6 * math.sin(x), 0.3e-6, 1e-6]
        msg.rotor_modal = [1e-7, 2e-7, -3e-7, 4e-7]
        msg.drive_frequency = 41_000.0 - i
        msg.stator_resonance = 39_100.0
        msg.rotor_resonance = 30_000.0
        msg.stator_temperature = 22.0 + 0.01 * i
        msg.rotor_temperature = 22.5
        msg.housing_temperature = 22.2
        msg.ambient_temperature = 22.0
        msg.contact_fraction = 0.4
        msg.stick_fraction = 0.3
        msg.solver_status = i % 5
    elif cls is DriverStatus:
        msg.state = i % 8
        msg.state_name = ["disabled", "sweeping", "tracking", "reversing", "pullout", "derated", "fault", "timeout"][i % 8]
        msg.frequency = 41_000.0 - i
        msg.amplitude_a = msg.amplitude_b = 150.0
        msg.phase_b = math.pi / 2
        msg.speed_setpoint = 8.0
        msg.speed_measured = float("nan") if i % 3 == 0 else 7.5
        msg.resonance_estimate = 39_150.0
        msg.sensor_amplitude = 2.0 + 0.001 * i
        msg.fault_flags = i % 256
        msg.active_faults = ["SUPPLY_SAG"] * (i % 3)
    elif cls is ElectricalFeedback:
        msg.sensor_available = bool(i % 2)
        msg.sensor_amplitude = 2.0 + 0.001 * i
        msg.sensor_phase = -0.5
        msg.current_amplitude_a = 0.1
        msg.current_phase_a = 0.2
        msg.current_amplitude_b = 0.3
        msg.current_phase_b = 0.4
        msg.input_power = 20.0
    elif cls is DriverCommand:
        msg.enable = i > 5
        msg.direction = -1 if i % 7 == 0 else 1
        msg.speed_setpoint = 0.1 * i
        msg.tracking_mode = i % 3
        msg.speed_mode = i % 4
        msg.fixed_frequency = 40_000.0
    elif cls is JointState:
        msg.name = ["twm_shaft"]
        msg.position = [0.5 * i]
        msg.velocity = [math.sin(x)]
        msg.effort = [0.2]
    elif cls is Temperature:
        msg.temperature = 22.0 + 0.01 * i
        msg.variance = 0.0
    elif cls is DiagnosticArray:
        msg.status = [
            DiagnosticStatus(
                level=bytes([i % 3]), name="twm_tools_peer", message=f"m{i}", hardware_id="usr60-emu",
                values=[KeyValue(key="i", value=str(i))],
            )
        ]
    return msg


def main():
    count, rate = int(sys.argv[1]), float(sys.argv[2])
    rclpy.init()
    node = rclpy.create_node("twm_tools_peer")
    pubs = {topic: node.create_publisher(cls, topic, 10) for topic, cls in TOPICS.items()}
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    stdin_closed = threading.Event()

    def watch_stdin():
        sys.stdin.read()
        stdin_closed.set()

    threading.Thread(target=watch_stdin, daemon=True).start()
    print("READY", flush=True)
    try:
        if count > 0:
            while not all(p.get_subscription_count() > 0 for p in pubs.values()):
                if stdin_closed.is_set():
                    return
                executor.spin_once(timeout_sec=0.02)
        i = 0
        start = time.monotonic()
        while (count == 0 or i < count) and not stdin_closed.is_set():
            for topic, pub in pubs.items():
                pub.publish(expected(topic, i))
            i += 1
            delay = start + i / rate - time.monotonic()
            if delay > 0:
                time.sleep(delay)
        if count > 0:
            for pub in pubs.values():
                pub.wait_for_all_acked(Duration(seconds=10))
            print("DONE", flush=True)
            stdin_closed.wait()
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
