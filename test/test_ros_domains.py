"""The tests' own domain reservation (test/ros_domains.py)."""

import os

import pytest
from ros_domains import DOMAINS_ENV, domain_ids, reserve_domain_id


def test_every_test_runs_in_a_reserved_private_domain(ros_env: dict[str, str]) -> None:
    assert os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    assert int(os.environ["ROS_DOMAIN_ID"]) in domain_ids()
    # held for this test: a second reservation never gets the same id
    with reserve_domain_id() as other:
        assert other != int(ros_env["ROS_DOMAIN_ID"])


@pytest.mark.parametrize(("text", "ids"), [("", range(1, 102)), ("170-179", range(170, 180)),
                                           (" 42 ", range(42, 43))])
def test_the_range_can_be_narrowed(text: str, ids: range) -> None:
    assert domain_ids({DOMAINS_ENV: text}) == ids


@pytest.mark.parametrize("text", ["170-160", "a-b", "200-240", "-3"])
def test_a_bad_range_says_what_is_expected(text: str) -> None:
    with pytest.raises(RuntimeError, match=rf"{DOMAINS_ENV}=.*expected FIRST-LAST"):
        domain_ids({DOMAINS_ENV: text})
