"""Every ament_python package declares in package.xml what its code imports, and keeps to the architecture.

Architecture (docs/DESIGN.md): the physics core (twm_model.physics) and the driver logic (twm_driver_emu.driver)
never import rclpy or message packages; neither node package imports the other, twm_tools, or the
recording/viewing libraries (MCAP, rosbags, Rerun) -- those live in twm_tools.
"""

import ast
import pathlib
import subprocess
import sys

import pytest
from catkin_pkg.package import parse_package

ROOT = pathlib.Path(__file__).resolve().parents[1]
SRC = ROOT / "ros_ws" / "src"
PY_PACKAGES = sorted(p.parent.name for p in SRC.glob("*/setup.py"))

# import name -> package.xml key, for modules whose key is not the import name itself
ROSDEP_KEYS = {
    "numpy": "python3-numpy",
    "scipy": "python3-scipy",
    "yaml": "python3-yaml",
    "numba": "python3-numba",
    "matplotlib": "python3-matplotlib",
    "tqdm": "python3-tqdm",
    "pytest": "python3-pytest",
    "catkin_pkg": "python3-catkin-pkg",
    "mcap": "python3-mcap-pip",
    "mcap_ros2": "python3-mcap-ros2-support-pip",
    "rosbags": "python3-rosbags-pip",
    "rerun": "python3-rerun-sdk-pip",
    "hypothesis": "python3-hypothesis",
    "zstandard": "python3-zstandard",
    "lz4": "python3-lz4",
    "pyarrow": "python3-pyarrow-pip",
    "dask": "python3-dask",
    "distributed": "python3-distributed",
}
# ROS packages whose import name is the package name
ROS_PACKAGES = {
    "rclpy", "std_msgs", "std_srvs", "sensor_msgs", "diagnostic_msgs", "rosgraph_msgs", "builtin_interfaces",
    "ament_index_python", "twm_msgs", "twm_interface", "twm_model", "twm_driver_emu", "twm_tools", "twm_joint",
}  # fmt: skip
IMPLICIT = {"setuptools"}  # ament_python builds with setuptools; every ROS Python install has it

FORBIDDEN_IN_PURE_CORE = {"rclpy", "rcl_interfaces", "builtin_interfaces", "twm_msgs"}  # plus any *_msgs
FORBIDDEN_IN_NODE_PACKAGES = {"mcap", "mcap_ros2", "rosbags", "rerun", "twm_tools"}


def python_files(path):
    return sorted(p for p in path.rglob("*.py") if "__pycache__" not in p.parts)


def top_level_imports(path):
    """Absolute top-level module names imported anywhere in a file (also inside functions and try blocks)."""
    tree = ast.parse(path.read_text(), filename=str(path))
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.split(".")[0])
    return names


def third_party(names, own, local_modules=()):
    return {n for n in names if n not in sys.stdlib_module_names and n != own and n not in local_modules}


def manifest_key(module):
    if module in ROSDEP_KEYS:
        return ROSDEP_KEYS[module]
    if module in ROS_PACKAGES or module.endswith(("_msgs", "_srvs", "_interfaces")):
        return module
    pytest.fail(f"import of {module!r}: add its package.xml key to ROSDEP_KEYS in {pathlib.Path(__file__).name}")


@pytest.mark.parametrize("pkg", PY_PACKAGES)
def test_code_imports_are_declared_as_exec_dependencies(pkg):
    manifest = parse_package(str(SRC / pkg / "package.xml"))
    declared = {d.name for d in manifest.exec_depends}
    missing = {}
    for f in python_files(SRC / pkg / pkg):
        for module in third_party(top_level_imports(f), pkg) - IMPLICIT:
            key = manifest_key(module)
            if key not in declared:
                missing.setdefault(key, []).append(str(f.relative_to(SRC)))
    assert not missing, f"{pkg}/package.xml lacks <exec_depend> for: {missing}"


