"""Installs psp_ros as an ament_python package (console scripts, share/ data)."""

from pathlib import Path

from setuptools import find_packages, setup

PACKAGE = "psp_ros"
HERE = Path(__file__).parent


def share_tree(folder: str) -> list[tuple[str, list[str]]]:
    """data_files entries that install ``folder`` under share/psp_ros/, keeping its layout."""
    entries: dict[str, list[str]] = {}
    for path in sorted((HERE / folder).rglob("*")):
        if path.is_file() and "__pycache__" not in path.parts and "build" not in path.parts:
            rel = path.relative_to(HERE)
            entries.setdefault(f"share/{PACKAGE}/{rel.parent}", []).append(str(rel))
    return sorted(entries.items())


setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test", "test.*"]),
    package_data={PACKAGE: ["monitor/page.html"]},  # the monitor's page
    python_requires=">=3.11",
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        *share_tree("config"),
        *share_tree("launch"),
        *share_tree("msg_schemas"),
    ],
    # The Python libraries psp_ros imports (test/test_manifests.py keeps this list and
    # package.xml's in step with the imports). The ROS 2 packages (rclpy, the message
    # packages, psp_ros_msgs) are not here: they come from the ROS 2 install (rosdep,
    # package.xml) or, on the make path, from the ros-* wheels of requirements.lock.
    install_requires=["numpy", "numba", "pymunk>=7", "pyyaml", "matplotlib", "tqdm",
                      "rosbags", "gymnasium", "pettingzoo", "websockets"],
    # pip install '.[rl]': what examples/ppo_selfplay.py and `psp-ros bench env`'s vector
    # env figure need besides the env (CleanRL's PettingZoo recipe)
    extras_require={"rl": ["supersuit>=3.9"]},
    zip_safe=True,
    maintainer="psp_ros developers",
    description="Policy Search Planning for multi-agent cooperation on ROS 2",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "psp-ros = psp_ros.cli.main:main",
            "psp-ros-referee = psp_ros.ros.boot:referee",
            "psp-ros-player = psp_ros.ros.boot:player",
            "psp-ros-players = psp_ros.ros.boot:players",
            "psp-ros-opponent = psp_ros.ros.boot:opponent",
        ],
    },
)
