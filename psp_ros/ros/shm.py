"""The shared-memory files Fast DDS leaves in /dev/shm when a process dies.

With ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` (the tests, or a user's choice) Fast
DDS carries data through shared memory: each participant maps segments and ports,
``/dev/shm/fastdds_*`` and their semaphores ``/dev/shm/sem.fastdds_*``. A process that
exits normally removes its own; one that is killed (SIGKILL, a crash: the respawn and
orphan tests do both on purpose) leaves them behind, some 50 files and 1-2 MB for a
player, in memory until the machine reboots. ``fastdds shm clean`` would remove part of them
(those with a free lock file; most ports have none), and the copy of it in the wheels
does not start without psutil.

A file here is a leftover when no live process has it open or mapped, as /proc says
for every process of this user, and, if it has a lock file (``NAME_el``, ``NAME_sl``:
Fast DDS's own test of a live owner), nobody holds that lock. Files of other users,
and anything not named like Fast DDS's, are never touched. The file list is read
before the processes, so a file created while the scan runs is not seen, and one
created before it is held by its creator. A process whose maps /proc does not show
(not dumpable: on these VMs only PID 1, the VM's init) is taken to hold none.
"""

from __future__ import annotations

import fcntl
import os
from pathlib import Path

SHM_DIR = Path("/dev/shm")
PROC_DIR = Path("/proc")
_PREFIXES = ("fastdds_", "sem.fastdds_")


def _shm_name(target: str, shm_dir: Path) -> str | None:
    """The file name in ``shm_dir`` that a link or mapping ``target`` refers to."""
    target = target.removesuffix(" (deleted)")
    head, _, name = target.rpartition("/")
    return name if head == str(shm_dir) else None


def files_in_use(shm_dir: Path = SHM_DIR, proc_dir: Path = PROC_DIR) -> set[str]:
    """Names of the files in ``shm_dir`` that a process of this user has open or mapped
    (a process that exits during the scan, or that /proc does not show, holds none)."""
    uid = os.getuid()
    used: set[str] = set()
    shm_dir = shm_dir.resolve()  # /proc names files by their real paths
    for entry in proc_dir.iterdir():
        if not entry.name.isdigit():
            continue
        try:
            if entry.stat().st_uid != uid and uid != 0:
                continue
            for line in (entry / "maps").read_text().splitlines():
                fields = line.split(maxsplit=5)  # address perms offset dev inode path
                if len(fields) == 6 and (name := _shm_name(fields[5], shm_dir)):
                    used.add(name)
            for fd in (entry / "fd").iterdir():
                try:
                    name = _shm_name(os.readlink(fd), shm_dir)
                except FileNotFoundError:  # closed while we looked
                    continue
                if name is not None:
                    used.add(name)
        except (FileNotFoundError, ProcessLookupError, PermissionError):
            continue  # gone, or not ours to read
    return used


def leftover_files(shm_dir: Path = SHM_DIR, proc_dir: Path = PROC_DIR) -> list[Path]:
    """This user's Fast DDS files in ``shm_dir`` that no live process holds, sorted."""
    uid = os.getuid()
    try:
        names = [p for p in shm_dir.iterdir() if p.name.startswith(_PREFIXES)]
    except OSError:
        return []
    candidates = []
    for p in names:
        try:
            if p.is_file() and p.stat().st_uid == uid:
                candidates.append(p)
        except OSError:
            continue  # removed by its owner while we looked
    if not candidates:
        return []
    used = files_in_use(shm_dir, proc_dir)
    return sorted(p for p in candidates if p.name not in used and not _locked(p))


def _locked(path: Path) -> bool:
    """Whether someone holds the lock file of ``path``'s segment or port (``X_el`` or
    ``X_sl`` for the files ``X``, ``X_el``, ``X_sl`` and ``sem.X_mutex``)."""
    base = path.name.removeprefix("sem.").removesuffix("_mutex")
    base = base.removesuffix("_el").removesuffix("_sl")
    for lock in (path.with_name(base + "_el"), path.with_name(base + "_sl")):
        try:
            with lock.open("rb") as f:
                fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except FileNotFoundError:
            continue
        except OSError:
            return True
    return False


def remove_leftovers(shm_dir: Path = SHM_DIR, proc_dir: Path = PROC_DIR) -> int:
    """Remove ``leftover_files``; how many were removed."""
    removed = 0
    for path in leftover_files(shm_dir, proc_dir):
        try:
            path.unlink()
        except OSError:
            continue
        removed += 1
    return removed
