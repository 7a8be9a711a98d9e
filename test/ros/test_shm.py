"""psp_ros.ros.shm: which Fast DDS files of /dev/shm a dead process left behind.

Real processes hold the files, the way Fast DDS does (open, mapped, a flock on the
lock file), in a private folder standing for /dev/shm; /proc is the real one.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
from collections.abc import Iterator
from pathlib import Path

import pytest

from psp_ros.ros.shm import files_in_use, leftover_files, remove_leftovers

# Holds argv[1] open, argv[2] mapped (then its descriptor closed) and a shared flock
# on argv[3], then says so and sleeps until killed.
HOLDER = textwrap.dedent("""
    import fcntl, mmap, sys, time
    opened = open(sys.argv[1], "rb")
    with open(sys.argv[2], "r+b") as f:
        mapped = mmap.mmap(f.fileno(), 0)
    lock = open(sys.argv[3], "rb")
    fcntl.flock(lock, fcntl.LOCK_SH)
    print("holding", flush=True)
    time.sleep(600)
""")


@pytest.fixture
def shm_dir(tmp_path: Path) -> Path:
    d = tmp_path / "shm"
    d.mkdir()
    for name in ("fastdds_port7001", "fastdds_0123456789abcdef", "fastdds_port7002",
                 "fastdds_port7002_el", "fastdds_port7003", "sem.fastdds_port7003_mutex",
                 "fastdds_port7004", "fastdds_port7004_el", "sem.fastdds_port7004_mutex",
                 "other_program_segment"):
        (d / name).write_bytes(b"\0" * 4096)
    return d


@pytest.fixture
def holder(shm_dir: Path) -> Iterator[subprocess.Popen[str]]:
    proc = subprocess.Popen(
        [sys.executable, "-c", HOLDER, str(shm_dir / "fastdds_port7001"),
         str(shm_dir / "fastdds_0123456789abcdef"), str(shm_dir / "fastdds_port7002_el")],
        stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout is not None and proc.stdout.readline() == "holding\n"
        yield proc
    finally:
        proc.kill()
        proc.wait(timeout=10)


def names(paths: list[Path]) -> list[str]:
    return [p.name for p in paths]


def test_files_a_live_process_has_open_or_mapped_are_in_use(
        shm_dir: Path, holder: subprocess.Popen[str]) -> None:
    used = files_in_use(shm_dir)
    assert {"fastdds_port7001", "fastdds_0123456789abcdef", "fastdds_port7002_el"} <= used
    assert "fastdds_port7003" not in used


def test_only_unheld_fast_dds_files_are_leftovers(
        shm_dir: Path, holder: subprocess.Popen[str]) -> None:
    # 7001 open, the segment mapped; 7002 itself is unheld but its lock is held (a live
    # owner, Fast DDS's own test). 7003 and 7004 (its lock free) belong to no one;
    # the other program's file is never ours to judge.
    assert names(leftover_files(shm_dir)) == [
        "fastdds_port7003", "fastdds_port7004", "fastdds_port7004_el",
        "sem.fastdds_port7003_mutex", "sem.fastdds_port7004_mutex"]


def test_when_the_holder_dies_everything_it_held_is_removed(
        shm_dir: Path, holder: subprocess.Popen[str]) -> None:
    holder.kill()
    holder.wait(timeout=10)
    assert remove_leftovers(shm_dir) == 9
    assert sorted(p.name for p in shm_dir.iterdir()) == ["other_program_segment"]
    assert remove_leftovers(shm_dir) == 0


def test_a_missing_folder_has_no_leftovers(tmp_path: Path) -> None:
    assert leftover_files(tmp_path / "absent") == []
    assert remove_leftovers(tmp_path / "absent") == 0


def test_a_folder_reached_through_a_symlink_is_judged_by_its_real_files(
        shm_dir: Path, holder: subprocess.Popen[str], tmp_path: Path) -> None:
    link = tmp_path / "link"
    link.symlink_to(shm_dir)  # /proc shows the real path of what the holder has open
    assert names(leftover_files(link)) == names(leftover_files(shm_dir))
