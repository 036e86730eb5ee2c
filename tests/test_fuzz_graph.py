"""Fuzz of the real graph: twm_model and twm_driver processes (real time, FastDDS) under > 10,000 random good
and bad messages, service calls and parameter sets from this process.

Paced by the model: per MotorState heard, two DriverCommands, two DriveCommands and two load_torque values
go out, and every fifth one a SetLoad, InjectFault or set_parameters call (model or driver). Each message's
verdict is known here from the declarations (twm_model.interface, twm_driver_emu.interface); each call's from
its answer. At the end both processes must be alive, the counts on /diagnostics must account for every
message (taken + refused + lost = sent; refused <= sent bad <= refused + lost) and every call, and no
published MotorState, DriverStatus or ElectricalFeedback field may be NaN or infinite but those the message
files declare NaN-able. The figures are printed and recorded (record_property).
"""

import os
import random

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from fuzz_values import SPECIAL, nan_able, non_finite
from rcl_interfaces.srv import SetParameters
from rclpy.parameter import Parameter
from std_msgs.msg import Float64

from twm_driver_emu.driver import load_config
from twm_driver_emu.driver.settings import SETTINGS
from twm_driver_emu.interface import DRIVER_COMMAND
from twm_interface import Refused
from twm_model.interface import LOAD_TORQUE
from twm_model.interface import PARAMETERS as MODEL_PARAMETERS
from twm_model.physics.structure.presets import load_preset
from twm_model.runtime import drive_from_command
from twm_msgs.msg import DriveCommand, DriverCommand, DriverStatus, ElectricalFeedback, MotorState
from twm_msgs.srv import InjectFault, SetLoad
from twm_tools.graph import Graph

pytestmark = [pytest.mark.ros, pytest.mark.timeout(600)]

NS = "/twm"
TARGET = 10_000  # messages and calls
NAN_ABLE = {MotorState: nan_able("twm_msgs/msg/MotorState"), DriverStatus: nan_able("twm_msgs/msg/DriverStatus"),
            ElectricalFeedback: nan_able("twm_msgs/msg/ElectricalFeedback")}


def _float(rng, low, high):
    return rng.choice(SPECIAL[:8]) if rng.random() < 0.3 else rng.uniform(low, high)


def _driver_command(rng, band):
    c = DriverCommand(enable=rng.random() < 0.8, direction=rng.choice([-1, 0, 1, 1, 5, -100]),
                      speed_setpoint=float(_float(rng, 0.0, 30.0)), tracking_mode=rng.choice([0, 1, 2, 7]),
                      speed_mode=rng.choice([0, 0, 1, 2, 3, 9]), fixed_frequency=float(_float(rng, *band)))
    try:
        for name in ("enable", "direction", "speed_setpoint", "tracking_mode", "speed_mode"):
            DRIVER_COMMAND.check(name, getattr(c, name))
        DRIVER_COMMAND["fixed_frequency"].within(*band).check(c.fixed_frequency)
    except Refused:
        return c, True
    return c, False


def _drive_command(rng, band):
    c = DriveCommand(enable=rng.random() < 0.7, amplitude_a=float(_float(rng, 0.0, 150.0)),
                     amplitude_b=float(_float(rng, 0.0, 150.0)), frequency=float(_float(rng, *band)),
                     phase_b=float(_float(rng, -3.0, 3.0)))
    try:
        drive_from_command(c.enable, c.amplitude_a, c.amplitude_b, c.frequency, c.phase_b, band)
    except Refused:
        return c, True
    return c, False


def _counts(statuses, name):
    """The input counts of the newest status named ``name``: {key: int}."""
    for status in reversed(statuses):
        if status.name == name:
            return {kv.key: int(kv.value) for kv in status.values
                    if kv.key.endswith(("_taken", "_refused", "_lost"))}
    return {}