@pytest.mark.parametrize("pkg", PY_PACKAGES)
def test_test_imports_are_declared(pkg):
    manifest = parse_package(str(SRC / pkg / "package.xml"))
    declared = {d.name for d in manifest.exec_depends} | {d.name for d in manifest.test_depends}
    test_dir = SRC / pkg / "test"
    local = {p.stem for p in python_files(test_dir)} | {"conftest"}
    missing = {}
    for f in python_files(test_dir):
        for module in third_party(top_level_imports(f), pkg, local) - IMPLICIT:
            key = manifest_key(module)
            if key not in declared:
                missing.setdefault(key, []).append(f.name)
    assert not missing, f"{pkg}/package.xml lacks <test_depend> for: {missing}"


@pytest.mark.parametrize("pkg", PY_PACKAGES)
def test_declared_ros_dependencies_exist_in_this_install(pkg):
    """Every ROS package a manifest names is importable or indexed here (catches typos in package.xml)."""
    from ament_index_python.packages import PackageNotFoundError, get_package_share_directory

    manifest = parse_package(str(SRC / pkg / "package.xml"))
    for dep in manifest.exec_depends + manifest.test_depends:
        if dep.name.startswith("python3-"):
            continue
        try:
            get_package_share_directory(dep.name)
        except PackageNotFoundError:
            pytest.fail(f"{pkg} depends on {dep.name}, which is not installed in this environment")


PURE_CORES = [("twm_model", "physics"), ("twm_driver_emu", "driver"), ("twm_interface", ""), ("twm_joint", "core")]


@pytest.mark.parametrize(("pkg", "sub"), PURE_CORES)
def test_pure_core_never_imports_ros(pkg, sub):
    core = SRC / pkg / pkg / sub
    files = python_files(core) if core.is_dir() else [f for f in [core.with_suffix(".py")] if f.is_file()]
    for f in files:
        bad = {
            n for n in top_level_imports(f) if n in FORBIDDEN_IN_PURE_CORE or n.endswith(("_msgs", "_srvs"))
        }
        assert not bad, f"{f.relative_to(SRC)} imports {sorted(bad)}: the {pkg}.{sub} core must stay ROS-free"


@pytest.mark.parametrize(("pkg", "sub"), PURE_CORES)
def test_pure_core_does_not_load_ros_when_imported(pkg, sub):
    core = SRC / pkg / pkg / sub
    modules = [f"{pkg}.{sub}"] if core.with_suffix(".py").is_file() else []
    if core.is_dir():
        modules += [
            ".".join(f.relative_to(SRC / pkg).with_suffix("").parts).removesuffix(".__init__")
            for f in python_files(core)
        ]
    code = (
        "import importlib, sys\n"
        f"for m in {modules!r}: importlib.import_module(m)\n"
        "print(sorted(m for m in sys.modules if m.split('.')[0] == 'rclpy' or m.split('.')[0].endswith('_msgs')))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]", f"importing {modules} loads ROS modules: {out.stdout}"


NODE_PACKAGES = {"twm_model", "twm_driver_emu", "twm_joint"}


@pytest.mark.parametrize("pkg", sorted(NODE_PACKAGES))
def test_node_packages_stay_independent(pkg):
    other = NODE_PACKAGES - {pkg}
    forbidden = FORBIDDEN_IN_NODE_PACKAGES | other
    for f in python_files(SRC / pkg / pkg):
        bad = top_level_imports(f) & forbidden
        assert not bad, f"{f.relative_to(SRC)} imports {sorted(bad)}; cross-node and MCAP/Rerun code goes in twm_tools"
    manifest = parse_package(str(SRC / pkg / "package.xml"))
    deps = {d.name for d in manifest.exec_depends + manifest.build_depends}
    bad_keys = deps & ({ROSDEP_KEYS[m] for m in FORBIDDEN_IN_NODE_PACKAGES if m in ROSDEP_KEYS} | forbidden)
    assert not bad_keys, f"{pkg}/package.xml depends on {sorted(bad_keys)}"
