"""Performance of the motor in time and of the twm_model node (issue 6, requirement 7).

* physics kernel: wall time per 1 kHz physics step of :class:`MotorSimulator`, in-process (median);
* real time: the node in ``realtime`` mode at physics 1 kHz / publish 100 Hz with a peer answering each
  ElectricalFeedback like a driver: CPU time of the model process over wall time [% of one core];
* headless stepping: the node in ``stepping`` mode with the motor running (150 V at 40.8 kHz, sent until the
  model reports it applied; ``command_timeout`` 0 keeps it; a peer subscribes to feedback, temperature and
  state, as a driver and a logger): simulated time over wall time from then on, at 100 Hz and at 10 Hz
  output, and at 100 Hz in lockstep with the peer answering each feedback as a driver does;
* memory: resident set size of the model process after 1 and after 10 simulated minutes of running.

Ends with one JSON line. Targets: physics >= 1 kHz in real time using <= 25 % of one core; headless
stepping >= 100x real time; memory flat over a 10-minute simulated run.
"""

import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time

os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
os.environ.setdefault("ROS_DOMAIN_ID", str(60 + os.getpid() % 30))
os.environ.setdefault("ROS_LOG_DIR", tempfile.mkdtemp(prefix="twm-bench-"))

import rclpy  # noqa: E402
from rclpy.node import Node  # noqa: E402
from sensor_msgs.msg import Temperature  # noqa: E402

from twm_model.physics.drive import Drive  # noqa: E402
from twm_model.physics.realtime import opmap, transient  # noqa: E402
from twm_model.physics.realtime.thermal import load_parameters  # noqa: E402
from twm_model.physics.structure.presets import load_preset  # noqa: E402
from twm_msgs.msg import DriveCommand, ElectricalFeedback, MotorState  # noqa: E402

BIN = os.path.join(os.path.dirname(sys.executable), "twm_model")
TICKS = os.sysconf("SC_CLK_TCK")


def cpu_seconds(pid):
    with open(f"/proc/{pid}/stat") as fh:
        fields = fh.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICKS


def rss_mb(pid):
    with open(f"/proc/{pid}/status") as fh:
        for line in fh:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return math.nan


class Peer(Node):
    """Sends the drive: in answer to each ElectricalFeedback (``lockstep``), else until the motor runs."""

    def __init__(self, lockstep=True):
        super().__init__("bench_peer")
        self.lockstep = lockstep
        self.powered = False
        self.cmd = DriveCommand(enable=True, amplitude_a=150.0, amplitude_b=150.0, frequency=40.8e3,
                                phase_b=math.pi / 2)
        self.pub = self.create_publisher(DriveCommand, "/twm/drive_command", 10)
        self.sim_ns = -1
        # what twm_driver listens to (feedback, the temperature sensor), and the ground truth for the clock
        self.create_subscription(ElectricalFeedback, "/twm/electrical_feedback", self._fb, 10)
        self.create_subscription(Temperature, "/twm/temperature", lambda msg: None, 10)
        self.create_subscription(MotorState, "/twm/motor_state", self._state, 10)

    def _fb(self, msg):
        if self.lockstep or not self.powered:
            self.cmd.header.stamp = msg.header.stamp
            self.pub.publish(self.cmd)

    def _state(self, msg):
        self.sim_ns = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        self.powered = msg.solver_status != MotorState.SOLVER_UNPOWERED


def start(*params):
    args = [BIN, "--ros-args", "-r", "__ns:=/twm"]
    for p in params:
        args += ["-p", p]
    return subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def kernel_us():
    m = opmap.load_or_build("usr60")
    sim = transient.MotorSimulator(m, load_parameters(load_preset("usr60")), dt=1e-3, ambient=295.15)
    sim.set_drive(Drive.symmetric(150.0, 40.8e3))
    sim.step(200)
    samples = []
    for _ in range(15):
        t = time.perf_counter()
        sim.step(200)
        samples.append((time.perf_counter() - t) / 200)
    return 1e6 * statistics.median(samples)


