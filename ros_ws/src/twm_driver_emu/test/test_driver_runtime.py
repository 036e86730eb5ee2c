"""The driver node's logic without ROS (twm_driver_emu.runtime): lockstep order, repeats, expiry,
diagnostics cadence, feedback loss. The motor is the unit-test double (driver_plant_double.py)."""

import math
import subprocess
import sys

import pytest
from driver_plant_double import PlantDouble

from twm_driver_emu.driver import Command, Feedback, Injection, SpeedMode, State, load_config
from twm_driver_emu.runtime import DriverRuntime, diagnostic_values, value_text

CFG = load_config("usr60")
DT = 0.01


def command(t, **kw):
    return Command(**{"t": t, "enable": True, "direction": 1, "speed_setpoint": 20.0, **kw})


def feedback(t):
    return Feedback(t=t, sensor_amplitude=1.0, sensor_phase=0.0)


def stamps(updates):
    return [(u.t, u.repeat) for u in updates]


class Loop:
    """The test double as a model would run: publishes step k's outputs, takes the DriveCommands answering."""

    def __init__(self, runtime):
        self.runtime = runtime
        self.plant = PlantDouble(k_hz=800.0)
        self.applied = runtime.driver.applied
        self.k = 0

    def step(self, commands=True):
        """One step: the upstream's command (when ``commands``), the aux inputs, then the feedback."""
        self.k += 1
        fb = self.plant.step(self.applied, DT)
        t = fb.t = round(self.k * DT, 9)
        rt = self.runtime
        updates = (rt.command(command(t)) if commands else []) + rt.encoder(t, self.plant.position)
        updates += rt.temperature(t, self.plant.temperature) + rt.feedback(fb, ("encoder", "temperature"))
        for u in updates:
            self.applied = u.applied
        return updates

    def run(self, seconds, **kw):
        return [u for _ in range(round(seconds / DT)) for u in self.step(**kw)]


# -- lockstep -----------------------------------------------------------------------------------------------------


def test_without_sync_each_feedback_updates_at_once_with_the_samples_stamped_up_to_it():
    rt = DriverRuntime(CFG, encoder=True)
    assert rt.command(command(0.0)) == [] and rt.temperature(0.01, 25.0) == [] and rt.encoder(0.01, 0.0) == []
    assert rt.temperature(0.02, 26.0) == [] and rt.encoder(0.02, 0.2) == []  # later samples, early
    (u,) = rt.feedback(feedback(0.01), ("encoder", "temperature"))
    assert u.t == 0.01 and u.status.t == 0.01 and not u.repeat
    assert u.status.motor_temperature == 25.0 and math.isnan(u.status.speed_measured)  # one encoder sample
    (u,) = rt.feedback(feedback(0.02))
    assert u.status.motor_temperature == 26.0
    assert u.status.speed_measured == pytest.approx(20.0, rel=0.01)  # the encoder samples of 0.01 and 0.02


def test_in_lockstep_an_update_waits_for_the_command_of_its_step():
    rt = DriverRuntime(CFG, sync=True)
    assert rt.feedback(feedback(0.01)) == []
    assert rt.gate.waiting_for() == ["driver_command"]
    assert rt.command(command(0.0)) == []  # an older command does not release it
    assert stamps(rt.command(command(0.01))) == [(0.01, False)]
    assert rt.command(command(0.02)) == []  # a command ahead of the feedback: its step runs on arrival
    assert stamps(rt.feedback(feedback(0.02))) == [(0.02, False)]
    assert stamps(rt.feedback(feedback(0.03)) + rt.feedback(feedback(0.04))) == [(0.03, False)]  # overtaken


