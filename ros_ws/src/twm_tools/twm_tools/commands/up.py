"""``twm up [ROBOT.yaml]``: the emulated motors and drivers (and a robot's joint bridge) up for your own nodes."""

import argparse
import dataclasses
import os
import pathlib
import re
import signal
import sys
import threading
import time

UP_HELP = """\
Bring up emulated USR60 motors with their drivers for your own nodes, until Ctrl-C: the composed plant
twm_plant (every motor and driver in one process) and, with a robot file (robots/<name>/robot.yaml), the joint
bridge twm_joint, which speaks ros2_control's JointStateTopicSystem contract (JointState commands and states)
for the robot's joints and loads the motors with the arm's gravity and inertia. Without a robot: one motor in
/twm (or --motors), driven by DriverCommands.

Real time by default (wall clock, stamps in wall time). --sim-time: lockstep on /clock, the plant owns the
clock and each 10 ms tick waits for your side's answer stamped at it (your nodes use use_sim_time): the same
inputs give the same run, bit for bit. Prints the topics to use and how to record them."""

#: [s, wall] in lockstep the plant waits this long for its upstream (your controller, or the bridge waiting for it)
LOCKSTEP_WAIT = 3600.0


def register(subparsers):
    parser = subparsers.add_parser(
        "up", help="bring up emulated motors (and a robot's joints) for your own nodes; Ctrl-C stops",
        description=UP_HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("robot", nargs="?", help="robot file (e.g. robots/two_joint_arm/robot.yaml)")
    parser.add_argument("--motors", help="without a robot: N motors (m1..mN) or names a,b,...; each in /twm/<name>/ "
                                         "(default: one motor in /twm)")
    parser.add_argument("--sim-time", action="store_true", help="lockstep on /clock (default: the wall clock)")
    parser.add_argument("--set", action="append", default=[], metavar="NODE.PARAM=VALUE",
                        help="a start parameter of every motor, e.g. driver.encoder=true or model.ambient_temperature=30")
    parser.add_argument("--domain-id", type=int, help="ROS domain (default: yours, $ROS_DOMAIN_ID)")
    parser.add_argument("--logs", help="directory for the nodes' logs (default: runs/up-<name>-<timestamp>)")
    parser.add_argument("--duration", type=float, default=0.0, help="stop after this many seconds (0: at Ctrl-C)")
    parser.set_defaults(func=run)
    return parser


@dataclasses.dataclass
class Plan:
    """What to start: the plant's parameters (``plant``: every node of its process; ``sections``: by node
    name), the bridge's (None without a robot), the motors' namespaces and the (preset, rotor, ideal) maps."""

    name: str
    namespaces: list
    plant: dict
    sections: dict
    bridge: dict | None
    maps: set
    robot: object = None


def motor_names(text):
    """--motors: a count (m1..mN) or names separated by commas."""
    if text is None:
        return [""]
    if text.isdigit():
        if int(text) < 1:
            raise ValueError("--motors: at least one")
        return [f"m{k}" for k in range(1, int(text) + 1)] if int(text) > 1 else [""]
    names = [n.strip() for n in text.split(",")]
    if not all(re.fullmatch(r"[A-Za-z][A-Za-z0-9_]*", n) for n in names) or len(set(names)) != len(names):
        raise ValueError(f"--motors {text!r}: a count or distinct names (letters, digits, _)")
    return names


def plan(robot_path=None, motors=None, sim_time=False, overrides=()):
    """The :class:`Plan` for a robot file (a :class:`twm_joint.core.robot.RobotError` if it makes no robot) or
    for motors alone; ``overrides``: --set items for every motor. Raises ValueError for bad arguments."""
    from twm_tools.commands.run import parse_overrides
    from twm_tools.scenario import run_parameters

    model_extra, driver_extra = parse_overrides(overrides)
    sections, robot = {}, None
    if robot_path is not None:
        from twm_joint.core import robot as robot_file

        if motors is not None:
            raise ValueError("--motors is for motors without a robot (a robot file names its motors)")
        robot = robot_file.load(robot_path)
        names, name = robot.motors, robot.name
        per_motor = {j.motor: robot.motor_parameters(j) for j in robot.joints}
    else:
        names = motor_names(motors)
        name = "motor" if names == [""] else "motors"
        per_motor = {m: ({}, {}) for m in names}
    maps = set()
    for m, (model, driver) in per_motor.items():
        model, driver = run_parameters(model, driver, model_extra, driver_extra)
        if robot is not None and robot.arm is not None and sim_time:
            model["shaft_load_sync"] = True  # the arm's load of tick t acts from t on
        prefix = f"/twm/{m}" if m else "/twm"
        sections[f"{prefix}/twm_model"], sections[f"{prefix}/twm_driver"] = model, driver
        maps.add((model["preset"], model.get("rotor", ""), bool(model.get("ideal_wave", False))))
    plant = {"motors": names, "mode": "lockstep" if sim_time else "realtime"}
    if sim_time:
        plant["sync_timeout"] = LOCKSTEP_WAIT
    bridge = None
    if robot is not None:
        bridge = {"robot": str(pathlib.Path(robot_path).resolve()), "lockstep": sim_time, "use_sim_time": sim_time}
    return Plan(name, [f"/twm/{m}" if m else "/twm" for m in names], plant, sections, bridge, maps, robot)


def ensure_maps(maps):
    """Load each motor's operating-point map, building it (minutes, once; then cached) if it is not cached."""
    from twm_model.physics.realtime import opmap
    from twm_model.physics.realtime.map_cache import cache_dir
    from twm_model.physics.structure.presets import load_preset

    for preset, rotor, ideal in sorted(maps):
        key = load_preset(preset, rotor or None).rotor.key
        started = time.monotonic()
        built = []

        def progress(done, total, _name=f"{preset}:{key}"):
            if not built:
                print(f"Building the operating-point map {_name} (minutes, once; cached in {cache_dir()})", flush=True)
            built.append(done)
            print(f"  slice {done}/{total} ({time.monotonic() - started:.0f} s)", flush=True)

        opmap.load_or_build(preset, key, ideal=ideal, progress=progress)
        if built:
            print(f"Map {preset}:{key} built in {time.monotonic() - started:.0f} s", flush=True)


def describe(p: Plan, domain_id, logs):
    """The text printed once everything is up: the topics to use, time, how to record."""
    lines = []
    how = ("lockstep on /clock: each 10 ms tick waits for your answer stamped at it; use use_sim_time"
           if p.plant["mode"] == "lockstep" else "real time (wall clock)")
    if p.robot is not None:
        b = p.robot.bridge
        joints = ", ".join(f"{j.name} ({j.command_interface})" for j in p.robot.joints)
        lines += [f"twm up: robot {p.name}, joints {joints}; {how}; ROS domain {domain_id}",
                  "Your controller (ros2_control's JointStateTopicSystem contract, sensor_msgs/JointState):",
                  f"  {b.joint_commands_topic:<24} commands in: joint names with positions and/or velocities",
                  f"  {b.joint_states_topic:<24} states out: position, velocity (encoder), effort (at the joint)",
                  f"  {'/twm/joints/status':<24} each joint's status (diagnostic_msgs/DiagnosticArray, every tick)",
                  f"  {'/twm/joints/ground_truth':<24} the model's true joint states;  /twm/joints/setpoint: targets",
                  f"  {'/twm/joints/enable':<24} std_srvs/SetBool: drives on/off"]
        extra = [b.joint_states_topic, b.joint_commands_topic]
    else:
        lines += [f"twm up: {len(p.namespaces)} motor(s); {how}; ROS domain {domain_id}",
                  "Your controller, per motor NS (twm_msgs): NS/driver_command in (DriverCommand); out: "
                  "NS/driver_status, NS/joint_states, NS/motor_state (ground truth)"]
        extra = []
    lines.append(f"Motors: {', '.join(p.namespaces)} (each: driver_command, driver_status, joint_states, motor_state, "
                 "temperature; set_load, inject_fault, reset)")
    regex = "|".join(["^/twm/", "^/diagnostics$", *(f"^{re.escape(t)}$" for t in extra)])
    sim = " --use-sim-time --time-source header" if p.plant["mode"] == "lockstep" else ""
    lines += [f"Record:    twm record -o runs/{p.name} --regex '{regex}'{sim}",
              "View live: twm view --live",
              f"Logs:      {logs}",
              "Ctrl-C stops everything."]
    return "\n".join(lines)


def run(args):
    from twm_tools.graph import Graph, GraphError

    try:
        p = plan(args.robot, args.motors, args.sim_time, args.set)
    except ValueError as exc:  # RobotError too
        sys.stderr.write(f"twm up: {exc}\n")
        return 2
    ensure_maps(p.maps)
    logs = pathlib.Path(args.logs or f"runs/up-{p.name}-{time.strftime('%Y%m%d-%H%M%S')}")
    domain_id = args.domain_id if args.domain_id is not None else int(os.environ.get("ROS_DOMAIN_ID", "0") or 0)
    stop = threading.Event()
    previous = {sig: signal.signal(sig, lambda *_: stop.set()) for sig in (signal.SIGINT, signal.SIGTERM)}
    graph = Graph(logs, domain_id=domain_id, name="twm_up")
    code = 0
    try:
        graph.start("plant", "twm_plant", "twm_tools", p.plant, sections=p.sections)
        if p.bridge is not None:
            graph.start("joint", "twm_joint", "twm_joint", p.bridge)
        node = graph.node
        outputs = [f"{ns}/driver_status" for ns in p.namespaces]
        if p.robot is not None:
            outputs.append(p.robot.bridge.joint_states_topic)
        graph.spin_until(lambda: stop.is_set() or all(node.count_publishers(t) for t in outputs),
                         "the motors (and the bridge) on the graph", timeout=300.0)
        if not stop.is_set():
            print(describe(p, domain_id, logs), flush=True)
        deadline = time.monotonic() + args.duration if args.duration > 0 else None
        while not stop.is_set() and (deadline is None or time.monotonic() < deadline):
            graph.check()
            graph.executor.spin_once(timeout_sec=0.1)
    except GraphError as exc:
        sys.stderr.write(f"twm up: {exc}\n")
        code = 1
    finally:
        codes = graph.close()
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    bad = {name: c for name, c in codes.items() if c not in (0, -signal.SIGINT)}
    print(f"Stopped {', '.join(codes)}" + (f" (exit codes {bad})" if bad else ""), flush=True)
    return code or (1 if bad else 0)
