import os

from setuptools import setup

package_name = "twm_tools"


def python_packages(root):
    """Every directory under ``root`` that holds Python modules, ``__init__.py`` or not.

    ``find_packages`` would silently drop a sub-package that lacks ``__init__.py`` from a non-editable
    (colcon) install; this keeps the installed tree equal to the source tree.
    """
    found = []
    for path, dirs, files in os.walk(root):
        dirs[:] = sorted(d for d in dirs if d != "__pycache__" and not d.startswith("."))
        if any(f.endswith(".py") for f in files):
            found.append(path.replace(os.sep, "."))
    return found


setup(
    name=package_name,
    version="0.1.0",
    packages=python_packages(package_name),
    # scenario files, read with importlib.resources (also from an editable install)
    package_data={package_name: ["scenarios/*.yaml"]},
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="twm-emu team",
    maintainer_email="twm-emu@example.invalid",
    description="twm-emu tools: recorder, replay, Rerun conversion, scenarios and the twm command line.",
    license="TBD",
    extras_require={"test": ["pytest"]},
    entry_points={
        "console_scripts": [
            "twm = twm_tools.cli:main",
            "twm_recorder = twm_tools.recorder:main",
            "twm_replay = twm_tools.replay:main",
            "twm_plant = twm_tools.plant_node:main",
        ],
    },
)