def test_in_lockstep_the_aux_inputs_in_step_with_the_feedback_are_waited_for():
    rt = DriverRuntime(CFG, sync=True)  # encoder off: its samples are neither used nor waited for
    rt.command(command(0.0))
    assert rt.feedback(feedback(0.0), ("temperature", "encoder")) == []  # the first step: what is on the graph
    assert rt.gate.waiting_for() == ["temperature"]
    assert rt.encoder(0.0, 1.0) == []
    (u,) = rt.temperature(0.0, 30.0)
    assert u.status.motor_temperature == 30.0 and u.t == 0.0
    rt.command(command(0.01))
    assert rt.feedback(feedback(0.01)) == []  # the temperature came with step 0: in lockstep
    assert rt.gate.waiting_for() == ["temperature"]
    (u,) = rt.temperature(0.01, 31.0)
    assert u.status.motor_temperature == 31.0


def test_a_republished_step_is_answered_again_and_never_run_twice():
    rt = DriverRuntime(CFG, sync=True)
    runs = []
    update = rt.driver.update
    rt.driver.update = lambda fb: runs.append(fb.t) or update(fb)
    rt.command(command(0.01))
    (u,) = rt.feedback(feedback(0.01))
    (again,) = rt.feedback(feedback(0.01))
    assert again.repeat and not again.diagnostics and u.diagnostics
    assert (again.t, again.applied, again.status) == (u.t, u.applied, u.status)
    assert rt.feedback(feedback(0.005)) == []  # older: ignored
    assert rt.feedback(feedback(0.02)) == []  # waits for its command
    assert rt.feedback(feedback(0.02)) == []  # published again while waiting: it does not release itself
    assert stamps(rt.command(command(0.02))) == [(0.02, False)]
    assert runs == [0.01, 0.02]
    # the repeats are not new inputs: counted apart, not in the diagnostics (a stepping run's recording must
    # not depend on the wall-clock delay that made the model publish a step again)
    assert rt.inputs.taken["electrical_feedback"] == 3 and rt.inputs.repeats["electrical_feedback"] == 2
    assert rt.temperature(0.02, 30.0) == rt.temperature(0.02, 30.0) == []
    assert rt.inputs.taken["temperature"] == 1 and rt.inputs.repeats["temperature"] == 1
    assert not any("repeat" in key for key in rt.inputs.values())


def test_expiry_runs_the_waiting_update_and_stops_waiting_for_commands_until_one_arrives():
    rt = DriverRuntime(CFG, sync=True)
    loop = Loop(rt)
    loop.run(2.0)
    assert rt.expire() == []  # nothing waits
    assert loop.step(commands=False) == []
    assert rt.gate.waiting_for() == ["driver_command"]
    (u,) = rt.expire()
    assert u.t == pytest.approx(2.01)
    updates = loop.run(0.6, commands=False)  # the upstream is taken as gone: no more waiting
    assert len(updates) == 60
    assert updates[-1].status.state == State.TIMEOUT and not updates[-1].applied.enable  # the command timeout
    assert len(loop.step()) == 1  # a command: the upstream is back
    assert loop.step(commands=False) == []  # and lockstep again


# -- diagnostics -------------------------------------------------------------------------------------------------


def diagnostics_times(updates):
    return [round(u.t, 9) for u in updates if u.diagnostics]


def test_diagnostics_are_due_on_a_change_and_every_period_of_feedback_time():
    rt = DriverRuntime(CFG)
    loop = Loop(rt)
    updates = loop.run(5.0)
    tracking = next(u.t for u in updates if u.status.state == State.TRACKING)
    times = diagnostics_times(updates)
    assert times[0] == DT and round(tracking, 9) in times  # the first status, the change of state
    steady = [t for t in times if t > tracking]
    assert steady and all(b - a == pytest.approx(1.0, abs=1e-6) for a, b in zip(steady, steady[1:], strict=False))
    rt.set_diagnostics_period(0.25)
    times = diagnostics_times(loop.run(1.0))
    assert all(b - a == pytest.approx(0.25, abs=1e-6) for a, b in zip(times, times[1:], strict=False))
    rt.set_diagnostics_period(0.0)  # changes only
    assert diagnostics_times(loop.run(2.0)) == []
    rt.inject(Injection.AMPLIFIER_FAULT, True, 0.0)
    k = loop.k
    assert diagnostics_times(loop.run(0.5)) == [round((k + 1) * DT, 9)]  # FAULT: a change


