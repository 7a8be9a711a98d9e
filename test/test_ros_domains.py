"""The tests' own domain reservation (test/ros_domains.py)."""

import fcntl
import os
import tempfile
from pathlib import Path

import pytest
from ros_domains import DOMAINS_ENV, domain_ids, reserve_domain_id


def test_every_test_runs_in_a_reserved_private_domain() -> None:
    # This test does not ask for ros_env: the autouse fixture must have set the
    # domain anyway, and hold its lock (another taker would block).
    assert os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    domain = int(os.environ["ROS_DOMAIN_ID"])
    assert domain in domain_ids()
    lock = Path(tempfile.gettempdir()) / f"psp_ros_test_domain_{domain}.lock"
    with lock.open("a") as f, pytest.raises(BlockingIOError):
        fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
    with reserve_domain_id() as other:  # and a second reservation gets another id
        assert other != domain


@pytest.mark.parametrize(("text", "ids"), [("", range(1, 102)), ("90-99", range(90, 100)),
                                           (" 42 ", range(42, 43))])
def test_the_range_can_be_narrowed(text: str, ids: range) -> None:
    assert domain_ids({DOMAINS_ENV: text}) == ids


@pytest.mark.parametrize("text", ["99-90", "a-b", "170-179", "0-10", "-3"])
def test_a_bad_range_says_what_is_expected(text: str) -> None:
    with pytest.raises(RuntimeError, match=rf"{DOMAINS_ENV}=.*expected FIRST-LAST within "
                                           r"1-101"):
        domain_ids({DOMAINS_ENV: text})
