"""Rerun: offline conversion of a bag to ``.rrd`` and a live view of a running graph, with a blueprint laid out
for the motor, or for each joint and motor of a robot.

Views (the blueprint): speed (motor ground truth, driver setpoint and encoder), torques, input/output power,
efficiency, temperatures, drive frequency with the driver's resonance estimate and the model's stator
resonance, sensor-electrode amplitude (what the driver measures, and its target), driver state (a state
timeline) and a log of driver/diagnostic events; and a 3-D view of the stator and rotor waves.

Several motors (topics ``/twm/<motor>/...``, as ``twm_plant`` and ``twm up`` publish them) go to entities
``/motors/<motor>/...``, one motor in ``/twm`` to the top level. A robot's joints (the joint bridge's
JointStates, split by joint name: ``/twm/joints/ground_truth``, ``/twm/joints/setpoint`` and the controller's
topics) go to ``/joints/<joint>/{position,velocity,effort}/<topic>``, each joint's status
(``/twm/joints/status``) to the state timeline ``/joints/<joint>/status``. With several motors or joints the
blueprint has one tab per joint (its joint views and its motor's) and one per motor without a joint.

Timelines, integer nanoseconds: ``time`` (a duration: header stamp minus the first stamp of the run) and
``stamp`` (a timestamp: the header stamp itself). Messages without a header use their log/receive time.

The 3-D wave: rings at the mean contact radius of the motor preset, carrying the out-of-plane displacement
w(θ) = Re[(Z_c cos Nθ + Z_s sin Nθ) e^{iφ}] of each body's B0,N pair (MotorState.stator_modal/rotor_modal),
normalised by the phasors' peak over θ and scaled to MotorState.stator_amplitude/rotor_amplitude, exaggerated
``exaggeration`` times. The ultrasonic phase φ cannot be shown as it is (40 kHz): it advances by a fixed
``phase_step`` per logged frame (frames at ``wave_rate`` Hz of motor time), i.e. the wave is shown slowed down,
but it travels in the true direction with the true shape (standing-wave ratio, mode split). Marks on the rotor
ring turn with the true shaft angle.
"""

from __future__ import annotations

import dataclasses
import json
import math
import re
import threading
from collections.abc import Callable

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from twm_driver_emu.driver.constants import STATE_NAMES
from twm_interface import ros_types

TIME = "time"
STAMP = "stamp"
JOINT_STATE = "sensor_msgs/msg/JointState"
JOINT_STATUS_TOPIC = "/twm/joints/status"
#: the topics of a motor: /twm/<leaf> (one motor) or /twm/<motor>/<leaf>
MOTOR_LEAVES = ("motor_state", "electrical_feedback", "joint_states", "temperature", "drive_command", "driver_status",
                "driver_command", "load_torque", "shaft_load")
MOTOR_TOPIC = re.compile(rf"^/twm/(?:(?P<motor>[^/]+)/)?(?:{'|'.join(MOTOR_LEAVES)})$")
DEFAULT_PRESET = "usr60"  # the geometry drawn when a bag names no preset, or one that is not installed


@dataclasses.dataclass(frozen=True)
class Series:
    entity: str
    get: Callable
    name: str
    color: tuple


def _f(field, scale=1.0):
    return lambda m: getattr(m, field) * scale


BLUE, ORANGE, GREEN, RED, PURPLE, GREY, CYAN, YELLOW = (
    (31, 119, 180), (255, 127, 14), (44, 160, 44), (214, 39, 40), (148, 103, 189), (127, 127, 127),
    (23, 190, 207), (188, 189, 34),
)

