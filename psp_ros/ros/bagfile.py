"""Opening a rosbag2 folder with ``rosbags``, with one line saying why it is no bag:
``psp-ros bag info|play|render`` and ``psp-ros monitor BAG_DIR`` share it."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml


class BagError(ValueError):
    """A folder that is not a readable bag: one line, exit code 2."""


def open_bag(path: Path) -> Any:
    """An opened ``rosbags`` Reader of the rosbag2 folder ``path`` (close it), or
    BagError saying why it is none: a file of a bag, no such folder, no metadata.yaml,
    a damaged or unfinished bag."""
    from rosbags.rosbag2 import Reader

    if path.is_file() and (path.parent / "metadata.yaml").is_file():
        raise BagError(f"{path} is a file of a bag: give its folder, {path.parent}")
    if not (path / "metadata.yaml").is_file():
        what = "no such folder" if not path.exists() else "no metadata.yaml in it"
        raise BagError(f"{path} is not a rosbag2 folder ({what})")
    try:
        meta = yaml.safe_load((path / "metadata.yaml").read_text())
        info = meta.get("rosbag2_bagfile_information") if isinstance(meta, dict) else None
        if not isinstance(info, dict):
            raise ValueError("its metadata.yaml holds no rosbag2_bagfile_information")
        reader = Reader(path)
        reader.open()
    except Exception as exc:  # rosbags raises its own errors for damaged bags
        why = " ".join(str(exc).split()) or type(exc).__name__
        raise BagError(f"{path} is damaged or unfinished (a recorder that was killed "
                       f"leaves no readable bag): {why[:200]}") from None
    return reader
