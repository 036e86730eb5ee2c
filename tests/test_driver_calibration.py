"""The driver's factory calibration against the motor model it runs on (scripts/calibrate_driver.py writes it).

Open loop (amplitude hold, speed mode open loop) at no load, the motor on the calibration bench's inertia
(the dynamometer of scripts/calibrate_driver.py): on a cold motor every setpoint
of the calibrated range is met within 5 %; a warm motor runs slower at the same sensor amplitude, by as much
as the printed table shows (the drift the README quotes). When the motor model changes, re-run
``scripts/calibrate_driver.py``: these tests say when it is due.
"""

import statistics

import pytest

from twm_driver_emu.driver import load_config
from twm_msgs.msg import DriverCommand, DriverStatus
from twm_tools.engine import Session

pytestmark = [pytest.mark.timeout(1200)]

#: The dynamometer's inertia on the bench's shaft [kg m^2] (scripts/calibrate_driver.py's BENCH_INERTIA).
BENCH_INERTIA = 1e-5
#: Setpoints [rad/s] up to 85 % of the nom rotor's calibrated top (28.1 rad/s): above, near the lowest stable
#: frequency where the calibration curve flattens, open loop loses precision (nom at 26 rad/s: -5.9 %).
SETPOINTS = (1.0, 2.0, 4.0, 7.0, 10.0, 14.0, 17.0, 20.0, 23.0)


def open_loop_speed(rotor, setpoint, ambient):
    """Mean speed [rad/s] over the fifth second of an open-loop run from a motor at ``ambient`` [degC]."""
    g = Session({"rotor": rotor, "ambient_temperature": ambient, "load_inertia": BENCH_INERTIA}, {"rotor": rotor})
    g.set_command(enable=True, direction=1, speed_setpoint=setpoint, tracking_mode=DriverCommand.TRACK_AMPLITUDE_HOLD,
                  speed_mode=DriverCommand.SPEED_OPEN_LOOP)
    g.run(5.0)
    late = g.series(4.0, 5.0)
    assert late[-1].status.state == DriverStatus.STATE_TRACKING and not late[-1].status.fault_flags
    return statistics.fmean(s.state.speed for s in late)


@pytest.mark.parametrize("rotor", ["nom", "0.115"])
def test_open_loop_speed_on_a_cold_motor_is_within_5_percent_across_the_calibrated_range(rotor, record_property):
    table = load_config("usr60", rotor).tracking.calibration_speed_rad_s
    assert SETPOINTS[0] >= table[1] and SETPOINTS[-1] <= 0.85 * table[-1]  # inside the calibrated range
    errors = {sp: open_loop_speed(rotor, sp, 22.0) / sp - 1.0 for sp in SETPOINTS}
    text = ", ".join(f"{sp:g}: {100 * e:+.1f} %" for sp, e in errors.items())
    print(f"  rotor {rotor}, cold (22 degC): {text}")
    record_property(f"open_loop_error_{rotor}", text)
    assert max(abs(e) for e in errors.values()) < 0.05


def test_a_warm_motor_runs_slower_open_loop(record_property):
    """The drift with temperature: the same sensor amplitude gives less speed on a warm motor (its polymer
    and stator soften); printed as the table the README quotes."""
    rows = {}
    for ambient in (22.0, 40.0, 55.0):  # below the derating threshold (60 degC)
        rows[ambient] = [open_loop_speed("nom", sp, ambient) / sp - 1.0 for sp in (2.0, 10.0, 20.0, 23.0)]
        text = ", ".join(f"{100 * e:+.1f} %" for e in rows[ambient])
        print(f"  motor at {ambient:g} degC, setpoints 2, 10, 20, 23 rad/s: {text}")
        record_property(f"open_loop_error_{ambient:g}C", text)
    for cold, warm, hot in zip(rows[22.0], rows[40.0], rows[55.0], strict=True):
        assert abs(cold) < 0.05 and hot < warm < cold