def test_nodes_survive_random_good_and_bad_input_and_count_every_refusal(tmp_path, record_property):
    rng = random.Random(20240611)
    model_band = load_preset("usr60").drive_band
    driver_band = load_config("usr60", "").frequency.band_hz
    g = Graph(tmp_path, domain_id=int(os.environ["ROS_DOMAIN_ID"]), name="fuzz_peer", namespace=NS)
    sent = dict.fromkeys(("driver_command", "drive_command", "load_torque"), 0)
    bad = dict(sent)
    calls = {k: [0, 0] for k in ("set_load", "inject_fault", "model_parameters", "driver_parameters")}  # ok, refused
    found, heard, diagnostics, futures = [], [0], [], []
    try:
        node = g.node
        pubs = {"driver_command": node.create_publisher(DriverCommand, "driver_command", 10),
                "drive_command": node.create_publisher(DriveCommand, "drive_command", 10),
                "load_torque": node.create_publisher(Float64, "load_torque", 10)}
        clients = {"set_load": node.create_client(SetLoad, "set_load"),
                   "inject_fault": node.create_client(InjectFault, "inject_fault"),
                   "model_parameters": node.create_client(SetParameters, f"{NS}/twm_model/set_parameters"),
                   "driver_parameters": node.create_client(SetParameters, f"{NS}/twm_driver/set_parameters")}
        node.create_subscription(DiagnosticArray, "/diagnostics", lambda m: diagnostics.extend(m.status), 1000)

        def call(kind):
            if kind == "set_load":
                request = SetLoad.Request(constant_torque=float(_float(rng, -0.2, 0.2)),
                                          viscous=float(_float(rng, 0.0, 0.01)), use_topic=rng.random() < 0.5)
            elif kind == "inject_fault":
                request = InjectFault.Request(fault=rng.choice([0, 1, 2, 3, 4, 9]), active=rng.random() < 0.5,
                                              magnitude=float(_float(rng, 0.0, 1.0)))
            else:
                fields = ([f for f in MODEL_PARAMETERS if f.kind == "float"] if kind == "model_parameters"
                          else [f for f in SETTINGS if f.kind == "float"])
                f = rng.choice(fields)
                value = float(_float(rng, f.low if f.low is not None else -10.0, f.high if f.high is not None else 10.0))
                request = SetParameters.Request(parameters=[Parameter(f.name, value=value).to_parameter_msg()])
            futures.append((kind, clients[kind].call_async(request)))

        def on_state(msg):
            heard[0] += 1
            found.extend(non_finite(msg, NAN_ABLE[MotorState] | {"header"}))
            if sum(sent.values()) + len(futures) >= TARGET:
                return
            for _ in range(2):
                for kind, make, band in (("driver_command", _driver_command, driver_band),
                                         ("drive_command", _drive_command, model_band)):
                    msg_out, is_bad = make(rng, band)
                    pubs[kind].publish(msg_out)
                    sent[kind] += 1
                    bad[kind] += is_bad
                value = float(_float(rng, -0.3, 0.3))
                pubs["load_torque"].publish(Float64(data=value))
                sent["load_torque"] += 1
                try:
                    LOAD_TORQUE.check("data", value)
                except Refused:
                    bad["load_torque"] += 1
            if heard[0] % 5 == 0:
                call(rng.choice(list(calls)))

        for kind, topic in ((DriverStatus, "driver_status"), (ElectricalFeedback, "electrical_feedback")):
            node.create_subscription(kind, topic, lambda m, k=kind: found.extend(non_finite(m, NAN_ABLE[k] | {"header"})),
                                     100)
        g.start("twm_driver", "twm_driver", "twm_driver_emu", {})
        g.start("twm_model", "twm_model", "twm_model", {"mode": "realtime", "command_timeout": 0.0})
        g.spin_until(lambda: all(p.get_subscription_count() > 0 for p in pubs.values())
                     and all(c.service_is_ready() for c in clients.values()), "the nodes on the graph", 300.0)
        node.create_subscription(MotorState, "motor_state", on_state, 100)
        g.spin_until(lambda: sum(sent.values()) + len(futures) >= TARGET, f"{TARGET} messages and calls", 150.0)
        g.spin_until(lambda: all(f.done() for _, f in futures), "the answers of every call", 60.0)
        for kind, future in futures:
            r = future.result()
            ok = r.success if hasattr(r, "success") else all(x.successful for x in r.results)
            calls[kind][0 if ok else 1] += 1
        sentinel = DriverCommand(direction=5)  # refused: the driver reports its counts with it
        pubs["driver_command"].publish(sentinel)
        sent["driver_command"] += 1
        bad["driver_command"] += 1

        def settled():  # every count asserted below has reached the newest diagnostics of its node (the model
            # also takes the driver's DriveCommands: its drive_command counts are more than this process sent)
            m, d = _counts(diagnostics, "twm_model: motor"), _counts(diagnostics, "twm_driver: inputs")
            total = lambda c, kind: sum(c.get(f"{kind}_{k}", 0) for k in ("taken", "refused", "lost"))  # noqa: E731
            return (total(m, "load_torque") == sent["load_torque"] and total(d, "driver_command") == sent["driver_command"]
                    and bad["drive_command"] <= m.get("drive_command_refused", 0) + m.get("drive_command_lost", 0)
                    and (m.get("set_load_taken"), m.get("set_load_refused")) == tuple(calls["set_load"])
                    and (d.get("inject_fault_taken"), d.get("inject_fault_refused")) == tuple(calls["inject_fault"])
                    and m.get("parameters_refused") == calls["model_parameters"][1]
                    and (d.get("parameters_taken"), d.get("parameters_refused")) == tuple(calls["driver_parameters"]))

        g.spin_until(settled, "the nodes' counts of everything sent", 60.0)
        alive = [p.alive() for p in g.procs]
        m, d = _counts(diagnostics, "twm_model: motor"), _counts(diagnostics, "twm_driver: inputs")
    finally:
        g.close()
    figures = {"messages_sent": sum(sent.values()), "calls": sum(map(sum, calls.values())),
               "sent_bad": sum(bad.values()), "calls_refused": sum(c[1] for c in calls.values()),
               "rejected_counted": m["drive_command_refused"] + m["load_torque_refused"] + d["driver_command_refused"]
               + m["set_load_refused"] + d["inject_fault_refused"] + m["parameters_refused"] + d["parameters_refused"],
               "lost_counted": m["drive_command_lost"] + m["load_torque_lost"] + d["driver_command_lost"],
               "crashes": alive.count(False), "nan_inf_found": len(found)}
    print("graph fuzz:", figures, "per input sent/bad:", sent, bad, "calls ok/refused:", calls)
    for k, v in figures.items():
        record_property(k, v)
    assert figures["messages_sent"] + figures["calls"] >= TARGET
    assert figures["crashes"] == 0
    assert not found, found[:10]
    for who, counts, kind in ((m, m, "load_torque"), (d, d, "driver_command")):
        assert counts[f"{kind}_taken"] + counts[f"{kind}_refused"] + counts[f"{kind}_lost"] == sent[kind], who
    for counts, kind in ((m, "load_torque"), (d, "driver_command"), (m, "drive_command")):
        assert counts[f"{kind}_refused"] <= bad[kind] <= counts[f"{kind}_refused"] + counts[f"{kind}_lost"], kind
    assert (m["set_load_taken"], m["set_load_refused"]) == tuple(calls["set_load"])
    assert (d["inject_fault_taken"], d["inject_fault_refused"]) == tuple(calls["inject_fault"])
    assert m["parameters_refused"] == calls["model_parameters"][1]
    assert (d["parameters_taken"], d["parameters_refused"]) == tuple(calls["driver_parameters"])
