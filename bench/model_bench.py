"""The motor in time on a real ROS 2 graph: the twm_model node, and twm_plant (the motor and its driver in one
process) under a controller in lockstep. Every graph is started with ``twm_tools.graph`` (private domain).

* physics kernel: wall time per 1 kHz physics step of :class:`MotorSimulator`, in-process (median);
* rclpy message floor: one process publishing a DriverCommand to its own subscription and taking it
  (serialise, DDS write, wait set, take, deserialise) [us per message]: what every message of a lockstep costs;
* model node, real time: physics 1 kHz / publish 100 Hz, a stand-in driver answering each ElectricalFeedback:
  CPU time of the model process over wall time [% of one core];
* model node, headless stepping: the motor running (150 V at 40.8 kHz, sent until the model reports it
  applied; ``command_timeout`` 0 keeps it), a subscriber of feedback, temperature and state: motor time over
  wall time from then on, at 100 Hz and at 10 Hz output, and at 100 Hz in lockstep with the stand-in driver
  answering each feedback; the model process's RSS after 1 and 10 motor minutes;
* twm_plant: a controller (this process) at a 100 Hz control rate in lockstep with the emulated driver,
  answering each ``joint_states`` (the encoder) with a DriverCommand: motor time over wall time, and the CPU
  per 10 ms tick of the plant and of the controller; the same controller answering only ``/clock`` (the
  least traffic a lockstep needs: one message each way a tick; nothing else is published unsubscribed).

``--runs`` (default 3) runs of each lockstep figure; medians, ranges in brackets. Ends with one JSON line.
Targets: physics >= 1 kHz in real time using <= 25 % of one core; a controller in lockstep with the driver
>= 20x real time; the motor headless >= 100x (see the message floor for why rclpy bounds it).
"""

import argparse
import json
import math
import os
import statistics
import tempfile
import time

from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState, Temperature

from twm_model.physics.drive import Drive
from twm_model.physics.realtime import opmap, transient
from twm_model.physics.realtime.thermal import load_parameters
from twm_model.physics.structure.presets import load_preset
from twm_msgs.msg import DriveCommand, DriverCommand, ElectricalFeedback, MotorState
from twm_tools.graph import Answer, Graph

TICKS = os.sysconf("SC_CLK_TCK")
LOG_DIR = tempfile.mkdtemp(prefix="twm-model-bench-")
DRIVE = DriveCommand(enable=True, amplitude_a=150.0, amplitude_b=150.0, frequency=40.8e3, phase_b=math.pi / 2)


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


def stamp_ns(msg):
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def kernel_us():
    sim = transient.MotorSimulator(opmap.load_or_build("usr60"), load_parameters(load_preset("usr60")), dt=1e-3,
                                   ambient=295.15)
    sim.set_drive(Drive.symmetric(150.0, 40.8e3))
    sim.step(200)
    samples = []
    for _ in range(15):
        t = time.perf_counter()
        sim.step(200)
        samples.append((time.perf_counter() - t) / 200)
    return 1e6 * statistics.median(samples)


def message_floor_us(n=3000):
    with Graph(LOG_DIR, name="floor") as g:
        taken = []
        pub = g.node.create_publisher(DriverCommand, "/bench/floor", 10)
        g.node.create_subscription(DriverCommand, "/bench/floor", taken.append, 10)
        g.spin_until(lambda: pub.get_subscription_count() > 0, "the subscription")
        msg = DriverCommand(enable=True, speed_setpoint=10.0)
        start = time.perf_counter()
        for k in range(n):
            pub.publish(msg)
            while len(taken) <= k:
                g.executor.spin_once(timeout_sec=1.0)
        return 1e6 * (time.perf_counter() - start) / n


class Model:
    """A twm_model node with a stand-in driver (``Answer``) and a listener of what a driver and a logger read."""

    def __init__(self, g, lockstep, **params):
        self.g, self.lockstep = g, lockstep
        self.proc = g.start("model", "twm_model", "twm_model", params)
        self.driver = Answer(g.node, "/twm/electrical_feedback", ElectricalFeedback, "/twm/drive_command", DRIVE)
        self.sim_ns, self.powered = -1, False
        g.node.create_subscription(Temperature, "/twm/temperature", lambda msg: None, 10)
        g.node.create_subscription(MotorState, "/twm/motor_state", self._state, 10)

    def _state(self, msg):
        self.sim_ns = stamp_ns(msg)
        self.powered = msg.solver_status != MotorState.SOLVER_UNPOWERED
        self.driver.silent = self.powered and not self.lockstep  # free-running: the drive, once applied, holds


def realtime_cpu(seconds=20.0):
    with Graph(LOG_DIR, name="bench") as g:
        model = Model(g, True, mode="realtime", physics_rate=1000.0, publish_rate=100.0)
        g.spin_until(lambda: model.powered, "the motor running", 120.0)
        settle = time.monotonic() + 2.0
        g.spin_until(lambda: time.monotonic() > settle, "settling")
        c0, t0 = cpu_seconds(model.proc.proc.pid), time.monotonic()
        end = t0 + seconds
        g.spin_until(lambda: time.monotonic() > end, "the measurement", seconds + 10.0)
        return 100.0 * (cpu_seconds(model.proc.proc.pid) - c0) / (time.monotonic() - t0)


