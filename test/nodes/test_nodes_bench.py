"""``psp-ros bench distributed`` names the transport its figures were measured on."""

from __future__ import annotations

from psp_ros.cli.bench_distributed import transport_in_use


def test_transport_in_use_follows_the_environment() -> None:
    assert transport_in_use({}) == "UDPv4"
    assert transport_in_use({"FASTDDS_BUILTIN_TRANSPORTS": "SHM"}) == "SHM"
    # rmw_fastrtps installs shared memory + UDPv4 itself for the LOCALHOST range.
    local = {"ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST", "FASTDDS_BUILTIN_TRANSPORTS": "UDPv4"}
    assert transport_in_use(local).startswith("SHM+UDPv4")
    assert transport_in_use({"ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET"}) == "UDPv4"
