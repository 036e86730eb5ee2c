from setuptools import setup

package_name = "twm_interface"

setup(
    name=package_name,
    version="0.1.0",
    packages=[package_name],
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="twm-emu team",
    maintainer_email="twm-emu@example.invalid",
    description="twm-emu input declarations: fields with type, unit and allowed range, one checker, input counts.",
    license="TBD",
    extras_require={"test": ["pytest"]},
)
