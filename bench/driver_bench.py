"""Cost of one control update of the driver logic (:meth:`twm_driver_emu.driver.Driver.update`).

The driver runs in closed loop with the unit-test double of the motor (``driver_plant_double.py`` of the
package's tests) at a 10 ms control period, as the node and the in-process engine run it: each period a
command heartbeat, an encoder and a temperature sample, then one update; only the update is timed.

* tracking: usr60, amplitude hold, open-loop speed input, no encoder, the motor warming at 0.3 K/s (the
  loop keeps moving the frequency), after a 5 s start-up sweep;
* speed loop: the same with the encoder and the speed loop via frequency;
* sweep: the first 2 s after enable (ramp-up, dwell, start-up sweep).

Prints the median and 90th percentile per update [us] of each, over every update of ``ROUNDS`` runs, and
ends with one JSON line.
"""

import dataclasses
import json
import pathlib
import statistics
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "ros_ws" / "src" / "twm_driver_emu" / "test"))

from driver_plant_double import PlantDouble  # noqa: E402

from twm_driver_emu.driver import Command, Driver, SpeedMode, load_config  # noqa: E402

DT = 0.01  # control period [s]
ROUNDS = 5
WARM_UP_S = 5.0
MEASURE_S = 30.0


def timed_run(driver, plant, command, seconds, heat=0.0):
    """Close the loop for ``seconds``; returns the wall time of each ``update`` call [us]."""
    times = []
    out = driver.applied
    clock = time.perf_counter_ns
    for _ in range(int(round(seconds / DT))):
        plant.temperature += heat * DT
        fb = plant.step(out, DT)
        driver.command(dataclasses.replace(command, t=fb.t))
        driver.encoder_sample(fb.t, plant.position)
        driver.temperature_sample(fb.t, plant.temperature)
        t0 = clock()
        out, _ = driver.update(fb)
        times.append((clock() - t0) * 1e-3)
    return times


def scenario(encoder, speed_mode, warm_up_s, measure_s):
    cfg = load_config("usr60")
    command = Command(t=0.0, enable=True, direction=1, speed_setpoint=20.0, speed_mode=speed_mode)
    times = []
    for _ in range(ROUNDS):
        driver = Driver(cfg, encoder=encoder)
        plant = PlantDouble(k_hz=800.0)
        timed_run(driver, plant, command, warm_up_s)
        times += timed_run(driver, plant, command, measure_s, heat=0.3)
    return statistics.median(times), statistics.quantiles(times, n=10)[-1]


def main():
    figures = {}
    for name, encoder, mode, warm_up_s, measure_s in (
            ("update", False, SpeedMode.OPEN_LOOP, WARM_UP_S, MEASURE_S),
            ("speed_loop_update", True, SpeedMode.VIA_FREQUENCY, WARM_UP_S, MEASURE_S),
            ("sweep_update", False, SpeedMode.OPEN_LOOP, 0.0, 2.0)):
        median, p90 = scenario(encoder, mode, warm_up_s, measure_s)
        print(f"{name:18s} median {median:7.1f} us   p90 {p90:7.1f} us   ({ROUNDS} runs)")
        figures[f"driver_{name}_us_median"] = round(median, 1)
        figures[f"driver_{name}_us_p90"] = round(p90, 1)
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