def test_diagnostic_values_are_the_published_texts():
    rt = DriverRuntime(CFG)
    status = Loop(rt).run(3.0)[-1].status
    values = diagnostic_values(status)
    head = ["state", "frequency", "amplitude_a", "amplitude_b", "phase_b", "frequency_floor", "resonance_estimate",
            "sensor_amplitude", "sensor_amplitude_target", "supply_voltage", "supply_current", "motor_temperature",
            "active_faults"]
    assert list(values) == head + list(status.values)
    assert values["state"] == "tracking" and values["active_faults"] == ""
    assert values["frequency"] == f"{status.frequency:.6g}" and values["encoder"] == "False"
    assert values["pullout_count"] == "0" and values["sensor_phase_shift"] == f"{status.values['sensor_phase_shift']:.6g}"
    assert [value_text(v) for v in (math.nan, 1234567.0, 0.5, True, 3, "x")] == [
        "nan", "1.23457e+06", "0.5", "True", "3", "x"]


# -- feedback loss ----------------------------------------------------------------------------------------------


def test_feedback_loss_turns_the_output_off_until_the_next_sample():
    rt = DriverRuntime(CFG)
    loop = Loop(rt)
    last = loop.run(3.0)[-1]
    lost = rt.feedback_lost(3.6, "no electrical feedback for 0.60 s")
    assert rt.lost and lost.t == 3.6 and lost.status.t == 3.6 and lost.diagnostics and not lost.repeat
    assert lost.status.state == State.FAULT and lost.status.level == 2 and not lost.applied.enable
    assert lost.status.message == "fault: no electrical feedback for 0.60 s"
    assert lost.status.amplitude_a == lost.status.amplitude_b == 0.0
    (again,) = rt.feedback(Feedback(t=last.t))  # the last step published again: the update that answered it
    assert again.repeat and again.status is last.status
    (u,) = loop.step()
    assert not rt.lost and u.status.state == State.SWEEPING  # restarts from the start frequency
    assert u.applied.frequency == CFG.frequency.start_hz


# -- run-time changes, determinism, purity ----------------------------------------------------------------------


def test_run_time_changes_reach_the_driver_and_the_gate():
    rt = DriverRuntime(CFG, sync=True)
    rt.set_config(CFG.with_overrides({"tracking.amplitude_gain_hz_per_s": 1000.0}))
    rt.set_encoder(True)
    rt.set_command_timeout(0.0)
    rt.set_sync(False)
    assert rt.driver.cfg.tracking.amplitude_gain_hz_per_s == 1000.0 and rt.driver.encoder_enabled
    assert rt.driver.command_timeout == 0.0 and not rt.gate.sync
    assert rt.inject(Injection.PHASE_LOST, True, 0.5)[0] is False
    assert rt.inject(Injection.SUPPLY_SAG, True, 0.3) == (True, "supply at 70 % of nominal")
    loop = Loop(rt)
    loop.run(1.0, commands=False)  # no upstream, no timeout: the first command of t = 0.01 holds
    rt.command(command(0.01, speed_mode=SpeedMode.VIA_FREQUENCY))
    assert loop.run(3.0, commands=False)[-1].status.speed_mode == SpeedMode.VIA_FREQUENCY  # with the encoder


def test_identical_inputs_give_identical_updates():
    def once():
        rt = DriverRuntime(CFG, sync=True, seed=4)
        rt.inject(Injection.SENSOR_NOISY, True, 2.0)
        return [repr(u) for u in Loop(rt).run(3.0)]

    assert once() == once()


def test_the_runtime_loads_no_ros():
    code = ("import sys, twm_driver_emu.runtime\n"
            "print(sorted(m for m in sys.modules if m.split('.')[0] == 'rclpy' or m.split('.')[0].endswith('_msgs')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"