def wait_for(peer, condition, timeout):
    deadline = time.monotonic() + timeout
    while not condition() and time.monotonic() < deadline:
        rclpy.spin_once(peer, timeout_sec=0.05)


def realtime_cpu(peer, seconds=20.0):
    proc = start("mode:=realtime", "physics_rate:=1000.0", "publish_rate:=100.0")
    try:
        wait_for(peer, lambda: peer.sim_ns > 0, 120.0)
        wait_for(peer, lambda: False, 2.0)  # settle after start-up
        c0, t0 = cpu_seconds(proc.pid), time.monotonic()
        wait_for(peer, lambda: False, seconds)
        return 100.0 * (cpu_seconds(proc.pid) - c0) / (time.monotonic() - t0)
    finally:
        proc.terminate()
        proc.wait(10)


def stepping_ratio(peer, sync, sim_seconds, publish_rate=100.0):
    peer.sim_ns = -1
    peer.lockstep = sync
    proc = start("mode:=stepping", f"step_sync:={'true' if sync else 'false'}", f"duration:={sim_seconds}",
                 "physics_rate:=1000.0", f"publish_rate:={publish_rate}", "command_timeout:=0.0")
    try:
        wait_for(peer, lambda: peer.powered, 120.0)
        t0, s0 = time.monotonic(), peer.sim_ns
        rss = {}
        while proc.poll() is None:
            rclpy.spin_once(peer, timeout_sec=0.05)
            minutes = peer.sim_ns * 1e-9 / 60.0
            for mark in (1, 10):
                if mark not in rss and minutes >= mark:
                    rss[mark] = rss_mb(proc.pid)
        return (peer.sim_ns - s0) * 1e-9 / (time.monotonic() - t0), rss
    finally:
        if proc.poll() is None:
            proc.terminate()
        proc.wait(10)


def main():
    opmap.load_or_build("usr60")  # build once before timing anything
    step_us = kernel_us()
    rclpy.init()

    def fresh(measure, *args, **kwargs):  # a new peer per run: no stale messages of the previous model
        peer = Peer()
        try:
            return measure(peer, *args, **kwargs)
        finally:
            peer.destroy_node()

    cpu = fresh(realtime_cpu)
    free_ratio, rss = fresh(stepping_ratio, sync=False, sim_seconds=600.0)
    slow_ratio, _ = fresh(stepping_ratio, sync=False, sim_seconds=1800.0, publish_rate=10.0)
    lock_ratio, _ = fresh(stepping_ratio, sync=True, sim_seconds=30.0)
    rclpy.shutdown()
    figures = {"physics_step_us": round(step_us, 1), "kernel_realtime_factor_1khz": round(1e3 / step_us, 1),
               "realtime_cpu_pct_1khz": round(cpu, 1), "stepping_realtime_factor": round(free_ratio, 1),
               "stepping_realtime_factor_10hz_out": round(slow_ratio, 1),
               "stepping_lockstep_realtime_factor": round(lock_ratio, 1),
               "rss_mb_1min": round(rss.get(1, math.nan), 1), "rss_mb_10min": round(rss.get(10, math.nan), 1)}
    print(f"physics kernel (usr60, 1 kHz steps)        {step_us:8.1f} us per step ({1e3 / step_us:.0f}x real time)")
    print(f"node, real time, 1 kHz physics, 100 Hz out {cpu:8.1f} % of one core (target <= 25 %)")
    print(f"node, headless stepping, 100 Hz out        {free_ratio:8.1f} x real time (target >= 100x)")
    print(f"node, headless stepping, 10 Hz out         {slow_ratio:8.1f} x real time")
    print(f"node, stepping in lockstep with a peer     {lock_ratio:8.1f} x real time")
    print(f"memory: RSS after 1 / 10 simulated minutes {figures['rss_mb_1min']} / {figures['rss_mb_10min']} MB")
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
