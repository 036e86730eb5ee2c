"""A command's own node on the user's ROS graph: its rclpy context, one node, an executor, and the stop signal.

``twm record``, ``twm replay`` and ``twm view --live`` run as::

    with ros_session("twm_recorder") as ros:
        while not ros.stop.is_set():
            ros.executor.spin_once(timeout_sec=0.05)

SIGINT and SIGTERM (and SIGHUP with ``hangup=True``) set ``stop`` instead of raising, so the command finishes
what it writes (a bag, a recording) before it leaves; the previous handlers come back on exit, and the node,
executor and context are shut down in that order.
"""

from __future__ import annotations

import contextlib
import dataclasses
import signal
import threading


@dataclasses.dataclass
class RosSession:
    node: object  # rclpy.node.Node
    executor: object  # rclpy.executors.SingleThreadedExecutor
    stop: threading.Event  # set by SIGINT / SIGTERM (/ SIGHUP)


@contextlib.contextmanager
def ros_session(node_name: str, *, use_sim_time: bool = False, hangup: bool = False):
    """A :class:`RosSession` with node ``node_name`` in a context of its own (module docstring)."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter
    from rclpy.signals import SignalHandlerOptions

    stop = threading.Event()
    signals = (signal.SIGINT, signal.SIGTERM, *((signal.SIGHUP,) if hangup else ()))
    previous = {sig: signal.signal(sig, lambda *_: stop.set()) for sig in signals}
    context = rclpy.Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    try:
        node = rclpy.create_node(node_name, context=context,
                                 parameter_overrides=[Parameter("use_sim_time", value=bool(use_sim_time))])
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        try:
            yield RosSession(node, executor, stop)
        finally:
            executor.shutdown()
            node.destroy_node()
    finally:
        rclpy.shutdown(context=context)
        for sig, handler in previous.items():
            signal.signal(sig, handler)
