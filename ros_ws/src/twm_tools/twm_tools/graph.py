"""Real nodes on a ROS 2 graph, driven from this process: the one harness of everything that starts them.

The scenario runner (``twm run --graph``, ``--realtime``, ``twm replay --resimulate``), the test suite's graphs
and the benches use it, and so does the lockstep upstream they all are (docs/DESIGN.md, "Time and lockstep"):

* :class:`DomainLock`: an exclusive ROS domain id, held with ``flock`` on one lock file per id, so concurrent
  runs and test sessions on a machine never share a domain;
* :class:`NodeProcess`: a node executable as a child process, its output in a log file;
* :class:`Graph`: an rclpy context, node and executor in this process (in a private domain, localhost only,
  unless told otherwise) and the node processes it started; the waits every harness needs (``spin_until``
  a predicate, checking that the children live and saying what is awaited), service calls and parameter
  sets that fail loudly; ``close()`` stops the children (SIGINT, then SIGTERM and SIGKILL) and ROS;
* :class:`Ticks`: the lockstep clock of a stepping model as this process hears it (the newest ``/clock``
  tick, or the newest stamp of a topic published every tick), for an upstream that answers each tick;
* :class:`Answer`: the simplest such upstream: each message of a stamped topic answered at once with a
  command stamped like it (a stand-in driver for a model alone, a stand-in model for a driver alone).
"""

from __future__ import annotations

import errno
import fcntl
import os
import pathlib
import shutil
import signal
import subprocess
import sys
import tempfile
import time

DOMAIN_MIN, DOMAIN_MAX = 1, 100  # 0 is everybody's default; <= 101 keeps DDS ports valid on Linux
NAMESPACE = "/twm"


class GraphError(RuntimeError):
    """Something on the graph did not happen in time, a node exited, or a request was refused."""


class DomainLock:
    """An exclusive ROS domain id, the first free one from ``start`` (default: from the PID), wrapping."""

    def __init__(self, start: int | None = None):
        span = DOMAIN_MAX - DOMAIN_MIN + 1
        start = DOMAIN_MIN + (os.getpid() * 7 if start is None else start) % span
        self._fh = None
        for k in range(span):
            domain = DOMAIN_MIN + (start - DOMAIN_MIN + k) % span
            fh = open(self.path(domain), "a")
            try:
                fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as exc:
                fh.close()
                if exc.errno in (errno.EAGAIN, errno.EACCES):
                    continue
                raise
            self.domain_id, self._fh = domain, fh
            return
        raise GraphError(f"every ROS domain id {DOMAIN_MIN}..{DOMAIN_MAX} is held by another twm run or test")

    @staticmethod
    def path(domain_id):
        return os.path.join(tempfile.gettempdir(), f"twm-emu-ros-domain-{domain_id}.lock")

    def release(self):
        if self._fh is not None:
            self._fh.close()
            self._fh = None


def find_executable(name: str, package: str) -> str:
    """A node executable: next to this Python (venv), in <prefix>/lib/<package> (colcon), or on PATH."""
    candidates = [shutil.which(name, path=os.path.dirname(sys.executable))]
    try:
        from ament_index_python.packages import get_package_prefix

        candidates.append(shutil.which(name, path=os.path.join(get_package_prefix(package), "lib", package)))
    except Exception:  # noqa: BLE001 - package not indexed: try PATH
        pass
    candidates.append(shutil.which(name))
    for exe in candidates:
        if exe:
            return exe
    raise GraphError(f"the {name} executable (package {package}) is not installed; run `make setup`")


