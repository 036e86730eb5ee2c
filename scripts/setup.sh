#!/usr/bin/env bash
# `make setup`: create .venv and install everything twm-emu needs into it, idempotently.
#
#   1. check prerequisites (Python 3.11-3.13 with headers and venv, cmake, C and C++ compilers): fail loudly
#   2. Debian packages in requirements/apt.txt: apt-get install when root, otherwise report them
#   3. .venv with the exact pins of requirements/requirements.lock
#   4. twm_msgs built with plain cmake and installed into the .venv prefix
#   5. the ament_python packages of ros_ws/src installed editable (pip install -e)
#   6. a quick check that everything imports with no environment variables set
#
# Steps 3-5 are skipped when their inputs are unchanged (stamp files in .venv/.twm/ hold hashes of them).
# Environment: PYTHON (interpreter to build the venv from, default python3), CMAKE (default cmake),
# CC / CXX (compilers, default gcc / g++), TWM_SKIP_APT=1 (skip step 2), TWM_SETUP_FORCE=1 (redo 3-5).
# `scripts/setup.sh --check-prereqs` runs step 1 only; `scripts/setup.sh --check` changes nothing and exits 1 unless
# steps 3-5 are all up to date (what `make setup` would skip).
set -euo pipefail

ROOT="$(cd "$(dirname "$0")/.." && pwd)"
cd "$ROOT"

VENV="$ROOT/.venv"
STATE="$VENV/.twm"
STAMPS="$STATE/stamps"
LOCK="$ROOT/requirements/requirements.lock"
APT_LIST="$ROOT/requirements/apt.txt"
MSGS_SRC="$ROOT/ros_ws/src/twm_msgs"
PYTHON="${PYTHON:-python3}"
CMAKE="${CMAKE:-cmake}"
CC_BIN="${CC:-gcc}"
CXX_BIN="${CXX:-g++}"

# A surrounding venv's ROS bootstrap (ros_wheels_bootstrapper) must not leak into ours: its guard variable
# would stop our venv's Python from setting its own LD_LIBRARY_PATH.
unset _ROS_WHEELS_BOOTSTRAP_COMPLETE LD_LIBRARY_PATH AMENT_PREFIX_PATH CMAKE_PREFIX_PATH PYTHONPATH || true

log() { printf '[setup] %s\n' "$*"; }
die() {
  printf '\n[setup] ERROR: %s\n' "$1" >&2
  shift
  for line in "$@"; do printf '[setup]        %s\n' "$line" >&2; done
  exit 1
}

hash_files() { # sha256 over the names and contents of the given files (sorted), plus extra words on stdin
  { for f in $(printf '%s\n' "$@" | LC_ALL=C sort); do echo "== $f"; cat "$f"; done; cat; } | sha256sum | cut -d' ' -f1
}
stamp_ok() { [[ -z "${TWM_SETUP_FORCE:-}" && -f "$STAMPS/$1" && "$(cat "$STAMPS/$1")" == "$2" ]]; }
CHECK_ONLY=""
STALE=()
# In --check mode a step that is not up to date is recorded instead of done: `needs_work NAME || return`.
needs_work() {
  if [[ -n "$CHECK_ONLY" ]]; then
    log "$1: NOT up to date"
    STALE+=("$1")
    return 1
  fi
}
stamp_write() { mkdir -p "$STAMPS"; echo "$2" > "$STAMPS/$1"; }

