from setuptools import find_packages, setup

package_name = "twm_joint"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="twm-emu team",
    maintainer_email="twm-emu@example.invalid",
    description="Robot joints on the emulated motors: ros2_control's topic-based hardware contract.",
    license="TBD",
    extras_require={"test": ["pytest"]},
    entry_points={
        "console_scripts": ["twm_joint = twm_joint.node:main"],
    },
)
