"""Test-run isolation for the whole suite (every package's test/ and tests/).

Before any test module is imported (so before rclpy is initialised anywhere) this sets, for this pytest
process and every process it spawns:

* ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``: DDS discovery stays on loopback;
* ``ROS_DOMAIN_ID``: a domain of this run alone, 1..100, chosen from the PID and held with an exclusive
  ``flock`` on ``<tmp>/twm-emu-ros-domain-<id>.lock`` for the life of the run, so concurrent runs on one
  machine never share one (set ``TWM_TEST_ROS_DOMAIN_ID`` to force a domain);
* ``TWM_MAP_CACHE``: the user's map cache (``twm_model.physics.realtime.map_cache``, where ``make maps`` and
  the nodes find them; maps are keyed by content, so a cached map is never stale), unless already set;
* ``ROS_LOG_DIR``, ``HOME``, ``XDG_CONFIG_HOME``, ``XDG_CACHE_HOME``, ``MPLCONFIGDIR``: a per-run temporary
  directory, so ROS logs, Rerun's analytics config and matplotlib caches never touch the user's home.

The temporary directory is removed after a passing run and kept (its path printed) after a failing one.
With ``TWM_FORBID_SKIPS=1`` (set by ``make test``) a run that skipped any test fails.
"""

import os
import shutil
import tempfile

_state = {}


def pytest_configure(config):
    if "tmp" in _state:  # pytester or a re-entrant configure: keep the first run's settings
        return
    forced = os.environ.get("TWM_TEST_ROS_DOMAIN_ID")
    if forced:
        domain_id, lock = int(forced), None
    else:
        from twm_tools.graph import DomainLock

        lock = DomainLock(os.getpid())
        domain_id = lock.domain_id
    # Operating-point maps are slow to build and keyed by content: the user's cache, found before HOME moves
    from twm_model.physics.realtime.map_cache import cache_dir

    os.environ.setdefault("TWM_MAP_CACHE", str(cache_dir()))
    tmp = tempfile.mkdtemp(prefix=f"twm-test-{os.getpid()}-")
    home = os.path.join(tmp, "home")
    for sub in ("ros_log", "home/.config", "home/.cache", "home/.config/matplotlib"):
        os.makedirs(os.path.join(tmp, sub), exist_ok=True)
    os.environ.update(
        {
            "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
            "ROS_DOMAIN_ID": str(domain_id),
            "ROS_LOG_DIR": os.path.join(tmp, "ros_log"),
            "HOME": home,
            "XDG_CONFIG_HOME": os.path.join(home, ".config"),
            "XDG_CACHE_HOME": os.path.join(home, ".cache"),
            "MPLCONFIGDIR": os.path.join(home, ".config", "matplotlib"),
            "MPLBACKEND": "Agg",
        }
    )
    os.environ.pop("ROS_STATIC_PEERS", None)
    os.environ.pop("ROS_LOCALHOST_ONLY", None)  # ignored by Kilted, but keep the log free of its warning
    _state.update(tmp=tmp, lock=lock, domain_id=domain_id)


def pytest_report_header(config):
    return (
        f"twm-emu test isolation: ROS_DOMAIN_ID={_state.get('domain_id')} "
        f"ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST tmp={_state.get('tmp')}"
    )


def pytest_sessionfinish(session, exitstatus):
    if os.environ.get("TWM_FORBID_SKIPS") == "1":
        reporter = session.config.pluginmanager.get_plugin("terminalreporter")
        skipped = reporter.stats.get("skipped", []) if reporter else []
        if skipped and session.exitstatus == 0:
            reporter.write_line(
                f"ERROR: {len(skipped)} test(s) skipped; `make test` runs every check (TWM_FORBID_SKIPS=1)",
                red=True,
            )
            session.exitstatus = 1
    _state["failed"] = session.exitstatus != 0


def pytest_unconfigure(config):
    tmp = _state.get("tmp")
    if tmp and os.path.isdir(tmp):
        if _state.get("failed"):
            print(f"\ntwm-emu: ROS logs and test HOME kept in {tmp}")
        else:
            shutil.rmtree(tmp, ignore_errors=True)
    lock = _state.pop("lock", None)
    if lock is not None:
        lock.release()