class NodeProcess:
    """A node executable as a child process in ``namespace``, its parameters ``params`` (for every node of the
    process) and ``sections`` ({fully qualified node name: parameters}) from a parameters file beside its log
    ``log_path`` (which keeps them on record)."""

    def __init__(self, name, executable, params, env, log_path, namespace=NAMESPACE, sections=None):
        import yaml

        self.name = name
        self.log_path = pathlib.Path(log_path)
        self.params_path = self.log_path.with_name(f"{self.log_path.stem}_params.yaml")
        document = {node: {"ros__parameters": dict(p)} for node, p in {"/**": params, **(sections or {})}.items()}
        self.params_path.write_text(yaml.safe_dump(document, sort_keys=False))
        argv = [executable, "--ros-args", "-r", f"__ns:={namespace}", "--params-file", str(self.params_path)]
        self._log = open(self.log_path, "w")
        self.proc = subprocess.Popen(argv, stdin=subprocess.DEVNULL, stdout=self._log, stderr=subprocess.STDOUT, env=env)

    def alive(self) -> bool:
        return self.proc.poll() is None

    def tail(self, lines=25) -> str:
        try:
            return "\n".join(self.log_path.read_text(errors="replace").splitlines()[-lines:])
        except OSError:
            return ""

    def stop(self, timeout=10.0):
        """SIGINT (a clean shutdown), then SIGTERM and SIGKILL if it lingers; returns the exit code."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                self.proc.terminate()
                try:
                    self.proc.wait(timeout=5)
                except subprocess.TimeoutExpired:
                    self.proc.kill()
                    self.proc.wait()
        self._log.close()
        return self.proc.returncode


class Graph:
    """This process on a ROS graph with the node processes it starts (module docstring).

    Parameters
    ----------
    log_dir : path
        Where the nodes' logs (and ROS's, unless ROS_LOG_DIR is set) go.
    domain_id : int, optional
        Use this domain; default: a private one (:class:`DomainLock`) with localhost-only discovery.
    sim_time : bool
        This process's node follows ``/clock``.
    name, namespace : str
        Of this process's node.
    progress : bool
        While waiting long, say on stderr what is awaited and the newest node's last log line.
    """

    def __init__(self, log_dir, *, domain_id=None, sim_time=False, name="twm_harness", namespace="",
                 progress=False):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.parameter import Parameter
        from rclpy.signals import SignalHandlerOptions

        self.log_dir = pathlib.Path(log_dir)
        self.log_dir.mkdir(parents=True, exist_ok=True)
        self.progress = progress
        self.procs: list[NodeProcess] = []
        self._lock = None
        if domain_id is None:
            self._lock = DomainLock()
            domain_id = self._lock.domain_id
        self.domain_id = int(domain_id)
        self.env = dict(os.environ, ROS_DOMAIN_ID=str(self.domain_id))
        if self._lock is not None:
            self.env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
        self.env.setdefault("ROS_LOG_DIR", str(self.log_dir.resolve()))
        self._saved_range = os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE")
        if "ROS_AUTOMATIC_DISCOVERY_RANGE" in self.env:  # this process discovers alike
            os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = self.env["ROS_AUTOMATIC_DISCOVERY_RANGE"]
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=self.domain_id, signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node(name, namespace=namespace, context=self.context,
                                      parameter_overrides=[Parameter("use_sim_time", value=sim_time)])
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.closed = False

    # ---- nodes ------------------------------------------------------------------------------------------
    def start(self, name, executable, package, params, namespace=NAMESPACE, sections=None):
        """Start the node executable ``executable`` of ``package`` as process ``name`` with ``params`` (and
        ``sections``: parameters by fully qualified node name)."""
        proc = NodeProcess(name, find_executable(executable, package), params, self.env,
                           self.log_dir / f"{name}.log", namespace, sections)
        self.procs.append(proc)
        return proc

    def check(self, procs=None):
        """Raise GraphError if one of ``procs`` (default: every child) has exited."""
        for p in self.procs if procs is None else procs:
            if not p.alive():
                raise GraphError(f"the {p.name} node exited (code {p.proc.returncode}); its log {p.log_path} ends:\n"
                                 f"{p.tail()}")

    # ---- waiting ----------------------------------------------------------------------------------------
    def spin_until(self, predicate, what, timeout=60.0, procs=None):
        """Spin until ``predicate()``; GraphError when a child (of ``procs``) has exited and what it sent has
        been taken without the predicate coming true, or when ``timeout`` [s, wall] passes. With ``progress``,
        after 5 s and every 10 s, says what it waits for."""
        start = shown = time.monotonic()
        while not predicate():
            if any(not p.alive() for p in (self.procs if procs is None else procs)):
                for _ in range(20):  # its last messages may still be queued here
                    self.executor.spin_once(timeout_sec=0.05)
                    if predicate():
                        return
                self.check(procs)
            now = time.monotonic()
            if now - start > timeout:
                raise GraphError(f"timed out after {timeout:.0f} s waiting for {what}; logs in {self.log_dir}")
            if self.progress and self.procs and now - start > 5.0 and now - shown > 10.0:
                shown = now
                newest = self.procs[-1]
                sys.stderr.write(f"waiting for {what} ({now - start:.0f} s); the {newest.name} log says: "
                                 f"{newest.tail(1).strip()[-150:]}\n")
            self.executor.spin_once(timeout_sec=0.01)

    def call(self, client, request, what=None, timeout=30.0):
        """The answer of a service call (waits for the service first)."""
        what = what or client.srv_name
        self.spin_until(client.service_is_ready, f"the {client.srv_name} service", timeout=60.0)
        future = client.call_async(request)
        self.spin_until(future.done, f"the answer of {what}", timeout=timeout)
        return future.result()

    def set_parameters(self, node_name, params: dict, what=None):
        """Set ``params`` on node ``node_name`` (fully qualified); GraphError naming each refused one."""
        from rcl_interfaces.srv import SetParameters
        from rclpy.parameter import Parameter

        clients = self.__dict__.setdefault("_param_clients", {})
        if node_name not in clients:
            clients[node_name] = self.node.create_client(SetParameters, f"{node_name}/set_parameters")
        request = SetParameters.Request(parameters=[Parameter(k, value=v).to_parameter_msg() for k, v in params.items()])
        result = self.call(clients[node_name], request, what or f"{node_name}/set_parameters")
        bad = [f"{k}: {r.reason}" for k, r in zip(params, result.results, strict=True) if not r.successful]
        if bad:
            raise GraphError(f"{what or node_name}: rejected: {'; '.join(bad)}")

    # ---- the end ----------------------------------------------------------------------------------------
    def close(self):
        """Stop the children (newest first), then this process's ROS; returns {name: exit code}."""
        if self.closed:
            return {}
        self.closed = True
        codes = {p.name: p.stop() for p in reversed(self.procs)}
        import rclpy

        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)
        if self._saved_range is None:
            os.environ.pop("ROS_AUTOMATIC_DISCOVERY_RANGE", None)
        else:
            os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = self._saved_range
        if self._lock is not None:
            self._lock.release()
        return codes

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class Ticks:
    """The newest lockstep tick [ns] this process has heard of: ``/clock`` and the stamps of ``topics``
    ({name: message type} published once per tick, e.g. the model's ElectricalFeedback)."""

    def __init__(self, graph: Graph, topics=None, depth=100):
        from rclpy.qos import QoSProfile
        from rosgraph_msgs.msg import Clock

        self.latest = None
        qos = QoSProfile(depth=depth)
        graph.node.create_subscription(Clock, "/clock", lambda m: self._heard(m.clock), qos)
        for name, msg_type in (topics or {}).items():
            graph.node.create_subscription(msg_type, name, lambda m: self._heard(m.header.stamp), qos)

    def _heard(self, stamp):
        ns = stamp.sec * 1_000_000_000 + stamp.nanosec
        if self.latest is None or ns > self.latest:
            self.latest = ns


class Answer:
    """Answer each message on ``topic`` (``msg_type``, with a header) with ``command`` stamped like it on
    ``command_topic`` (``command`` is a message whose fields the caller may change between ticks; ``None``
    or ``silent`` sends nothing). ``heard`` counts the messages."""

    def __init__(self, node, topic, msg_type, command_topic, command, depth=10):
        self.command = command
        self.silent = False
        self.heard = 0
        self.pub = node.create_publisher(type(command), command_topic, depth)
        node.create_subscription(msg_type, topic, self._on_message, depth)

    def _on_message(self, msg):
        self.heard += 1
        if self.command is not None and not self.silent:
            self.command.header.stamp = msg.header.stamp
            self.pub.publish(self.command)
