from setuptools import find_packages, setup

package_name = "quad_sim"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test", "test.*"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
    ],
    python_requires=">=3.11",
    install_requires=["numpy", "pyyaml", "numba"],
    zip_safe=True,
    maintainer="quadft maintainers",
    maintainer_email="maintainers@quadft.invalid",
    description="Quadcopter rigid-body simulator node with actuator fault injection for quadft.",
    license="Apache-2.0",
    extras_require={"test": ["pytest", "pytest-timeout"]},
    entry_points={
        "console_scripts": [
            "sim_node = quad_sim.node:main",
        ],
    },
)
