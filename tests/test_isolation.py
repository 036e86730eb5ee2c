"""The suite runs isolated from the user's ROS graph and home directory (set up by the root conftest.py)."""

import fcntl
import os
import pathlib
import tempfile

import pytest


def test_discovery_is_limited_to_localhost():
    assert os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"


def test_domain_id_is_valid_and_held_exclusively_by_this_run():
    domain = int(os.environ["ROS_DOMAIN_ID"])
    assert 1 <= domain <= 101
    if os.environ.get("TWM_TEST_ROS_DOMAIN_ID"):
        pytest.fail("TWM_TEST_ROS_DOMAIN_ID forces the domain; the exclusive lock is not used then")
    lock = pathlib.Path(tempfile.gettempdir()) / f"twm-emu-ros-domain-{domain}.lock"
    with open(lock, "a") as fh:  # a second open file description: flock conflicts even within this process
        with pytest.raises(BlockingIOError):
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)


def test_home_logs_and_config_are_in_a_per_run_temp_dir():
    tmp = pathlib.Path(tempfile.gettempdir()).resolve()
    for var in ("HOME", "ROS_LOG_DIR", "XDG_CONFIG_HOME", "XDG_CACHE_HOME", "MPLCONFIGDIR"):
        path = pathlib.Path(os.environ[var]).resolve()
        assert path.is_dir(), var
        assert tmp in path.parents, f"{var}={path} is not under {tmp}"
        assert f"twm-test-{os.getpid()}-" in str(path), f"{var} is not this run's directory"
    assert pathlib.Path.home() == pathlib.Path(os.environ["HOME"])


@pytest.mark.ros
def test_ros_logs_land_in_ros_log_dir():
    import rclpy

    log_dir = pathlib.Path(os.environ["ROS_LOG_DIR"])
    before = set(log_dir.rglob("*"))
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = rclpy.create_node("twm_isolation_probe", context=context)
        node.get_logger().info("isolation probe")
        node.destroy_node()
    finally:
        rclpy.shutdown(context=context)
    new_logs = [p for p in set(log_dir.rglob("*.log")) - before]
    assert new_logs, f"rclpy wrote no log file under {log_dir}"
