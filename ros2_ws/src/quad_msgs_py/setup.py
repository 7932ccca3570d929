from setuptools import find_packages, setup

package_name = "quad_msgs_py"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test", "test.*"]),
    # The Fast DDS profile quad_msgs_py.isolation gives every graph (loopback-only transport).
    package_data={package_name: ["fastdds_loopback.xml"]},
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
    ],
    python_requires=">=3.11",
    install_requires=["numpy", "rosbags", 'backports.zstd; python_version < "3.14"'],
    zip_safe=True,
    maintainer="quadft maintainers",
    maintainer_email="maintainers@quadft.invalid",
    description="Shared message helpers for quadft: topic names, QoS profiles and conversions between numpy state and ROS 2 messages, plus rosbag I/O.",
    license="Apache-2.0",
    extras_require={"test": ["pytest", "pytest-timeout"]},
    entry_points={
        "console_scripts": [],
    },
)