# message type -> the scalar series taken from it
SERIES: dict[str, list[Series]] = {
    "twm_msgs/msg/MotorState": [
        Series("speed/motor", _f("speed"), "motor speed (model)", BLUE),
        Series("torque/load", _f("load_torque"), "load torque", RED),
        Series("torque/interface", _f("interface_torque"), "interface (friction) torque", BLUE),
        Series("power/input", _f("input_power"), "input power", ORANGE),
        Series("power/output", _f("output_power"), "output power", GREEN),
        Series("efficiency/motor", _f("efficiency", 100.0), "efficiency [%]", GREEN),
        Series("temperature/stator", _f("stator_temperature"), "stator", RED),
        Series("temperature/rotor", _f("rotor_temperature"), "rotor", ORANGE),
        Series("temperature/housing", _f("housing_temperature"), "housing", PURPLE),
        Series("temperature/ambient", _f("ambient_temperature"), "ambient", GREY),
        Series("frequency/drive", _f("drive_frequency"), "drive frequency (model)", BLUE),
        Series("frequency/stator_resonance", _f("stator_resonance"), "stator resonance (model)", RED),
        Series("wave/stator_amplitude", _f("stator_amplitude", 1e6), "stator wave [um]", BLUE),
        Series("wave/rotor_amplitude", _f("rotor_amplitude", 1e6), "rotor wave [um]", ORANGE),
        Series("wave/standing_wave_ratio", _f("standing_wave_ratio"), "standing-wave ratio", GREY),
        Series("contact/contact_fraction", _f("contact_fraction"), "contact fraction", BLUE),
        Series("contact/stick_fraction", _f("stick_fraction"), "stick fraction", ORANGE),
        Series("losses/dielectric", _f("loss_dielectric"), "dielectric", BLUE),
        Series("losses/piezoelectric", _f("loss_piezoelectric"), "piezoelectric", CYAN),
        Series("losses/stator", _f("loss_stator"), "stator damping", PURPLE),
        Series("losses/rotor", _f("loss_rotor"), "rotor damping", ORANGE),
        Series("losses/polymer_normal", _f("loss_polymer_normal"), "polymer normal", GREEN),
        Series("losses/polymer_shear", _f("loss_polymer_shear"), "polymer shear", YELLOW),
        Series("losses/friction", _f("loss_friction"), "friction slip", RED),
        Series("model/solver_status", _f("solver_status"), "solver status", GREY),
    ],
    "twm_msgs/msg/DriverStatus": [
        Series("speed/setpoint", _f("speed_setpoint"), "speed setpoint (driver)", ORANGE),
        Series("speed/measured", _f("speed_measured"), "speed from encoder (driver)", GREEN),
        Series("frequency/driver", _f("frequency"), "drive frequency (driver output)", CYAN),
        Series("frequency/resonance_estimate", _f("resonance_estimate"), "resonance estimate (driver)", ORANGE),
        Series("frequency/floor", _f("frequency_floor"), "frequency floor (driver)", GREY),
        Series("sensor/target", _f("sensor_amplitude_target"), "sensor amplitude target", ORANGE),
        Series("sensor/driver", _f("sensor_amplitude"), "sensor amplitude (driver)", GREEN),
        Series("driver/state_code", _f("state"), "driver state code", PURPLE),
        Series("driver/fault_flags", _f("fault_flags"), "fault flags", RED),
        Series("supply/voltage", _f("supply_voltage"), "supply voltage", BLUE),
        Series("supply/current", _f("supply_current"), "supply current", ORANGE),
        Series("drive/amplitude_a", _f("amplitude_a"), "amplitude A [V]", BLUE),
        Series("drive/amplitude_b", _f("amplitude_b"), "amplitude B [V]", ORANGE),
    ],
    "twm_msgs/msg/ElectricalFeedback": [
        Series("sensor/amplitude", _f("sensor_amplitude"), "sensor amplitude (terminals)", BLUE),
        Series("electrical/sensor_phase", _f("sensor_phase"), "sensor phase [rad]", BLUE),
        Series("electrical/current_a", _f("current_amplitude_a"), "current A [A]", BLUE),
        Series("electrical/current_b", _f("current_amplitude_b"), "current B [A]", ORANGE),
        Series("power/terminals", _f("input_power"), "input power (terminals)", PURPLE),
    ],
    "twm_msgs/msg/DriveCommand": [
        Series("drive/phase_b", _f("phase_b"), "phase B [rad]", GREEN),
        Series("frequency/command", _f("frequency"), "drive command frequency", CYAN),
    ],
    "twm_msgs/msg/DriverCommand": [
        Series("command/enable", lambda m: float(m.enable), "enable", GREY),
        Series("command/speed_setpoint", lambda m: m.speed_setpoint * (-1.0 if m.direction < 0 else 1.0),
               "commanded speed (signed)", YELLOW),
    ],
    "sensor_msgs/msg/Temperature": [
        Series("temperature/sensor", _f("temperature"), "temperature sensor", CYAN),
    ],
    "std_msgs/msg/Float64": [
        Series("torque/topic", _f("data"), "load torque topic", PURPLE),
    ],
    "twm_msgs/msg/ShaftLoad": [
        Series("torque/shaft_load", _f("torque"), "shaft load (e.g. a robot's arm)", CYAN),
    ],
}
#: the joint quantities of a JointState, and the name and colour of each joint topic's line
JOINT_FIELDS = ("position", "velocity", "effort")
JOINT_LINES = {"ground_truth": ("true (model)", BLUE), "setpoint": ("target / asked of the driver", GREY),
               "robot_joint_states": ("state (encoder)", GREEN), "robot_joint_commands": ("command", ORANGE)}


