from pathlib import Path

from setuptools import find_packages, setup

package_name = "quad_bringup"


def share_tree(directory, pattern):
    """data_files installing `directory`'s files matching `pattern` (subdirectories kept) to share/<package>/."""
    groups = {}
    for path in sorted(Path(directory).rglob(pattern)):
        groups.setdefault(str(Path("share", package_name, path.parent)), []).append(str(path))
    return sorted(groups.items())


setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test", "test.*"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        # Shipped scenarios (scenarios/thesis/ included) and campaign specs: found through the
        # ament index when installed (quad_bringup.run.scenarios_dir, campaign.cli.campaigns_dir).
        *share_tree("scenarios", "*.yaml"),
        *share_tree("campaigns", "*.yaml"),
    ],
    python_requires=">=3.11",
    install_requires=[
        "numpy",
        "scipy",
        "pyyaml",
        "numba",
        "rosbags",
        "mcap",
        "zstandard",
        "matplotlib",
        "dask",
        "distributed",
        "pyarrow",
        "tqdm",
    ],
    zip_safe=True,
    maintainer="quadft maintainers",
    maintainer_email="maintainers@quadft.invalid",
    description="Scenario bring-up, the quad command-line interface, bag recording, plots and reports for quadft.",
    license="Apache-2.0",
    extras_require={
        # The live view (`quad run --foxglove`, quad_bringup.foxglove_bridge); a flight and its bag need none of it.
        "live": ["foxglove-sdk"],
        "test": ["pytest", "pytest-timeout", "mcap-ros2-support", "foxglove-sdk"],
    },
    entry_points={
        "console_scripts": [
            "quad = quad_bringup.cli:main",
            "feedforward_node = quad_bringup.feedforward_node:main",
            "command_source_node = quad_bringup.command_source_node:main",
            "foxglove_bridge = quad_bringup.foxglove_bridge:main",
            "recorder = quad_bringup.recorder:main",
            "replay = quad_bringup.replay:main",
        ],
    },
)
