"""The second process of the end-to-end smoke test (tests/test_e2e_smoke.py); not a test itself.

It publishes a known DriveCommand on /twm/drive_command, a JointState on /twm/joint_states and a
DiagnosticArray on /diagnostics (all at 20 Hz, so a late subscriber still gets them), serves /twm/set_load
(answering with the request's fields as JSON in `message`), and echoes every DriverCommand it receives on
/twm/driver_command back on /twm/driver_command_echo. It prints READY once everything exists and exits when
its stdin closes (so it never outlives the test).
"""

import json
import math
import sys
import threading

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from sensor_msgs.msg import JointState

from twm_msgs.msg import DriveCommand, DriverCommand
from twm_msgs.srv import SetLoad

# The values the test expects; kept here and in the test independently on purpose.
DRIVE = {
    "enable": True,
    "amplitude_a": 150.0,
    "amplitude_b": 149.25,
    "frequency": 40_812.5,
    "phase_b": math.pi / 2,
    "harmonic_orders": [3, 5],
    "harmonic_amplitude_a": [12.5, 3.25],
    "harmonic_phase_a": [0.1, -0.2],
    "harmonic_amplitude_b": [12.0, 3.0],
    "harmonic_phase_b": [1.6707963267948966, -1.7707963267948965],
}


class Peer(Node):
    def __init__(self):
        super().__init__("twm_smoke_peer")
        self.drive_pub = self.create_publisher(DriveCommand, "/twm/drive_command", 10)
        self.joint_pub = self.create_publisher(JointState, "/twm/joint_states", 10)
        self.diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self.echo_pub = self.create_publisher(DriverCommand, "/twm/driver_command_echo", 10)
        self.create_subscription(DriverCommand, "/twm/driver_command", self.echo_pub.publish, 10)
        self.create_service(SetLoad, "/twm/set_load", self.on_set_load)
        self.create_timer(0.05, self.tick)
        self.seq = 0

    def on_set_load(self, request, response):
        fields = {name: getattr(request, name) for name in request.get_fields_and_field_types()}
        response.success = fields["viscous"] >= 0.0 and fields["stiffness"] >= 0.0 and fields["inertia"] >= 0.0
        response.message = json.dumps(fields)
        return response

    def tick(self):
        now = self.get_clock().now().to_msg()
        self.seq += 1

        drive = DriveCommand()
        drive.header.stamp = now
        drive.header.frame_id = f"smoke-{self.seq}"
        for name, value in DRIVE.items():
            setattr(drive, name, value)
        self.drive_pub.publish(drive)

        joint = JointState()
        joint.header.stamp = now
        joint.name = ["usr60_shaft"]
        joint.position = [1.25]
        joint.velocity = [-6.5]
        joint.effort = [0.125]
        self.joint_pub.publish(joint)

        diag = DiagnosticArray()
        diag.header.stamp = now
        status = DiagnosticStatus()
        status.level = DiagnosticStatus.WARN
        status.name = "twm_smoke_peer: driver"
        status.message = "sensor amplitude low"
        status.hardware_id = "usr60-emu"
        status.values = [KeyValue(key="sensor_amplitude", value="1.5"), KeyValue(key="state", value="tracking")]
        diag.status = [status]
        self.diag_pub.publish(diag)


def main():
    rclpy.init()
    node = Peer()
    executor = SingleThreadedExecutor()
    executor.add_node(node)

    def wait_for_stdin_close():
        sys.stdin.read()
        rclpy.try_shutdown()

    threading.Thread(target=wait_for_stdin_close, daemon=True).start()
    print("READY", flush=True)
    try:
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