def viewed(topic: str, type_name: str) -> bool:
    """Whether the view shows a topic: every twm type it knows, but not a motor's own JointState (its shaft,
    the encoder input: MotorState has the same)."""
    if type_name == JOINT_STATE:
        return not MOTOR_TOPIC.match(topic)
    return type_name in SERIES or type_name in _EVENT_TYPES


def motor_of(topic: str | None) -> str:
    """The entity prefix of a motor's topic (``motors/<motor>``; '' for one motor in /twm or any other topic)."""
    m = MOTOR_TOPIC.match(topic or "")
    return f"motors/{m['motor']}" if m and m["motor"] else ""


def motor_geometry(preset: str | None):
    """(mean contact radius [m], N) of a preset; the :data:`DEFAULT_PRESET`'s when it cannot be read."""
    from twm_model.physics.structure.presets import load_preset

    try:
        p = load_preset(preset or DEFAULT_PRESET)
    except Exception:  # noqa: BLE001 - a display default is fine when the preset cannot be read
        p = load_preset(DEFAULT_PRESET)
    return 0.5 * (p.contact_r[0] + p.contact_r[1]), int(p.n_waves)


def _time_series():
    from rerun.encodings import TimeRange, TimeRangeBoundary

    whole_run = rrb.TimeAxis(view_range=TimeRange(start=TimeRangeBoundary.infinite(), end=TimeRangeBoundary.infinite()))

    def ts(origin, name, **kw):  # every plot shows the whole run, wherever the time cursor is
        return rrb.TimeSeriesView(origin=origin, name=name, axis_x=whole_run, **kw)

    return ts


def _motor_columns(prefix, exaggeration, log=True):
    """The three columns of a motor's views, its entities under ``/<prefix>`` (the event log in the third)."""
    ts, o = _time_series(), f"/{prefix}" if prefix else ""
    third = [
        rrb.Spatial3DView(
            origin=f"{o}/wave3d",
            name=f"Stator and rotor wave (x{exaggeration:g}, phase slowed)",
            eye_controls=rrb.EyeControls3D(
                position=(0.0, -0.075, 0.055), look_target=(0.0, 0.0, 0.002), eye_up=(0.0, 0.0, 1.0)
            ),
        ),
        rrb.Tabs(
            ts(f"{o}/wave", "Wave amplitudes [um]"),
            ts(f"{o}/losses", "Losses [W]"),
            ts(f"{o}/contact", "Contact"),
            ts(f"{o}/drive", "Drive output"),
            ts(f"{o}/electrical", "Terminals"),
            ts(f"{o}/supply", "Supply"),
            ts(f"{o}/command", "Driver command"),
            ts(f"{o}/driver", "Driver state code and faults"),
            ts(f"{o}/model", "Solver status"),
        ),
    ]
    return [
        rrb.Vertical(
            ts(f"{o}/speed", "Speed [rad/s]: motor, setpoint"),
            ts(f"{o}/torque", "Torque [N m]"),
            ts(f"{o}/power", "Power [W]: input, output"),
            ts(f"{o}/efficiency", "Efficiency [%]"),
        ),
        rrb.Vertical(
            ts(f"{o}/temperature", "Temperatures [degC]"),
            ts(f"{o}/frequency", "Drive frequency and resonance [Hz]"),
            ts(f"{o}/sensor", "Sensor amplitude [V]"),
            rrb.StateTimelineView(origin=f"{o}/driver_state", name="Driver state"),
        ),
        rrb.Vertical(*third, rrb.TextLogView(origin="/log", name="Events"), row_shares=[3, 2, 1]) if log
        else rrb.Vertical(*third, row_shares=[3, 2]),
    ]


