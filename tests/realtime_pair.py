"""Test helper: the twm_model and twm_driver nodes as separate processes in real time (the wall clock).

The model runs in ``mode: realtime``, the driver without ``use_sim_time``; this process is the user: it
publishes its DriverCommand at 50 Hz (a heartbeat, as a controller would) and records what the nodes
publish. Waits are for what the nodes publish, with timeouts, never fixed sleeps. ``pause(node, seconds)``
stops a node's process for that long (SIGSTOP/SIGCONT), as an overloaded machine would.
"""

import os
import signal
import subprocess
import sys
import threading
import time

import rclpy
from rclpy.executors import SingleThreadedExecutor

from twm_msgs.msg import DriverCommand, DriverStatus, MotorState

BIN = os.path.dirname(sys.executable)
NS = "/twm"
START_TIMEOUT = 900.0  # s wall: includes building the model's operating-point map on first use (cached)


def _arg(v):
    if isinstance(v, bool):
        return str(v).lower()
    if isinstance(v, str) and v and v.replace(".", "", 1).isdigit():
        return f'"{v}"'  # a string that looks like a number ("0.115") stays a string
    return str(v)


class RealtimePair:
    """Both nodes on the wall clock; ``status``/``state`` are the latest DriverStatus / MotorState, ``history``
    every (receipt time [s, monotonic], DriverStatus)."""

    def __init__(self, log_dir, model_params=None, driver_params=None):
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node("realtime_pair_test", namespace=NS, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.lock = threading.Lock()
        self.status, self.state, self.history = None, None, []
        self.node.create_subscription(DriverStatus, "driver_status", self._on_status, 100)
        self.node.create_subscription(MotorState, "motor_state", self._on_state, 10)
        self.pub = self.node.create_publisher(DriverCommand, "driver_command", 10)
        self.command = DriverCommand()
        self.node.create_timer(0.02, self._heartbeat)
        self.procs, self.logs = {}, []
        for name, exe, params in (("model", "twm_model", {"mode": "realtime", **(model_params or {})}),
                                  ("driver", "twm_driver", driver_params or {})):
            args = [os.path.join(BIN, exe), "--ros-args", "-r", f"__ns:={NS}"]
            for k, v in params.items():
                args += ["-p", f"{k}:={_arg(v)}"]
            log = open(os.path.join(log_dir, f"{name}.log"), "w")  # noqa: SIM115 (closed in close())
            self.logs.append(log)
            self.procs[name] = subprocess.Popen(args, stdout=log, stderr=subprocess.STDOUT)
        self.spinner = threading.Thread(target=self._spin, daemon=True)
        self.spinner.start()
        self.wait_for(lambda s: s is not None, START_TIMEOUT, "the first DriverStatus")

    def _spin(self):
        while self.context.ok():
            self.executor.spin_once(timeout_sec=0.05)

    def _on_status(self, msg):
        with self.lock:
            self.status = msg
            self.history.append((time.monotonic(), msg))

    def _on_state(self, msg):
        with self.lock:
            self.state = msg

    def _heartbeat(self):
        self.command.header.stamp = self.node.get_clock().now().to_msg()
        self.pub.publish(self.command)

    def set_command(self, **fields):
        for k, v in fields.items():
            setattr(self.command, k, v)

    def wait_for(self, predicate, timeout, what):
        """Wait until ``predicate(latest DriverStatus)`` holds; raises AssertionError after ``timeout`` [s]."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            for name, proc in self.procs.items():
                if proc.poll() is not None:
                    raise AssertionError(f"{name} exited with {proc.returncode} while waiting for {what}")
            with self.lock:
                status = self.status
            if predicate(status):
                return status
            time.sleep(0.01)
        raise AssertionError(f"no {what} within {timeout} s; last status: {status}")

    def since(self, t0):
        """The DriverStatus messages received since monotonic time ``t0``."""
        with self.lock:
            return [m for t, m in self.history if t >= t0]

    def pause(self, name, seconds):
        """Stop the process of ``name`` ('model' or 'driver') for ``seconds`` of wall time, then resume it."""
        proc = self.procs[name]
        proc.send_signal(signal.SIGSTOP)
        try:
            time.sleep(seconds)  # the pause itself is the stimulus, not a wait for an event
        finally:
            proc.send_signal(signal.SIGCONT)

    def close(self):
        for proc in self.procs.values():
            if proc.poll() is None:
                proc.send_signal(signal.SIGCONT)
                proc.send_signal(signal.SIGINT)
        for proc in self.procs.values():
            try:
                proc.wait(timeout=15)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
        for log in self.logs:
            log.close()
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)
