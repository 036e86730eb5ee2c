"""UNIT-TEST DOUBLE of a traveling-wave motor as drive electronics see it. Not the product's model.

A deliberately simple analytic plant for testing the driver logic without the model node: a resonance
curve leaning toward low frequency (sensor gain K/(f - f_r) above the jump point, collapsed below it, with
hysteresis), a resonance that falls with a lumped temperature, first-order vibration and speed dynamics, a
capacitive phase admittance and a standing wave when one phase is missing. The real motor model is
twm_model (used by the tests in tests/).
"""

import math
from dataclasses import dataclass

from twm_driver_emu.driver import Feedback


@dataclass
class PlantDouble:
    f_r_ref: float = 39600.0  # resonance at 30 degC [Hz]; the curve jumps down jump_margin_hz above it
    temp_coeff: float = -4.0e-4  # [1/K]
    k_hz: float = 550.0  # gain constant: sensor/drive gain = k / (f - f_r) [Hz]
    jump_margin_hz: float = 25.0  # the curve jumps down this far above f_r
    recover_margin_hz: float = 600.0  # and back up only this far above f_r (hysteresis)
    collapsed_gain: float = 0.09
    max_gain: float = 3.0
    bandwidth_hz: float = 400.0  # phase shift scale: psi = -atan(bw / (f - f_r))
    tau_vibration: float = 0.01  # [s]
    tau_speed: float = 0.02  # [s]
    speed_per_volt: float = 0.41  # no-load speed per sensor volt [rad/s/V] (usr60's calibration: 28.1 rad/s at 68.8 V)
    stall_torque_per_volt: float = 0.008  # [N m per sensor V]
    load_torque: float = 0.0  # [N m]
    capacitance: float = 13e-9  # per phase [F]
    loss_per_v2: float = 6e-4  # stator loss per sensor V^2 [W]
    temperature: float = 22.0  # [degC]
    ambient: float = 22.0
    thermal_resistance: float = 4.0  # [K/W]
    heat_capacity: float = 60.0  # [J/K]
    damping_per_k: float = 0.01  # the gain constant falls by this per K above 30 degC
    sensor_phase_offset: float = 2.8  # [rad], direction +1
    t: float = 0.0
    amplitude: float = 0.0  # sensor amplitude [V]
    phase: float = 0.0
    speed: float = 0.0
    position: float = 0.0
    collapsed: bool = False

    def resonance(self):
        return self.f_r_ref * (1.0 + self.temp_coeff * (self.temperature - 30.0))

    def steady(self, out):
        """(sensor amplitude, psi, travelling fraction) for an output."""
        f_r = self.resonance()
        if out.frequency < f_r + self.jump_margin_hz:
            self.collapsed = True
        elif out.frequency > f_r + self.recover_margin_hz:
            self.collapsed = False
        k = self.k_hz * max(0.2, 1.0 - self.damping_per_k * (self.temperature - 30.0))
        gain = self.collapsed_gain if self.collapsed else min(self.max_gain, k / max(out.frequency - f_r, 1.0))
        va, vb = (out.amplitude_a, out.amplitude_b) if out.enable else (0.0, 0.0)
        v = 0.5 * (va + vb)
        travelling = (min(va, vb) / max(va, vb)) * abs(math.sin(out.phase_b)) if max(va, vb) > 0 else 0.0
        psi = -math.atan2(self.bandwidth_hz, max(out.frequency - f_r, 1.0))
        return gain * v, psi, travelling

    def step(self, out, dt):
        """Advance by dt under output ``out`` (an Applied); returns the Feedback at the new time."""
        a_ss, psi, travelling = self.steady(out)
        self.amplitude = a_ss + (self.amplitude - a_ss) * math.exp(-dt / self.tau_vibration)
        direction = 1.0 if out.phase_b >= 0 else -1.0
        no_load = direction * self.speed_per_volt * self.amplitude * travelling
        stall = self.stall_torque_per_volt * self.amplitude * travelling
        if stall <= self.load_torque:
            target = 0.0
        else:
            target = no_load * (1.0 - self.load_torque / stall)
        self.speed = target + (self.speed - target) * math.exp(-dt / self.tau_speed)
        self.position += self.speed * dt
        p_loss = self.loss_per_v2 * self.amplitude**2
        p_mech = abs(self.speed) * self.load_torque
        self.temperature += dt * (p_loss - (self.temperature - self.ambient) / self.thermal_resistance) / self.heat_capacity
        self.t += dt
        omega = 2.0 * math.pi * out.frequency
        va, vb = (out.amplitude_a, out.amplitude_b) if out.enable else (0.0, 0.0)
        motional = 0.3 * min(self.amplitude / 150.0, 1.0)
        ia = omega * self.capacitance * va * (1.0 - motional)
        ib = omega * self.capacitance * vb * (1.0 - motional)
        offset = self.sensor_phase_offset + (0.0 if direction > 0 else math.pi / 2)
        phase = math.atan2(math.sin(psi + offset), math.cos(psi + offset))
        return Feedback(t=self.t, sensor_available=True, sensor_amplitude=self.amplitude, sensor_phase=phase,
                        current_amplitude_a=ia, current_phase_a=1.4, current_amplitude_b=ib, current_phase_b=1.4,
                        input_power=p_loss + p_mech + 2.0 * (va > 0) + 2.0 * (vb > 0))


def run(driver, plant, seconds, command=None, dt=0.01, on_step=None, heat=None, thermistor=True):
    """Close the loop driver <-> plant for ``seconds``; returns a list of (Applied, Status, plant snapshot).

    ``command`` (a Command without t) is re-sent every step stamped with the step's time (a heartbeat);
    ``heat`` [K/s] forces a temperature ramp; ``on_step(k, driver, plant)`` runs before each step;
    ``thermistor`` false: the driver gets no temperature samples.
    """
    import dataclasses

    log = []
    out = driver.applied
    for k in range(int(round(seconds / dt))):
        if on_step is not None:
            on_step(k, driver, plant)
        if heat:
            plant.temperature += heat * dt
        fb = plant.step(out, dt)
        if command is not None:
            driver.command(dataclasses.replace(command, t=fb.t))
        driver.encoder_sample(fb.t, plant.position)
        if thermistor:
            driver.temperature_sample(fb.t, plant.temperature)
        out, status = driver.update(fb)
        log.append((out, status, dict(t=plant.t, amplitude=plant.amplitude, speed=plant.speed,
                                      temperature=plant.temperature, resonance=plant.resonance(),
                                      collapsed=plant.collapsed)))
    return log