def _joint_column(joint):
    ts, o = _time_series(), f"/joints/{joint}"
    return rrb.Vertical(
        ts(f"{o}/position", f"{joint}: position [rad]"),
        ts(f"{o}/velocity", f"{joint}: velocity [rad/s]"),
        ts(f"{o}/effort", f"{joint}: effort [N m]"),
        rrb.StateTimelineView(origin=f"{o}/status", name=f"{joint}: status"),
    )


def blueprint(exaggeration: float = 2000.0, groups=None) -> rrb.Blueprint:
    """The layout: one motor's views, or with ``groups`` ([(title, motor prefix or None, joint or None)],
    :meth:`RerunLogger.groups`) one tab per group (a joint's views beside its motor's) over the event log."""
    time_panel = rrb.TimePanel(timeline=TIME, state="collapsed", play_state="following")
    if not groups:
        return rrb.Blueprint(rrb.Horizontal(*_motor_columns("", exaggeration), column_shares=[1, 1, 1]), time_panel,
                             collapse_panels=True)
    tabs = []
    for title, prefix, joint in groups:
        columns = ([_joint_column(joint)] if joint else []) + (_motor_columns(prefix, exaggeration, log=False)
                                                                if prefix else [])
        tabs.append(rrb.Horizontal(*columns, name=title))
    return rrb.Blueprint(rrb.Vertical(rrb.Tabs(*tabs), rrb.TextLogView(origin="/log", name="Events"),
                                      row_shares=[6, 1]), time_panel, collapse_panels=True)


@dataclasses.dataclass
class _MotorView:
    """What the view remembers of a motor: its driver's state and faults, its wave frames."""

    state: str | None = None
    faults: tuple | None = None
    frames: int = 0
    frame_ns: int | None = None


def _stamp_ns(msg):
    header = getattr(msg, "header", None)
    if header is None:
        return None
    return header.stamp.sec * 1_000_000_000 + header.stamp.nanosec


def _level(level) -> str:
    value = level[0] if isinstance(level, (bytes, bytearray)) else int(level)
    return {0: "INFO", 1: "WARN", 2: "ERROR", 3: "DEBUG"}.get(value, "INFO")


