"""Test helper: the twm_model node and the twm_driver node as separate processes, stepped in lockstep.

The model runs in ``mode: stepping`` (it owns /clock), the driver with ``use_sim_time`` and ``command_sync``;
this process is the upstream of docs/DESIGN.md "Time and lockstep": on each /clock tick t it first makes
the synchronous changes due at t (service calls, parameter sets), then publishes the DriverCommand stamped
t. It records what both nodes publish, keyed by stamp. Everything waits for the graph, never for a fixed time.
"""

import math
from dataclasses import dataclass, field

from rosgraph_msgs.msg import Clock

from twm_msgs.msg import DriveCommand, DriverCommand, DriverStatus, ElectricalFeedback, MotorState
from twm_msgs.srv import InjectFault, SetLoad
from twm_tools.graph import Graph as NodeGraph
from twm_tools.graph import GraphError

NS = "/twm"
SYNC_TIMEOUT = 120.0  # s wall
DISCOVERY_TIMEOUT = 900.0  # s wall: includes building the model's operating-point map on first use (cached)


def _ns(stamp):
    return stamp.sec * 1_000_000_000 + stamp.nanosec


@dataclass
class Sample:
    """What was seen at one step t [s]."""

    t: float
    state: MotorState = None
    feedback: ElectricalFeedback = None
    status: DriverStatus = None
    drive: DriveCommand = None


@dataclass
class Graph:
    model_params: dict = field(default_factory=dict)
    driver_params: dict = field(default_factory=dict)
    log_dir: str = "."

    def __post_init__(self):
        self.closed = False
        self.samples = {}  # stamp ns -> Sample
        self.clock_ns = -1
        self.done_ns = -1  # the last tick the upstream has answered
        self.command = DriverCommand()
        # the suite's own domain (conftest): its tests never share it
        import os

        self.graph = NodeGraph(self.log_dir, domain_id=int(os.environ["ROS_DOMAIN_ID"]), name="driver_model_test",
                               namespace=NS)
        self.node, self.executor = self.graph.node, self.graph.executor
        n = self.node
        n.create_subscription(Clock, "/clock", self._on_clock, 100)
        n.create_subscription(MotorState, "motor_state", lambda m: self._put("state", m), 100)
        n.create_subscription(ElectricalFeedback, "electrical_feedback", lambda m: self._put("feedback", m), 100)
        n.create_subscription(DriverStatus, "driver_status", lambda m: self._put("status", m), 100)
        n.create_subscription(DriveCommand, "drive_command", lambda m: self._put("drive", m), 100)
        self.pub = n.create_publisher(DriverCommand, "driver_command", 10)
        self.inject = n.create_client(InjectFault, "inject_fault")
        self.set_load_client = n.create_client(SetLoad, "set_load")
        try:
            # the driver first, so it is up before the model's first tick; long wall-clock lockstep timeouts
            # (a busy machine's discovery must not let a node run a step without its input: the run would no
            # longer be deterministic); a test of the timeouts sets its own
            self.graph.start("twm_driver", "twm_driver", "twm_driver_emu",
                             {"use_sim_time": True, "command_sync_timeout": SYNC_TIMEOUT, **self.driver_params})
            self.graph.start("twm_model", "twm_model", "twm_model",
                             {"mode": "stepping", "step_sync_timeout": SYNC_TIMEOUT, **self.model_params})
            self.spin_until(lambda: self.pub.get_subscription_count() > 0 and self.inject.service_is_ready()
                            and self.clock_ns >= 0, "the driver and the model on the graph", DISCOVERY_TIMEOUT)
        except BaseException:
            self.close()
            raise

    def close(self):
        if not self.closed:
            self.closed = True
            self.graph.close()

    def output(self):
        return "\n".join(f"--- {p.name}\n" + p.tail(60) for p in self.graph.procs)

    # -- spinning ---------------------------------------------------------------------------------------------

    def _on_clock(self, msg):
        self.clock_ns = max(self.clock_ns, _ns(msg.clock))

    def _put(self, kind, msg):
        ns = _ns(msg.header.stamp)
        s = self.samples.setdefault(ns, Sample(ns * 1e-9))
        setattr(s, kind, msg)

    def spin_until(self, predicate, what, timeout=60.0):
        try:
            self.graph.spin_until(predicate, what, timeout)
        except GraphError as exc:
            raise AssertionError(f"{exc}\n{self.output()}") from None

    def call(self, client, request, what="a service"):
        return self.graph.call(client, request, what)

    # -- the upstream -------------------------------------------------------------------------------------------

    def set_command(self, **fields):
        for k, v in fields.items():
            setattr(self.command, k, v)

    def run(self, until, actions=(), publish=True):
        """Step until simulated time ``until`` [s]: per tick, the due ``actions`` [(t, callable(graph))], then
        the command (unless ``publish`` is false: the upstream has gone)."""
        actions = sorted(actions, key=lambda a: a[0])
        while True:
            self.spin_until(lambda: self.clock_ns > self.done_ns, "the next /clock tick", 60.0)
            t_ns = self.clock_ns
            while actions and actions[0][0] <= t_ns * 1e-9 + 1e-9:
                actions.pop(0)[1](self)
            self.command.header.stamp.sec, self.command.header.stamp.nanosec = divmod(t_ns, 1_000_000_000)
            if publish:
                self.pub.publish(self.command)
            self.done_ns = t_ns
            if t_ns * 1e-9 >= until - 1e-9:
                break
        # the last step's outputs
        self.spin_until(lambda: self._complete(t_ns), f"the outputs of t = {t_ns * 1e-9:.3f} s")

    def _complete(self, ns):
        s = self.samples.get(ns)
        return s is not None and None not in (s.state, s.feedback, s.status, s.drive)

    def series(self, t0=-math.inf, t1=math.inf):
        """Samples with motor state, feedback and driver status, in time order, t0 <= t <= t1."""
        return [s for _, s in sorted(self.samples.items())
                if t0 - 1e-9 <= s.t <= t1 + 1e-9 and s.state is not None and s.status is not None
                and s.feedback is not None]

    # -- synchronous changes ------------------------------------------------------------------------------------

    def inject_fault(self, fault, active=True, magnitude=0.0):
        r = self.call(self.inject, InjectFault.Request(fault=fault, active=active, magnitude=float(magnitude)),
                      "inject_fault")
        assert r.success, r.message
        return r

    def set_model_parameters(self, **params):
        self.graph.set_parameters(f"{NS}/twm_model", params)

    def set_driver_parameters(self, **params):
        self.graph.set_parameters(f"{NS}/twm_driver", params)

    def set_load(self, **fields):
        r = self.call(self.set_load_client, SetLoad.Request(**fields), "set_load")
        assert r.success, r.message