# --------------------------------------------------------------------------------------------- 1. prerequisites
check_prereqs() {
  local apt_hint="on Debian/Ubuntu: sudo apt-get install"
  command -v "$PYTHON" >/dev/null 2>&1 ||
    die "Python interpreter '$PYTHON' not found." "Install CPython 3.11-3.13 or point PYTHON=/path/to/python3.11 at one."
  local pyver
  pyver="$("$PYTHON" -c 'import sys; print("%d.%d" % sys.version_info[:2])')"
  case "$pyver" in
    3.11 | 3.12 | 3.13) ;;
    *) die "'$PYTHON' is Python $pyver; twm-emu needs CPython 3.11, 3.12 or 3.13." \
      "(the ROS 2 Kilted wheels exist for cp310-cp313 and numpy $(grep -i '^numpy==' "$LOCK" | cut -d= -f3) needs >= 3.11)" \
      "Point PYTHON=/path/to/python3.11 at a suitable interpreter." ;;
  esac
  "$PYTHON" -c 'import os, sys, sysconfig; sys.exit(not os.path.isfile(os.path.join(sysconfig.get_paths()["include"], "Python.h")))' ||
    die "Python headers (Python.h) for '$PYTHON' (Python $pyver) are missing; twm_msgs' Python bindings are C extensions." \
      "$apt_hint python$pyver-dev   (or python3-dev; a pyenv/source-built Python ships them)"
  "$PYTHON" -c 'import venv, ensurepip' 2>/dev/null ||
    die "'$PYTHON' cannot create virtual environments (module venv/ensurepip missing)." "$apt_hint python$pyver-venv"
  command -v "$CMAKE" >/dev/null 2>&1 || die "cmake not found (CMAKE=$CMAKE); it builds twm_msgs." "$apt_hint cmake"
  local cmver
  cmver="$("$CMAKE" --version | head -1 | sed 's/[^0-9.]*\([0-9][0-9.]*\).*/\1/')"
  [[ "$(printf '3.16\n%s\n' "$cmver" | sort -V | head -1)" == 3.16 ]] ||
    die "cmake $cmver is too old; twm_msgs needs cmake >= 3.16." "$apt_hint cmake"
  command -v "$CC_BIN" >/dev/null 2>&1 || die "C compiler '$CC_BIN' not found; rosidl generates C code for twm_msgs." "$apt_hint gcc"
  command -v "$CXX_BIN" >/dev/null 2>&1 || die "C++ compiler '$CXX_BIN' not found; rosidl generates C++ typesupport for twm_msgs." "$apt_hint g++"
  command -v sha256sum >/dev/null 2>&1 || die "sha256sum not found." "$apt_hint coreutils"
  log "prerequisites: Python $pyver ($(command -v "$PYTHON")), cmake $cmver, $CC_BIN, $CXX_BIN: ok"
}

