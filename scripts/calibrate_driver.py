#!/usr/bin/env python3
"""Factory calibration of the emulated driver on the motor model (twm_model node, stepping mode).

Plays the calibration rig a driver manufacturer would use: it drives the motor directly (DriveCommand, both
phases in quadrature), measures what the driver will later see (sensor-electrode amplitude and phase) and
what a dynamometer shows (speed, from MotorState), and prints the numbers of a driver configuration:

* the no-load speed against sensor amplitude at the working voltage, frequencies from the start frequency
  down to the lowest stable frequency (tracking.calibration_speed_rad_s / calibration_sensor_v);
* the sensor phase shift from its start-frequency value against speed, over the part where it falls
  monotonically (tracking.calibration_phase_shift_rad, the phase-lock table);
* the no-load speed against drive voltage at the rated frequency (for the speed-via-amplitude range);
* the pull-out (jump-down) frequency when the frequency keeps falling (frequency.nominal_resonance_hz).

The motor is held near the reference temperature by forced air at that temperature. Usage:

    .venv/bin/python scripts/calibrate_driver.py --preset usr60 --rotor 0.115 --rated 40800
"""

import argparse
import math
import os
import subprocess
import sys
import time

import numpy as np
import rclpy

from twm_msgs.msg import DriveCommand, ElectricalFeedback, MotorState


def ns(stamp):
    return stamp.sec * 1_000_000_000 + stamp.nanosec


class Rig:
    def __init__(self, preset, rotor, temperature, rate):
        rclpy.init()
        self.node = rclpy.create_node("driver_calibration_rig", namespace="/twm")
        self.cmd = DriveCommand(enable=False, frequency=0.0, phase_b=math.pi / 2)
        self.pub = self.node.create_publisher(DriveCommand, "drive_command", 10)
        self.last = {}
        self.node.create_subscription(ElectricalFeedback, "electrical_feedback", self._on_feedback, 100)
        self.node.create_subscription(MotorState, "motor_state", lambda m: self.last.__setitem__("state", m), 100)
        exe = os.path.join(os.path.dirname(sys.executable), "twm_model")
        args = [exe, "--ros-args", "-r", "__ns:=/twm", "-p", "mode:=stepping", "-p", f"preset:={preset}",
                "-p", f'rotor:="{rotor}"', "-p", f"ambient_temperature:={temperature}", "-p", "cooling:=forced_air",
                "-p", f"cooling_air_temperature:={temperature}", "-p", f"publish_rate:={rate}"]
        self.proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        self.t = -1.0

    def _on_feedback(self, msg):
        self.last["feedback"] = msg
        self.t = ns(msg.header.stamp) * 1e-9
        self.cmd.header.stamp = msg.header.stamp
        self.pub.publish(self.cmd)

    def hold(self, seconds, average=0.3):
        """Keep the present command for ``seconds``; mean (speed, sensor amp, sensor phase) of the last part."""
        end = self.t + seconds if self.t >= 0 else seconds
        vals = []
        deadline = time.monotonic() + (600 if self.t >= 0 else 3600)  # the first hold may wait for a map build
        while self.t < end - 1e-9:
            rclpy.spin_once(self.node, timeout_sec=0.05)
            if self.proc.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError("the model stopped")
            if self.t >= end - average and "state" in self.last:
                fb = self.last["feedback"]
                vals.append((self.last["state"].speed, fb.sensor_amplitude, fb.sensor_phase))
        v = np.array(vals) if vals else np.full((1, 3), np.nan)
        phase = math.atan2(np.mean(np.sin(v[:, 2])), np.mean(np.cos(v[:, 2])))
        return float(np.mean(v[:, 0])), float(np.mean(v[:, 1])), phase

    def drive(self, voltage, frequency):
        self.cmd.enable = bool(voltage > 0)
        self.cmd.amplitude_a = self.cmd.amplitude_b = float(voltage)
        self.cmd.frequency = float(frequency)

    def close(self):
        self.proc.terminate()
        try:
            self.proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        self.node.destroy_node()
        rclpy.shutdown()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="usr60")
    ap.add_argument("--rotor", default="nom")
    ap.add_argument("--voltage", type=float, default=150.0)
    ap.add_argument("--start", type=float, default=44000.0, help="start frequency [Hz]")
    ap.add_argument("--lowest", type=float, default=40600.0, help="lowest stable frequency [Hz]")
    ap.add_argument("--rated", type=float, default=40800.0, help="rated frequency [Hz]")
    ap.add_argument("--temperature", type=float, default=30.0, help="reference temperature [degC]")
    ap.add_argument("--rate", type=float, default=100.0, help="model publish rate [Hz]")
    a = ap.parse_args()
    rig = Rig(a.preset, a.rotor, a.temperature, a.rate)
    try:
        rig.drive(a.voltage, a.start)
        rig.hold(2.0)
        _, _, phase0 = rig.hold(0.5)
        rows = []
        for f in np.linspace(a.start, a.lowest, 15):
            rig.drive(a.voltage, f)
            speed, amp, ph = rig.hold(1.5)
            rows.append((f, speed, amp, ph - phase0))
            print(f"f {f:8.1f} Hz  speed {speed:7.2f} rad/s  sensor {amp:7.2f} V  phase shift {ph - phase0:+.3f} rad",
                  flush=True)
        volts = []
        rig.drive(a.voltage, a.rated)
        rig.hold(1.0)
        for v in np.linspace(a.voltage, 0.0, 7)[:-1]:  # down from the working voltage: stays on the upper branch
            rig.drive(v, a.rated)
            speed, amp, _ = rig.hold(1.5)
            volts.append((float(v), speed))
            print(f"V {v:6.1f} Vp at {a.rated:.0f} Hz  speed {speed:7.2f} rad/s  sensor {amp:7.2f} V", flush=True)
        # pull-out: keep going down until the sensor amplitude collapses
        rig.drive(a.voltage, a.lowest)
        _, amp_prev, _ = rig.hold(1.0)
        jump = math.nan
        f = a.lowest
        while f > a.lowest - 4000.0:
            f -= 20.0
            rig.drive(a.voltage, f)
            _, amp, _ = rig.hold(0.3, average=0.05)
            if amp < 0.5 * amp_prev:
                jump = f + 20.0
                break
            amp_prev = amp
        print(f"pull-out below {jump:.0f} Hz")
        speeds = [0.0] + [r[1] for r in rows]
        order = np.argsort(speeds)
        print("calibration_speed_rad_s:", [round(float(np.array(speeds)[i]), 2) for i in order])
        print("calibration_sensor_v:", [round(float(x), 2) for x in np.array([0.0] + [r[2] for r in rows])[order]])
        print("speed vs voltage at the rated frequency:", [(round(v, 1), round(s, 2)) for v, s in volts])
        print("phase shift vs frequency:", [(round(r[0]), round(r[3], 3)) for r in rows])
        # phase-lock table: the monotonic part of the phase shift (it turns back near resonance)
        turn = int(np.argmin([r[3] for r in rows]))
        mono = [(0.0, 0.0)] + [(r[1], min(r[3], 0.0)) for r in rows[: turn + 1]]
        print("calibration_phase_shift_rad (speeds up to", round(rows[turn][1], 2), "rad/s):",
              [round(float(x[1]), 3) for x in mono])
        print(f"nominal_resonance_hz: {jump:.0f}")
    finally:
        rig.close()


if __name__ == "__main__":
    main()
