"""``build``'s output folder, replaced as one set: wholly the old outputs or wholly the new.

A build writes into a fresh sibling folder ``.NAME.build-new-*`` and, once every output is
there, swaps it with ``NAME`` in one atomic step (Linux ``renameat2(RENAME_EXCHANGE)``); the
old set, now in the sibling, is then removed.  Where the exchange is unavailable the swap is
two renames (``NAME`` → ``.NAME.build-old-*``, the new folder → ``NAME``); a build killed
between them leaves no ``NAME``, and the next build renames the old set back before it
starts.  Leftover sibling folders of killed builds are removed by the next build into the
same folder, under the folder's lock ``.NAME.lock`` (two builds into one folder run one after
the other).

The record ``.auvmodel-build`` in the folder lists the files the build produced.  The next
build replaces exactly those (one it no longer produces, such as an export withheld by a
failing gate, is gone from the new set); every other file or folder in it — the user's own —
is carried over into the new set unchanged (hard links, else copies).  A folder without a
record (an earlier version's, or made by hand) gives up only the files named as this build
names its outputs.  Neither the manifest nor any file it names may lie inside the folder
(the swap would replace them): refused.
"""
from __future__ import annotations

import json
import os
import secrets
import shutil
import tempfile
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

from auvmodel.parsers.errors import AuvModelError

from auvmodel.pipeline.core.atomic import (OutputSet, _umask, acquire_lock, current_output_set,
                                           release_lock,
                                           exchange_directories, fsync_directory)

RECORD = ".auvmodel-build"


@dataclass
class StagedFolder:
    """Where a build writes (``stage``) and where its outputs end up (``final``)."""
    final: Path
    stage: Path
    previous: frozenset[str] | None          # the files the last build wrote, if it recorded
    inputs: list[str] = field(default_factory=list)
    claims: set[str] = field(default_factory=set)    # names of this build's outputs

    def replaced(self, name: str) -> bool:
        """Whether the old folder's ``name`` is build's own (replaced, not carried over)."""
        if name == RECORD:
            return True
        return name in self.previous if self.previous is not None else name in self.claims

    def final_path(self, path: str | Path) -> str:
        """A path inside the staging folder as it will be once swapped in."""
        rel = os.path.relpath(path, self.stage)
        return str(self.final / rel) if not rel.startswith("..") else str(path)

    def add_input(self, path: str | Path) -> None:
        """An input of the build: refused if it lies inside the output folder."""
        refuse_input_inside(path, self.final)
        self.inputs.append(str(path))


def _inside(path: str | Path, folder: Path) -> bool:
    real, top = os.path.realpath(path), os.path.realpath(folder)
    return real == top or real.startswith(top.rstrip(os.sep) + os.sep)


def refuse_input_inside(path: str | Path, folder: Path) -> None:
    if _inside(path, folder):
        raise AuvModelError(f"the input {path} lies inside the output folder {folder}, which "
                            "build replaces as a whole", str(path),
                            hint="give --outdir a folder of its own, e.g. build-out beside "
                                 "the manifest")


def read_record(folder: Path) -> frozenset[str] | None:
    try:
        data = json.loads((folder / RECORD).read_text(encoding="utf-8"))
        return frozenset(str(f) for f in data["files"])
    except (OSError, ValueError, KeyError, TypeError):
        return None


@contextmanager
def staged_folder(outdir: str | Path, inputs=()):
    """A ``StagedFolder`` to write into; on leaving without an error its ``stage`` becomes
    ``outdir`` in one step (with the user's files carried over).  On an error (or a kill)
    ``outdir`` is untouched."""
    # a symlinked folder is replaced where it lives, the link left pointing at it
    final = Path(os.path.realpath(outdir))
    if final.exists() and not final.is_dir():
        raise AuvModelError("--outdir is not a folder", str(outdir),
                            hint="give the folder the outputs go to (created if missing)")
    if _inside(os.getcwd(), final):
        raise AuvModelError("--outdir is the current folder or one of its parents, which "
                            "build replaces as a whole", str(outdir),
                            hint="give a folder of its own, e.g. --outdir build-out")
    for p in inputs:
        refuse_input_inside(p, final)
    final.parent.mkdir(parents=True, exist_ok=True)
    lock = acquire_lock(final)
    try:
        _recover(final)
        previous = read_record(final)
        # named before it exists, so that the clean-up below covers it from its first moment
        stage = final.parent / f".{final.name}.build-new-{os.getpid()}-{secrets.token_hex(4)}"
        try:
            os.mkdir(stage, 0o700)
            os.chmod(stage, final.stat().st_mode & 0o7777 if final.exists()
                     else 0o777 & ~_umask())
            folder = StagedFolder(final, stage, previous, list(map(str, inputs)))
            with OutputSet(inputs):          # the build's files, renamed into the stage
                yield folder
            produced = sorted(p.name for p in stage.iterdir())
            folder.claims.update(produced)
            _carry_over(final, stage, folder)
            _write_record(stage / RECORD, produced)
            fsync_directory(stage)
            _swap_in(stage, final)
            outer = current_output_set()
            if outer is not None:                # the command's set: this folder is written
                outer.committed.append(str(final))
        finally:
            shutil.rmtree(stage, ignore_errors=True)     # after the swap: the old set
    finally:
        if lock is not None:
            release_lock(lock, final)


def _write_record(path: Path, files: list[str]) -> None:
    with open(path, "w", encoding="utf-8") as fh:     # the stage is private: no temporary
        fh.write(json.dumps({"files": files}, indent=1) + "\n")
        fh.flush()
        os.fsync(fh.fileno())


def _carry_over(final: Path, stage: Path, folder: StagedFolder) -> None:
    """The old folder's entries that are not build's own → the new set, unchanged."""
    if not final.is_dir():
        return
    for entry in final.iterdir():
        if folder.replaced(entry.name):
            continue
        target = stage / entry.name
        if entry.is_symlink():
            os.symlink(os.readlink(entry), target)
        elif entry.is_dir():
            shutil.copytree(entry, target, symlinks=True, copy_function=_link_or_copy)
        else:
            _link_or_copy(entry, target)


def _link_or_copy(src, dst) -> None:
    try:
        os.link(src, dst)
    except OSError:
        shutil.copy2(src, dst)


def _swap_in(stage: Path, final: Path) -> None:
    if not final.exists():
        os.rename(stage, final)                 # the folder appears whole
    elif not exchange_directories(stage, final):
        # two renames: a kill between them leaves no ``final`` and the old set in ``old``,
        # which the next build's _recover renames back
        old = Path(tempfile.mkdtemp(prefix=f".{final.name}.build-old-", dir=final.parent))
        os.rmdir(old)
        os.rename(final, old)
        os.rename(stage, final)
        shutil.rmtree(old, ignore_errors=True)
    fsync_directory(final.parent)


def _recover(final: Path) -> None:
    """Undo what a killed build left: its old set back in place (fallback swap cut short),
    its staging folders removed.  Runs under the folder's lock."""
    leftovers = sorted(final.parent.glob(f".{final.name}.build-*"))
    olds = [p for p in leftovers if p.name.startswith(f".{final.name}.build-old-")]
    if not final.exists() and olds:
        os.rename(olds[0], final)
        leftovers.remove(olds[0])
    for p in leftovers:
        shutil.rmtree(p, ignore_errors=True)