# ------------------------------------------------------------------------------------------ 2. Debian packages
apt_packages() {
  [[ -n "${TWM_SKIP_APT:-}" ]] && { log "Debian packages: skipped (TWM_SKIP_APT set)"; return; }
  local wanted missing=()
  wanted="$(sed -e 's/#.*//' "$APT_LIST" | xargs)"
  [[ -z "$wanted" ]] && return
  if ! command -v dpkg-query >/dev/null 2>&1; then
    log "Debian packages: not a Debian system; please install the equivalents of: $wanted"
    return
  fi
  for p in $wanted; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
  done
  if [[ ${#missing[@]} -eq 0 ]]; then
    log "Debian packages ($wanted): installed"
    return
  fi
  if [[ "$(id -u)" -eq 0 ]] && command -v apt-get >/dev/null 2>&1; then
    log "Debian packages: installing ${missing[*]} with apt-get"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq || die "apt-get update failed (needed to install: ${missing[*]})." "Set TWM_SKIP_APT=1 to skip this step."
    apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null ||
      die "apt-get install ${missing[*]} failed." "Set TWM_SKIP_APT=1 to skip this step."
  else
    log "NOTE: Debian packages of requirements/apt.txt missing: ${missing[*]}"
    log "      not root, so not installing them; run: sudo apt-get install ${missing[*]}"
  fi
}

# ----------------------------------------------------------------------------------------------- 3. venv + pins
venv_python_ok() {
  [[ -x "$VENV/bin/python" ]] &&
    [[ "$("$VENV/bin/python" -c 'import sys; print(sys.base_prefix)' 2>/dev/null)" == \
      "$("$PYTHON" -c 'import sys; print(sys.base_prefix)')" ]]
}

make_venv() {
  if ! venv_python_ok; then
    if [[ -e "$VENV" ]]; then
      log "venv: $VENV was made by another interpreter or is broken; recreating it"
      rm -rf "$VENV"
    fi
    log "venv: creating $VENV with $("$PYTHON" -c 'import sys; print(sys.executable)')"
    "$PYTHON" -m venv "$VENV"
  fi
}

# The message wheels' *__rosidl_generator_pyExport.cmake hard-code the wheel builder's Python and numpy include
# directories (/opt/python/cpXY-cpXY/...); cmake refuses to configure an interface package until they point at
# this venv's. Cheap and idempotent, so it runs every time.
patch_ros_cmake_exports() {
  "$VENV/bin/python" - "$VENV" <<'PY'
import glob
import os
import re
import sys
import sysconfig

import numpy

venv = sys.argv[1]
py_inc = sysconfig.get_paths()["include"]
np_inc = numpy.get_include()
changed = 0
for path in glob.glob(os.path.join(venv, "share", "*", "cmake", "*__rosidl_generator_pyExport.cmake")):
    text = open(path).read()
    new = re.sub(r'/opt/python/[^;"]*?/numpy/(_core|core)/include', np_inc, text)
    new = re.sub(r'/opt/python/[^;"/]+/include/python3\.\d+', py_inc, new)
    if "/opt/python/" in new:
        sys.exit(f"[setup] ERROR: unexpected /opt/python path left in {path}; update patch_ros_cmake_exports")
    if new != text:
        open(path, "w").write(new)
        changed += 1
if changed:
    print(f"[setup] patched Python/numpy include paths in {changed} rosidl pyExport cmake files")
PY
}

install_python_deps() {
  local key
  key="$(hash_files "$LOCK" <<<"$("$VENV/bin/python" -c 'import sys; print(sys.version)')")"
  if stamp_ok deps "$key"; then
    log "Python packages (requirements.lock): up to date"
  else
    needs_work "Python packages" || return 0
    log "Python packages: installing the $(grep -vc '^#' "$LOCK") pins of requirements/requirements.lock"
    rm -f "$STAMPS/deps" "$STAMPS/twm_msgs" "$STAMPS/packages"
    "$VENV/bin/python" -m pip install -q --disable-pip-version-check -c "$LOCK" pip setuptools wheel
    "$VENV/bin/python" -m pip install -q --disable-pip-version-check -r "$LOCK"
    stamp_write deps "$key"
  fi
  if [[ -z "$CHECK_ONLY" ]]; then patch_ros_cmake_exports; fi
}

# -------------------------------------------------------------------------------------------------- 4. twm_msgs
build_twm_msgs() {
  local key build="$STATE/build/twm_msgs" manifest="$STATE/twm_msgs.install_manifest.txt"
  key="$(hash_files "$MSGS_SRC"/CMakeLists.txt "$MSGS_SRC"/package.xml "$MSGS_SRC"/msg/* "$MSGS_SRC"/srv/* \
    <<<"$(cat "$STAMPS/deps" 2>/dev/null) $CC_BIN $CXX_BIN")"
  if stamp_ok twm_msgs "$key"; then
    log "twm_msgs: up to date"
    return
  fi
  needs_work twm_msgs || return 0
  log "twm_msgs: building with cmake and installing into $VENV (takes 20-40 s)"
  rm -f "$STAMPS/twm_msgs"
  if [[ -f "$manifest" ]]; then # remove what the previous build installed (e.g. a message since deleted)
    xargs -d '\n' rm -f <"$manifest"
  fi
  rm -rf "$build"
  mkdir -p "$build"
  local cmake_log="$build/cmake.log"
  local cc_args=()
  [[ -n "${CC:-}" ]] && cc_args+=("-DCMAKE_C_COMPILER=$CC_BIN")
  [[ -n "${CXX:-}" ]] && cc_args+=("-DCMAKE_CXX_COMPILER=$CXX_BIN")
  if ! (
    export PATH="$VENV/bin:$PATH" AMENT_PREFIX_PATH="$VENV" CMAKE_PREFIX_PATH="$VENV"
    "$CMAKE" -S "$MSGS_SRC" -B "$build" -DCMAKE_INSTALL_PREFIX="$VENV" -DCMAKE_BUILD_TYPE=Release \
      -DBUILD_TESTING=OFF -DPython3_EXECUTABLE="$VENV/bin/python" "${cc_args[@]}" &&
      "$CMAKE" --build "$build" -j "$(nproc 2>/dev/null || echo 2)" &&
      "$CMAKE" --install "$build"
  ) >"$cmake_log" 2>&1; then
    tail -40 "$cmake_log" >&2
    die "building twm_msgs failed; full log: $cmake_log"
  fi
  cp "$build/install_manifest.txt" "$manifest"
  stamp_write twm_msgs "$key"
}

# ----------------------------------------------------------------------------------- 5. ament_python packages
install_project_packages() {
  local pkgs=() key
  for setup_py in "$ROOT"/ros_ws/src/*/setup.py; do pkgs+=("$(dirname "$setup_py")"); done
  local inputs=()
  for p in "${pkgs[@]}"; do inputs+=("$p/setup.py" "$p/setup.cfg"); done
  key="$(hash_files "${inputs[@]}" <<<"$(cat "$STAMPS/deps" 2>/dev/null)")"
  if stamp_ok packages "$key"; then
    log "project packages ($(for p in "${pkgs[@]}"; do basename "$p"; done | xargs)): up to date"
    return
  fi
  needs_work "project packages" || return 0
  log "project packages: pip install -e $(for p in "${pkgs[@]}"; do basename "$p"; done | xargs)"
  rm -f "$STAMPS/packages"
  local args=()
  for p in "${pkgs[@]}"; do args+=(-e "$p"); done
  # (the filter hides setuptools' generic "Editable installation" banner, nothing else)
  PYTHONWARNINGS="ignore:::setuptools.command.editable_wheel" \
    "$VENV/bin/python" -m pip install -q --disable-pip-version-check --no-deps --no-build-isolation "${args[@]}"
  stamp_write packages "$key"
}

# An editable install skips setup.py's data_files, which colcon installs: the ament index marker
# (share/ament_index/resource_index/packages/<pkg>), share/<pkg>/package.xml and later launch/config files.
# Symlink them into the venv prefix so ament_index_python finds the packages as in a colcon install.
# Cheap and idempotent, so it runs every time (a data file added by a glob needs no setup.py change).
link_data_files() {
  "$VENV/bin/python" - "$VENV" "$ROOT"/ros_ws/src/*/setup.py <<'PY'
import os
import runpy
import sys
from unittest import mock

import setuptools

venv, setup_files = sys.argv[1], sys.argv[2:]
linked = 0
for setup_py in setup_files:
    pkg_dir = os.path.dirname(os.path.abspath(setup_py))
    captured = {}
    cwd = os.getcwd()
    os.chdir(pkg_dir)
    try:
        with mock.patch.object(setuptools, "setup", lambda **kw: captured.update(kw)):
            runpy.run_path(setup_py, run_name="__main__")
    finally:
        os.chdir(cwd)
    for dest, files in captured.get("data_files", []):
        for f in files:
            src = os.path.join(pkg_dir, f)
            dst = os.path.join(venv, dest, os.path.basename(f))
            if os.path.islink(dst) and os.readlink(dst) == src:
                continue
            os.makedirs(os.path.dirname(dst), exist_ok=True)
            if os.path.lexists(dst):
                os.remove(dst)
            os.symlink(src, dst)
            linked += 1
if linked:
    print(f"[setup] linked {linked} data files (ament index, package.xml, ...) into the venv prefix")

# ament_index_python (get_package_share_directory) reads AMENT_PREFIX_PATH, which the ROS wheels leave unset:
# default it to the venv prefix at interpreter start-up, so the index works with no environment variables.
site = next(p for p in sys.path if p.endswith("site-packages") and p.startswith(venv))
pth = os.path.join(site, "twm_emu_ament_prefix.pth")
line = 'import os, sys; os.environ.setdefault("AMENT_PREFIX_PATH", sys.prefix)\n'
if not os.path.isfile(pth) or open(pth).read() != line:
    with open(pth, "w") as fh:
        fh.write(line)
PY
}

# ------------------------------------------------------------------------------------------------ 6. verify
verify() {
  # Run as a user would: a clean environment apart from PATH/HOME, the venv's python by absolute path.
  if ! env -i PATH="/usr/bin:/bin" HOME="${HOME:-/tmp}" "$VENV/bin/python" - <<'PY'; then
import importlib

mods = [
    "rclpy", "rclpy.serialization", "twm_msgs.msg", "twm_msgs.srv", "std_msgs.msg", "std_srvs.srv",
    "sensor_msgs.msg", "diagnostic_msgs.msg", "rosgraph_msgs.msg", "builtin_interfaces.msg",
    "numpy", "scipy", "numba", "matplotlib", "yaml", "tqdm", "mcap", "mcap_ros2", "rosbags", "rerun",
    "twm_interface", "twm_model", "twm_driver_emu", "twm_tools.cli",
]
for m in mods:
    importlib.import_module(m)
from twm_msgs.msg import DriveCommand  # noqa: E402
from rclpy.type_support import check_for_type_support  # noqa: E402

check_for_type_support(DriveCommand)
from ament_index_python.packages import get_package_share_directory  # noqa: E402

for pkg in ("twm_msgs", "twm_interface", "twm_model", "twm_driver_emu", "twm_tools"):
    get_package_share_directory(pkg)
PY
    die "the venv is set up but does not import; see the traceback above." "Try: TWM_SETUP_FORCE=1 make setup"
  fi
  [[ -x "$VENV/bin/twm" ]] || die "console script $VENV/bin/twm is missing." "Try: TWM_SETUP_FORCE=1 make setup"
  log "ok: $VENV is ready (python: .venv/bin/python, CLI: .venv/bin/twm)"
}

main() {
  local t0=$SECONDS
  if command -v flock >/dev/null 2>&1; then # two `make test` at once in one tree: set up one after the other
    exec 9>"$ROOT/.setup.lock"
    flock 9
  fi
  check_prereqs
  case "${1:-}" in
    --check-prereqs) return 0 ;;
    --check)
      CHECK_ONLY=1
      venv_python_ok || die "no usable $VENV; run make setup"
      install_python_deps
      build_twm_msgs
      install_project_packages
      [[ ${#STALE[@]} -eq 0 ]] || die "not up to date: ${STALE[*]}; run make setup"
      log "everything up to date"
      return 0
      ;;
    "") ;;
    *) die "unknown argument '$1'" "usage: scripts/setup.sh [--check | --check-prereqs]" ;;
  esac
  apt_packages
  make_venv
  install_python_deps
  build_twm_msgs
  install_project_packages
  link_data_files
  verify
  log "done in $((SECONDS - t0)) s"
}

main "$@"
