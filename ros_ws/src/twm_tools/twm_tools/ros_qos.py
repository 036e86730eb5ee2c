"""rclpy QoS profiles <-> the rosbag2 v9 ``offered_qos_profiles`` dictionaries, and rosbag2's adaptation rules."""

from __future__ import annotations

from rclpy.duration import Duration
from rclpy.qos import DurabilityPolicy, HistoryPolicy, LivelinessPolicy, QoSProfile, ReliabilityPolicy

from twm_tools.bag_writer import INFINITE, qos_profile

_INFINITE_NS = INFINITE["sec"] * 1_000_000_000 + INFINITE["nsec"]


def _duration_dict(d: Duration) -> dict:
    ns = d.nanoseconds
    if ns <= 0 or ns >= _INFINITE_NS:  # 0 is "system default" (no deadline/lifespan): infinite
        return dict(INFINITE)
    return {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}


def _duration(d: dict) -> Duration:
    ns = int(d.get("sec", 0)) * 1_000_000_000 + int(d.get("nsec", 0))
    return Duration(nanoseconds=0 if ns >= _INFINITE_NS else ns)


def _name(policy) -> str:
    return policy.name.lower()


def to_dict(q: QoSProfile) -> dict:
    """One rosbag2 v9 QoS dictionary for an rclpy profile."""
    return qos_profile(
        history=_name(q.history),
        depth=q.depth,
        reliability=_name(q.reliability),
        durability=_name(q.durability),
        deadline=_duration_dict(q.deadline),
        lifespan=_duration_dict(q.lifespan),
        liveliness=_name(q.liveliness),
        liveliness_lease_duration=_duration_dict(q.liveliness_lease_duration),
        avoid_ros_namespace_conventions=q.avoid_ros_namespace_conventions,
    )


def _policy(enum, value, default):
    if isinstance(value, int):
        return enum(value)
    try:
        member = enum[str(value).upper()]
    except KeyError:
        return default
    return default if member.name in ("UNKNOWN", "SYSTEM_DEFAULT", "BEST_AVAILABLE") else member


def from_dict(d: dict, *, min_depth: int = 10) -> QoSProfile:
    """An rclpy profile for a recorded one (unknown policies fall back to reliable/volatile/keep-last)."""
    history = _policy(HistoryPolicy, d.get("history", "keep_last"), HistoryPolicy.KEEP_LAST)
    return QoSProfile(
        history=history,
        depth=max(int(d.get("depth", 0) or 0), min_depth),
        reliability=_policy(ReliabilityPolicy, d.get("reliability", "reliable"), ReliabilityPolicy.RELIABLE),
        durability=_policy(DurabilityPolicy, d.get("durability", "volatile"), DurabilityPolicy.VOLATILE),
        deadline=_duration(d.get("deadline", INFINITE)),
        lifespan=_duration(d.get("lifespan", INFINITE)),
        liveliness=_policy(LivelinessPolicy, d.get("liveliness", "automatic"), LivelinessPolicy.AUTOMATIC),
        liveliness_lease_duration=_duration(d.get("liveliness_lease_duration", INFINITE)),
        avoid_ros_namespace_conventions=bool(d.get("avoid_ros_namespace_conventions", False)),
    )


def subscription_qos(offered: list[QoSProfile], depth: int = 1000) -> QoSProfile:
    """What a recorder subscribes with, as rosbag2 adapts it: reliable (transient-local) only if every
    publisher offers it, so it matches them all; a deep keep-last queue so bursts are not dropped."""
    reliable = all(q.reliability == ReliabilityPolicy.RELIABLE for q in offered) if offered else True
    transient = all(q.durability == DurabilityPolicy.TRANSIENT_LOCAL for q in offered) if offered else False
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=depth,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if transient else DurabilityPolicy.VOLATILE,
    )


def publisher_qos(recorded: list[dict], depth: int = 100) -> QoSProfile:
    """What replay publishes with: the recorded offered profile (the first, or the strictest common one)."""
    if not recorded:
        return QoSProfile(depth=depth)
    profiles = [from_dict(d, min_depth=depth) for d in recorded]
    q = profiles[0]
    if any(p.reliability == ReliabilityPolicy.BEST_EFFORT for p in profiles):
        q.reliability = ReliabilityPolicy.BEST_EFFORT
    if any(p.durability == DurabilityPolicy.VOLATILE for p in profiles):
        q.durability = DurabilityPolicy.VOLATILE
    return q
