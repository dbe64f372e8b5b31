"""Provenance of inputs: content hashes and the paths a spec records.

Every block a command writes lists the files it was computed from (path, sha256, how it
was read), so ``diff`` and a reviewer can tell whether two specs came from the same data.
"""
from __future__ import annotations

import hashlib
import os
from dataclasses import dataclass


def file_sha256(path: str) -> str:
    """The content hash that provenance records carry for an input file."""
    from auvmodel.parsers.textfile import check_regular
    check_regular(path)             # a FIFO would block here, a device never end
    digest = hashlib.sha256()
    with open(path, "rb") as fh:            # in blocks: a huge sweep is not held twice
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def folder_sha256(path: str) -> str:
    """The content hash of a folder input (a ROS 2 bag folder): every regular file below
    it, in sorted order, by its relative name and its bytes."""
    from pathlib import Path
    root = Path(path)
    digest = hashlib.sha256()
    for f in sorted(root.rglob("*")):
        if f.is_file():
            digest.update(f.relative_to(root).as_posix().encode() + b"\0")
            digest.update(bytes.fromhex(file_sha256(str(f))))
    return digest.hexdigest()


def display_path(path: str) -> str:
    """A path as the spec records it: relative to the working folder when below it."""
    rel = os.path.relpath(path)
    return path if rel.startswith("..") else rel


@dataclass(frozen=True)
class InputFile:
    """One input file as provenance records it."""
    path: str
    sha256: str
    read_as: str

    @classmethod
    def of(cls, path: str, read_as: str) -> "InputFile":
        return cls(str(path), file_sha256(path), read_as)

    def record(self) -> dict:
        return {"path": display_path(self.path), "sha256": self.sha256, "read_as": self.read_as}