class RerunLogger:
    """Turns twm messages into Rerun data on ``rec``; scalar series are batched and sent as columns.

    Call ``add(type_name, msg, fallback_ns, topic)`` per message (in time order) and ``flush()`` to send what
    is batched (the live view flushes periodically, the conversion at the end). The topic places a motor's
    messages (module docstring); ``groups()`` is the layout of what was seen.
    """

    def __init__(
        self,
        rec: rr.RecordingStream,
        *,
        preset: str | None = None,
        t0_ns: int | None = None,
        wave_rate: float = 25.0,
        phase_step: float = 2 * math.pi / 16,
        exaggeration: float = 2000.0,
        n_points: int = 144,
        rotor_offset: float = 0.006,
    ):
        self.rec = rec
        self.t0 = t0_ns
        self.radius, self.n_waves = motor_geometry(preset)
        self.wave_period_ns = int(1e9 / wave_rate) if wave_rate > 0 else None
        self.phase_step = phase_step
        self.exaggeration = exaggeration
        self.rotor_offset = rotor_offset
        self.theta = np.linspace(0.0, 2 * np.pi, n_points + 1)
        self._cos = np.cos(self.n_waves * self.theta)
        self._sin = np.sin(self.n_waves * self.theta)
        self._columns: dict[str, tuple[list, list]] = {}
        self._motors: dict[str, _MotorView] = {}  # entity prefix -> its state, in the order seen
        self.joints: dict[str, str] = {}  # joint -> its motor's name ('' if unknown), in the order seen
        self._joint_state: dict[str, str] = {}
        self._joint_lines: set[str] = set()
        self._last_diag: dict[str, tuple] = {}
        self.counts: dict[str, int] = {}
        self._motor("")

    # --- static content -------------------------------------------------------------------------
    def _motor(self, prefix):
        """The view state of the motor at entity ``prefix``; its static content logged when first seen."""
        view = self._motors.get(prefix)
        if view is not None:
            return view
        view = self._motors[prefix] = _MotorView()
        o = f"{prefix}/" if prefix else ""
        for series in (s for group in SERIES.values() for s in group):
            self.rec.log(o + series.entity, rr.SeriesLines(names=series.name, colors=[series.color], widths=1.5),
                         static=True)
        self.rec.log(f"/{o}wave3d", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        ring = np.c_[self.radius * np.cos(self.theta), self.radius * np.sin(self.theta), np.zeros_like(self.theta)]
        self.rec.log(
            f"/{o}wave3d/rest",
            rr.LineStrips3D([ring, ring + [0.0, 0.0, self.rotor_offset]], colors=[(90, 90, 90)], radii=0.00012),
            static=True,
        )
        return view

    def groups(self):
        """The blueprint's groups for what was seen (:func:`blueprint`): one per joint (the joint bridge's, when
        its status was seen) with its motor's views, one per motor without a joint; None for one motor alone."""
        motors = [p for p in self._motors if p]
        if not motors and not self.joints:
            return None
        bridged = {j: m for j, m in self.joints.items() if m}  # the bridge's joints (a command may name others)
        out, used = [], set()
        for joint, motor in (bridged or self.joints).items():
            prefix = f"motors/{motor}" if f"motors/{motor}" in self._motors else None
            out.append((joint, prefix, joint))
            used.add(prefix)
        return out + [(p.split("/", 1)[1], p, None) for p in motors if p not in used]

    # --- time --------------------------------------------------------------------------------------
    def _set_time(self, ns: int):
        self.rec.set_time(TIME, duration=np.timedelta64(ns - self.t0, "ns"))
        self.rec.set_time(STAMP, timestamp=np.datetime64(ns, "ns"))

    # --- messages ----------------------------------------------------------------------------------
    def add(self, type_name: str, msg, fallback_ns: int, topic: str | None = None):
        stamp = _stamp_ns(msg)
        ns = stamp if stamp is not None else int(fallback_ns)
        if self.t0 is None:
            self.t0 = ns
        self.counts[type_name] = self.counts.get(type_name, 0) + 1
        if type_name == JOINT_STATE:
            self._joint_states(msg, ns, topic or "")
            return
        prefix = motor_of(topic)
        view = self._motor(prefix)
        o = f"{prefix}/" if prefix else ""
        for series in SERIES.get(type_name, ()):
            self._scalar(o + series.entity, ns, float(series.get(msg)))
        if type_name == "twm_msgs/msg/MotorState":
            self._wave(msg, ns, o, view)
        elif type_name == "twm_msgs/msg/DriverStatus":
            self._driver_events(msg, ns, o, view)
        elif type_name == "diagnostic_msgs/msg/DiagnosticArray":
            if topic == JOINT_STATUS_TOPIC:
                self._joint_status(msg, ns)
            else:
                self._diagnostics(msg, ns)
        elif type_name == "std_msgs/msg/String":  # the scenario runner's events (JSON with a "text")
            try:
                text = json.loads(msg.data).get("text") or msg.data
            except (ValueError, AttributeError):
                text = msg.data
            self._set_time(ns)
            self.rec.log("/log/scenario", rr.TextLog(f"scenario: {text}", level="INFO"))

    def _scalar(self, entity, ns, value):
        if math.isfinite(value):
            times, values = self._columns.setdefault(entity, ([], []))
            times.append(ns)
            values.append(value)

    def _driver_events(self, msg, ns, o, view):
        name = msg.state_name or STATE_NAMES.get(msg.state, str(msg.state))
        faults = tuple(msg.active_faults)
        who = f"driver {o.split('/')[1]}" if o else "driver"
        if name != view.state:
            self._set_time(ns)
            self.rec.log(f"/{o}driver_state/state", rr.StateChange(state=name))
            level = "WARN" if name in ("fault", "pullout_recovery", "derated", "timeout") else "INFO"
            self.rec.log("/log/driver", rr.TextLog(f"{who}: {view.state or 'start'} -> {name}", level=level))
            view.state = name
        if faults != view.faults:
            if faults or view.faults:
                self._set_time(ns)
                text = f"{who} faults: " + (", ".join(faults) if faults else "cleared")
                self.rec.log("/log/driver", rr.TextLog(text, level="ERROR" if faults else "INFO"))
            view.faults = faults

    def _joint_states(self, msg, ns, topic):
        leaf = topic.rsplit("/", 1)[-1]
        for i, joint in enumerate(msg.name):
            self.joints.setdefault(joint, "")
            for field in JOINT_FIELDS:
                values = getattr(msg, field)
                if i >= len(values):
                    continue
                entity = f"/joints/{joint}/{field}/{leaf}"
                if entity not in self._joint_lines:
                    self._joint_lines.add(entity)
                    name, color = JOINT_LINES.get(leaf, (leaf, PURPLE))
                    self.rec.log(entity, rr.SeriesLines(names=name, colors=[color], widths=1.5), static=True)
                self._scalar(entity, ns, float(values[i]))

    def _joint_status(self, msg, ns):
        for status in msg.status:
            joint = status.name
            if not self.joints.get(joint):
                self.joints[joint] = status.hardware_id  # the joint bridge names the motor there
            state = next((kv.value for kv in status.values if kv.key == "state"), status.message)
            if self._joint_state.get(joint) != state:
                self._set_time(ns)
                self.rec.log(f"/joints/{joint}/status", rr.StateChange(state=state))
                self.rec.log("/log/joints", rr.TextLog(
                    f"{joint}: {self._joint_state.get(joint, 'start')} -> {state}: {status.message}",
                    level=_level(status.level)))
                self._joint_state[joint] = state

    def _diagnostics(self, msg, ns):
        for status in msg.status:
            key = (_level(status.level), status.message)
            if self._last_diag.get(status.name) != key:
                self._last_diag[status.name] = key
                self._set_time(ns)
                self.rec.log("/log/diagnostics", rr.TextLog(f"{status.name}: {status.message}", level=key[0]))

    def wave_shape(self, modal, amplitude, phase):
        """Displacement w(θ) [m, not exaggerated] on the ring's θ grid (see the module docstring)."""
        zc = complex(modal[0], modal[1])
        zs = complex(modal[2], modal[3])
        shape = zc * self._cos + zs * self._sin
        peak = float(np.max(np.abs(shape)))
        if peak <= 0.0 or not math.isfinite(peak) or not math.isfinite(amplitude):
            return np.zeros_like(self.theta)
        return amplitude * np.real(shape * np.exp(1j * phase)) / peak

    def _wave(self, msg, ns, o, view):
        if self.wave_period_ns is None:
            return
        if view.frame_ns is not None and ns - view.frame_ns < self.wave_period_ns:
            return
        view.frame_ns = ns
        phase = view.frames * self.phase_step
        view.frames += 1
        r, th = self.radius, self.theta
        cap = 0.5 * r  # a diverging model must not wreck the view
        ws = np.clip(self.exaggeration * self.wave_shape(msg.stator_modal, msg.stator_amplitude, phase), -cap, cap)
        wr = np.clip(self.exaggeration * self.wave_shape(msg.rotor_modal, msg.rotor_amplitude, phase), -cap, cap)
        stator = np.c_[r * np.cos(th), r * np.sin(th), ws]
        rotor = np.c_[r * np.cos(th), r * np.sin(th), self.rotor_offset + wr]
        marks_angle = msg.position + np.arange(6) * (2 * np.pi / 6)
        marks = np.c_[r * np.cos(marks_angle), r * np.sin(marks_angle), np.full(6, self.rotor_offset + 0.0008)]
        self._set_time(ns)
        self.rec.log(f"/{o}wave3d/stator", rr.LineStrips3D([stator], colors=[(70, 150, 255)], radii=0.0004))
        self.rec.log(f"/{o}wave3d/rotor", rr.LineStrips3D([rotor], colors=[(255, 150, 40)], radii=0.0004))
        self.rec.log(f"/{o}wave3d/rotor_marks", rr.Points3D(marks, colors=[(255, 220, 120)], radii=0.0012))

    # --- sending -----------------------------------------------------------------------------------
    def flush(self):
        """Send the batched scalar series as columns."""
        for entity, (times, values) in self._columns.items():
            if not times:
                continue
            t = np.asarray(times, dtype=np.int64)
            self.rec.send_columns(
                entity,
                indexes=[
                    rr.TimeColumn(TIME, duration=(t - self.t0).astype("timedelta64[ns]")),
                    rr.TimeColumn(STAMP, timestamp=t.astype("datetime64[ns]")),
                ],
                columns=rr.Scalars.columns(scalars=np.asarray(values, dtype=np.float64)),
            )
            times.clear()
            values.clear()


# --------------------------------------------------------------------------------------------------
# offline: bag -> .rrd
# --------------------------------------------------------------------------------------------------
def convert(bag_path, rrd_path, *, application_id="twm", progress=None, **logger_options) -> dict:
    """Convert a bag to a Rerun recording file (with the blueprint); returns message counts per type.

    ``progress(done, total)`` is called now and then with message counts.
    """
    from twm_tools.bag_reader import Bag, BagError

    with Bag(bag_path) as bag:
        problems = bag.verify()  # refuse a damaged file before anything is written
        if problems:
            raise BagError(problems[0])
        preset = bag.custom_data.get("preset")
        rec = rr.RecordingStream(application_id, recording_id=f"twm-{bag.path.name}")
        rec.save(str(rrd_path), default_blueprint=blueprint(logger_options.get("exaggeration", 2000.0)))
        logger = RerunLogger(rec, preset=preset, **logger_options)
        wanted = [t.name for t in bag.topics.values() if viewed(t.name, t.type)]
        total = sum(bag.topics[t].message_count for t in wanted)
        done = 0
        for raw, msg in bag.decoded(wanted):
            logger.add(raw.type, msg, raw.log_time, raw.topic)
            done += 1
            if progress is not None and done % 2000 == 0:
                progress(done, total)
        logger.flush()
        groups = logger.groups()
        if groups:  # several motors or a robot's joints: their layout
            rec.send_blueprint(blueprint(logger_options.get("exaggeration", 2000.0), groups))
        if progress is not None:
            progress(done, total)
        rec.flush()
        rec.disconnect()
    return logger.counts


_EVENT_TYPES = {
    "twm_msgs/msg/MotorState", "twm_msgs/msg/DriverStatus", "diagnostic_msgs/msg/DiagnosticArray", "std_msgs/msg/String",
}


def read_rrd(rrd_path) -> dict[str, int]:
    """Rows per entity path in an ``.rrd`` (temporal data only), read back with ``rerun.chunk.RrdReader``."""
    from rerun.chunk import RrdReader

    rows: dict[str, int] = {}
    for chunk in RrdReader(str(rrd_path)).stream():
        if chunk.is_static:
            continue
        rows[chunk.entity_path] = rows.get(chunk.entity_path, 0) + chunk.num_rows
    return rows


def _free_port() -> int:
    import socket

    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _viewer_executable() -> str:
    import os
    import shutil
    import sys

    exe = shutil.which("rerun", path=os.path.dirname(sys.executable)) or shutil.which("rerun")
    if exe is None:
        raise FileNotFoundError("the rerun viewer executable (part of rerun-sdk) is not installed")
    return exe


def screenshot_cli(rrd_path, png_path, *, window_size="1280x720", timeout=180.0):
    """``rerun --headless FILE.rrd --window-size ... --screenshot-to PNG``: the viewer's own one-shot screenshot.

    It is taken at the first paint after the file is read, so views that compute their plots
    asynchronously may still show their loading state; ``screenshot`` waits for them. Raises on failure.
    """
    import os
    import subprocess
    import tempfile

    env = dict(os.environ)
    env.setdefault("RUST_LOG", "error")  # no log toasts over the views
    if not env.get("XDG_RUNTIME_DIR"):
        env["XDG_RUNTIME_DIR"] = tempfile.mkdtemp(prefix="twm-rerun-xdg-")
    proc = subprocess.run(
        [_viewer_executable(), "--headless", str(rrd_path), "--window-size", window_size, "--screenshot-to", str(png_path)],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=timeout, env=env,
    )
    if proc.returncode != 0 or not os.path.isfile(png_path):
        raise RuntimeError(f"rerun --headless --screenshot-to failed (exit {proc.returncode}):\n{proc.stdout[-3000:]}")
    return proc


def screenshot(rrd_path, png_path, *, at: float | None = None, settle: float = 1.5, timeout: float = 60.0):
    """Open ``rrd_path`` in a headless Rerun viewer, wait until it has loaded and drawn, save ``png_path``.

    Uses the viewer's control API (``rerun.experimental.ViewerClient``): the viewer runs headless (a
    software Vulkan rasterizer is enough: Debian ``mesa-vulkan-drivers``) on a free local port and quits
    afterwards. ``at``: put the time cursor there first (seconds on the ``time`` timeline; default: the end).
    ``settle`` seconds are left for the views to compute their plots.
    """
    import os
    import time

    from rerun.experimental import ViewerClient

    os.environ.setdefault("RUST_LOG", "error")
    if not os.environ.get("XDG_RUNTIME_DIR"):  # the viewer wants one (wayland/x11 probing); a private one will do
        import tempfile

        os.environ["XDG_RUNTIME_DIR"] = tempfile.mkdtemp(prefix="twm-rerun-xdg-")
    viewer = ViewerClient.spawn(
        headless=True, port=_free_port(), hide_welcome_screen=True, executable_path=_viewer_executable()
    )
    try:
        viewer.open(os.path.abspath(rrd_path))
        deadline = time.monotonic() + timeout
        while viewer.get_state().loading:
            if time.monotonic() > deadline:
                raise TimeoutError(f"the viewer did not finish loading {rrd_path} within {timeout} s")
            time.sleep(0.1)
        if at is not None:
            viewer.set_time(TIME, duration=float(at), play_state="paused")
        time.sleep(settle)
        viewer.save_screenshot(os.path.abspath(png_path))
    finally:
        viewer.quit()
    if not os.path.isfile(png_path):
        raise RuntimeError(f"the headless viewer wrote no screenshot to {png_path}")
    return png_path


# --------------------------------------------------------------------------------------------------
# live: a node that logs what it hears to a viewer
# --------------------------------------------------------------------------------------------------
class LiveView:
    """Subscribe to twm's topics on ``node`` and log them to ``rec`` as they arrive (scalar series are sent
    in batches every ``flush_period`` s). The time origin is the first stamp heard."""

    def __init__(self, node, rec: rr.RecordingStream, *, preset: str | None = None, flush_period: float = 0.2,
                 discovery_period: float = 0.5, **logger_options):
        from twm_tools.recorder import TWM_TOPICS_REGEX

        self.node = node
        self.rec = rec
        self.exaggeration = logger_options.get("exaggeration", 2000.0)
        self.logger = RerunLogger(rec, preset=preset, **logger_options)
        self._groups = None
        self._regex = re.compile(TWM_TOPICS_REGEX)
        self._subs = {}
        self._lock = threading.Lock()
        self._discover()
        self._timers = [
            node.create_timer(discovery_period, self._discover),
            node.create_timer(flush_period, self.flush),
        ]

    @property
    def counts(self):
        return dict(self.logger.counts)

    def _discover(self):
        for name, types in self.node.get_topic_names_and_types():
            if name in self._subs or not types or not self._regex.search(name):
                continue
            type_name = ros_types.normalize(types[0])
            if not viewed(name, type_name):
                self._subs[name] = None
                continue
            cls = ros_types.message_class(type_name)
            self._subs[name] = self.node.create_subscription(
                cls, name, lambda msg, t=type_name, topic=name: self._on_message(t, msg, topic), 100
            )

    def _on_message(self, type_name, msg, topic):
        with self._lock:
            self.logger.add(type_name, msg, self.node.get_clock().now().nanoseconds, topic)

    def flush(self):
        """Send what is batched, and the layout again when more motors or joints have turned up."""
        with self._lock:
            self.logger.flush()
            groups = self.logger.groups()
            if groups != self._groups:
                self._groups = groups
                self.rec.send_blueprint(blueprint(self.exaggeration, groups))

    def close(self):
        for timer in self._timers:
            self.node.destroy_timer(timer)
        for sub in self._subs.values():
            if sub is not None:
                self.node.destroy_subscription(sub)
        self._subs.clear()
        self.flush()
