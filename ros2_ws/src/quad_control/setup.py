from glob import glob

from setuptools import find_packages, setup

package_name = "quad_control"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test", "test.*"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        # designs.yaml and the committed gain files: found through the ament index when installed
        # (quad_control.gains.catalogue.PACKAGE_DIR, quad_msgs_py.package_data).
        ("share/" + package_name, ["package.xml", "designs.yaml"]),
        ("share/" + package_name + "/gains", sorted(glob("gains/*.yaml")) + ["gains/REPORT.md"]),
    ],
    python_requires=">=3.11",
    # What a flight needs: loading, re-verifying (numpy) and flying the committed gain files; no solver.
    install_requires=["numpy", "scipy", "pyyaml", "numba"],
    zip_safe=True,
    maintainer="quadft maintainers",
    maintainer_email="maintainers@quadft.invalid",
    description="Nominal and fault-tolerant quadcopter controllers for quadft.",
    license="Apache-2.0",
    extras_require={
        # `quad synth` (quad_control.synthesis builders): the LMI and H-infinity solvers. Never imported in flight.
        "synthesis": ["cvxpy", "clarabel", "control", "slycot"],
        "test": ["pytest", "pytest-timeout", "cvxpy", "clarabel", "control", "slycot"],
    },
    entry_points={
        "console_scripts": [
            "controller_node = quad_control.node:main",
        ],
    },
)