def stepping(lockstep, sim_seconds, publish_rate=100.0):
    """(motor time over wall time, {motor minute: RSS [MB]}) of the stepping model node."""
    with Graph(LOG_DIR, name="bench") as g:
        model = Model(g, lockstep, mode="stepping", step_sync=lockstep, duration=sim_seconds, physics_rate=1000.0,
                      publish_rate=publish_rate, command_timeout=0.0)
        g.spin_until(lambda: model.powered, "the motor running", 120.0)
        t0, s0, rss = time.monotonic(), model.sim_ns, {}

        def done():
            minutes = model.sim_ns * 1e-9 / 60.0
            for mark in (1, 10):
                if mark not in rss and minutes >= mark:
                    rss[mark] = rss_mb(model.proc.proc.pid)
            return model.sim_ns >= round(sim_seconds * 1e9) - 20_000_000

        g.spin_until(done, f"{sim_seconds:g} s of motor time", 3600.0)
        return (model.sim_ns - s0) * 1e-9 / (time.monotonic() - t0), rss


class ClockAnswer:
    """Answer each ``/clock`` tick with ``command`` stamped at it (``heard`` counts them)."""

    def __init__(self, node, command_topic, command):
        self.command, self.heard = command, 0
        self.pub = node.create_publisher(type(command), command_topic, 10)
        node.create_subscription(Clock, "/clock", self._on_clock, 10)

    def _on_clock(self, msg):
        self.heard += 1
        self.command.header.stamp = msg.clock
        self.pub.publish(self.command)


def plant_lockstep(encoder, ticks=2500):
    """(motor time over wall time, plant CPU [us/tick], controller CPU [us/tick]) of a controller answering
    each tick of twm_plant with a DriverCommand (10 rad/s, amplitude hold): each ``joint_states`` message
    (``encoder``) or each ``/clock`` tick."""
    with Graph(LOG_DIR, name="controller") as g:
        command = DriverCommand(enable=True, direction=1, speed_setpoint=10.0)
        controller = (Answer(g.node, "/twm/joint_states", JointState, "/twm/driver_command", command) if encoder
                      else ClockAnswer(g.node, "/twm/driver_command", command))
        plant = g.start("plant", "twm_plant", "twm_tools", {"duration": 0.0, "sync_timeout": 30.0})
        g.spin_until(lambda: controller.heard > 10, "the plant's first ticks", 120.0)
        h0, t0, c0, m0 = controller.heard, time.monotonic(), cpu_seconds(plant.proc.pid), time.process_time()
        g.spin_until(lambda: controller.heard - h0 >= ticks, f"{ticks} ticks", 600.0)
        n, wall = controller.heard - h0, time.monotonic() - t0
        return (n * 0.01 / wall, 1e6 * (cpu_seconds(plant.proc.pid) - c0) / n,
                1e6 * (time.process_time() - m0) / n)


def median_range(values):
    return statistics.median(values), min(values), max(values)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=3, help="runs of each lockstep figure (median)")
    args = parser.parse_args()
    opmap.load_or_build("usr60")  # built (or read) once before timing anything
    step_us = kernel_us()
    floor = median_range([message_floor_us() for _ in range(args.runs)])
    cpu = realtime_cpu()
    free_ratio, rss = stepping(False, 660.0)
    slow_ratio, _ = stepping(False, 1800.0, publish_rate=10.0)
    lock = median_range([stepping(True, 30.0)[0] for _ in range(args.runs)])
    encoder = [plant_lockstep(True) for _ in range(args.runs)]
    clock = [plant_lockstep(False) for _ in range(args.runs)]
    ctl, ctl_plant_cpu, ctl_cpu = (median_range([r[i] for r in encoder]) for i in range(3))
    clk = median_range([r[0] for r in clock])

    def fmt(m):
        return f"{m[0]:8.1f} ({m[1]:.1f}-{m[2]:.1f})"

    print(f"physics kernel (usr60, 1 kHz steps)            {step_us:8.1f} us per step ({1e3 / step_us:.0f}x real time)")
    print(f"rclpy message floor (publish + take, 1 process) {fmt(floor)} us per message")
    print(f"model node, real time, 1 kHz physics, 100 Hz out {cpu:8.1f} % of one core (target <= 25 %)")
    print(f"model node, headless stepping, 100 Hz out      {free_ratio:8.1f} x real time")
    print(f"model node, headless stepping, 10 Hz out       {slow_ratio:8.1f} x real time")
    print(f"model node, stepping in lockstep with a driver {fmt(lock)} x real time")
    print(f"memory: model RSS after 1 / 10 motor minutes   {rss.get(1, math.nan):.1f} / {rss.get(10, math.nan):.1f} MB")
    print(f"controller (joint_states -> DriverCommand) in lockstep with twm_plant {fmt(ctl)} x real time "
          f"(target >= 20x); CPU per tick: plant {ctl_plant_cpu[0]:.0f} us, controller {ctl_cpu[0]:.0f} us")
    print(f"controller (/clock -> DriverCommand) in lockstep with twm_plant {fmt(clk)} x real time")
    figures = {"physics_step_us": round(step_us, 1), "kernel_realtime_factor_1khz": round(1e3 / step_us, 1),
               "rclpy_message_floor_us": round(floor[0], 1), "realtime_cpu_pct_1khz": round(cpu, 1),
               "stepping_realtime_factor": round(free_ratio, 1),
               "stepping_realtime_factor_10hz_out": round(slow_ratio, 1),
               "stepping_lockstep_realtime_factor": round(lock[0], 1),
               "rss_mb_1min": round(rss.get(1, math.nan), 1), "rss_mb_10min": round(rss.get(10, math.nan), 1),
               "controller_lockstep_realtime_factor": round(ctl[0], 1),
               "plant_cpu_us_per_tick": round(ctl_plant_cpu[0]), "controller_cpu_us_per_tick": round(ctl_cpu[0]),
               "clock_only_lockstep_realtime_factor": round(clk[0], 1)}
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
