"""Atomic output: a temporary file in the target's folder, flushed, then renamed over it.

A failure at any point leaves the old file (or no file) in place, never a half-written one.

Several outputs of one command form an ``OutputSet``: while one is open, ``write_atomic``
stages each file as a temporary beside its target and the set renames them all only when
the command has finished; a failure (an exception, Ctrl-C) removes the temporaries, so a
failing command writes nothing.  The set also knows the command's inputs and refuses to
write over one of them, and holds the advisory locks of the specs it updates until their
new versions are in place (read → compute → rename under one lock).
"""
from __future__ import annotations

import contextvars
import errno
import os
import stat
import tempfile
import time
from pathlib import Path

from auvmodel.parsers.errors import AuvModelError

_CURRENT: contextvars.ContextVar["OutputSet | None"] = contextvars.ContextVar(
    "auvmodel_output_set", default=None)

LOCK_TIMEOUT_S = 300.0          # another command updating the same spec for this long: give up


def write_atomic(path: str | Path, data: str | bytes) -> None:
    """Write ``data`` to ``path`` atomically (staged in the open ``OutputSet``, if any)."""
    current = _CURRENT.get()
    if current is not None:
        current.stage(path, data)
        return
    path = Path(path)
    refuse_non_regular_target(path)
    os.replace(_write_temporary(path, data), path)


def _write_temporary(path: Path, data: str | bytes) -> str:
    """``data`` in a flushed temporary beside ``path``, with the mode ``path`` will have."""
    if not isinstance(data, (str, bytes)):
        raise TypeError(f"cannot write {type(data).__name__} to {path}")
    mode = "wb" if isinstance(data, bytes) else "w"
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as exc:           # a read-only folder, a file where a folder belongs
        raise _write_error(path, exc) from None
    try:
        with os.fdopen(fd, mode, **({} if mode == "wb" else {"encoding": "utf-8",
                                                             "newline": "\n"})) as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        if path.exists():
            os.chmod(tmp, path.stat().st_mode & 0o7777)
        else:
            os.chmod(tmp, 0o666 & ~_umask())
    except OSError as exc:           # the disk is full, the quota exceeded
        _unlink_quietly(tmp)
        raise _write_error(path, exc) from None
    except BaseException:
        _unlink_quietly(tmp)
        raise
    return tmp


def _write_error(path: Path, exc: OSError) -> AuvModelError:
    return AuvModelError(f"cannot write here: {exc.strerror or exc} (nothing was written)",
                         str(path), hint="choose a folder you can write to, with free space")


def refuse_non_regular_target(path: Path) -> None:
    """An output may replace a regular file or nothing: never a device, FIFO or folder
    (as root, renaming over ``/dev/null`` would replace the device with a file)."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return
    except OSError as exc:
        raise AuvModelError(f"cannot write here: {exc.strerror}", str(path),
                            hint="choose another output path") from exc
    if not stat.S_ISREG(st.st_mode):
        what = "a directory" if stat.S_ISDIR(st.st_mode) else (
            "a FIFO" if stat.S_ISFIFO(st.st_mode) else (
                "a device" if stat.S_ISCHR(st.st_mode) or stat.S_ISBLK(st.st_mode)
                else "not a regular file"))
        raise AuvModelError(f"refusing to write over {what}: outputs replace regular files "
                            "only", str(path), hint="give the path of a file to create or "
                            "replace (or leave the option out for stdout where it is offered)")


def same_file(a: str | Path, b: str | Path) -> bool:
    """Whether two paths name one file: the same resolved path, or the same inode."""
    if os.path.realpath(a) == os.path.realpath(b):
        return True
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


class OutputSet:
    """The output files of one command, renamed into place together when it succeeds.

    ``with OutputSet() as outputs:`` makes ``write_atomic`` stage into it; leaving the block
    normally or by ``sys.exit`` commits (renames every staged file), leaving it by any other
    exception removes the staged temporaries.  Sets nest: an inner set commits on its own
    (``build`` commits into its staging folder before swapping it in) and inherits the
    outer one's inputs.  The renames are atomic one by one, not as a set: a command killed
    during its commit may leave some outputs new (``build`` swaps a whole folder instead).
    """

    def __init__(self, inputs=(), in_place=()):
        self._staged: dict[str, tuple[Path, str]] = {}
        self._inputs: list[tuple[str, str]] = []          # (path, what it is)
        self._in_place: list[str] = []
        self._locks: dict[str, int] = {}
        self._parent: OutputSet | None = None
        self._token = None
        self._after_commit: list = []
        self._made_folders: list[Path] = []
        self.committed: list[str] = []
        for p in inputs:
            self.add_input(p)
        for p in in_place:
            self.allow_in_place(p)

    # --- what the command reads ------------------------------------------------------

    def add_input(self, path: str | Path, what: str = "an input") -> None:
        """An input of the command: no output may replace it (``allow_in_place`` aside)."""
        self._inputs.append((str(path), what))

    def allow_in_place(self, path: str | Path) -> None:
        """A spec this command updates in place: the one input it may write."""
        self._in_place.append(os.path.realpath(path))

    def _all_inputs(self):
        s: OutputSet | None = self
        while s is not None:
            yield from s._inputs
            s = s._parent

    def _is_in_place(self, path: Path) -> bool:
        s: OutputSet | None = self
        while s is not None:
            if any(same_file(path, p) for p in s._in_place):
                return True
            s = s._parent
        return False

    def check_target(self, path: str | Path, option: str | None = None) -> None:
        """Refuse ``path`` as an output: not a regular file, or one of the inputs."""
        path = Path(path)
        refuse_non_regular_target(path)
        if not os.path.lexists(path) or self._is_in_place(path):
            return
        for inp, what in self._all_inputs():
            if same_file(path, inp):
                named = f"{option} {path}" if option else str(path)
                raise AuvModelError(f"refusing to write {named}: it is {what} of this "
                                    f"command ({inp}); commands never write over their "
                                    "inputs", str(path),
                                    hint="choose another output path")

    # --- what it writes --------------------------------------------------------------

    def stage(self, path: str | Path, data: str | bytes) -> None:
        path = Path(path)
        self.check_target(path)
        missing = []                     # folders made for it: removed again on abort
        parent = path.absolute().parent
        while not parent.exists() and parent != parent.parent:
            missing.append(parent)
            parent = parent.parent
        self._made_folders.extend(missing)
        key = os.path.abspath(path)
        old = self._staged.pop(key, None)
        if old is not None:
            _unlink_quietly(old[1])
        self._staged[key] = (path, _write_temporary(path, data))

    def after_commit(self, action) -> None:
        """Call ``action()`` once the staged files are in place (``wrote X`` messages)."""
        self._after_commit.append(action)

    def commit(self) -> None:
        """Rename every staged file into place (each rename atomic, in staging order)."""
        while self._staged:
            key = next(iter(self._staged))
            path, tmp = self._staged[key]
            self.check_target(path)      # a folder or device may have appeared meanwhile
            try:
                os.replace(tmp, path)
            except OSError as exc:
                raise _write_error(path, exc) from None
            del self._staged[key]
            self.committed.append(str(path))
        self._made_folders.clear()
        actions, self._after_commit = self._after_commit, []
        for action in actions:
            action()

    def abort(self) -> None:
        for _, tmp in self._staged.values():
            _unlink_quietly(tmp)
        self._staged.clear()
        self._after_commit.clear()
        for folder in sorted(self._made_folders, key=lambda f: -len(f.parts)):  # deepest first
            try:
                folder.rmdir()
            except OSError:
                pass                             # not empty, or not ours any more
        self._made_folders.clear()

    # --- the advisory lock of a spec updated in place ----------------------------------

    def hold_lock(self, path: str | Path) -> None:
        """Hold ``path``'s sidecar lock until this set is committed or aborted.

        The lock is ``.NAME.lock`` beside the spec (``fcntl.flock``, advisory): every
        auvmodel command that reads a spec to update it takes it first, so two concurrent
        updates run one after the other and neither loses the other's sources."""
        real = os.path.realpath(path)
        s: OutputSet | None = self
        while s is not None:
            if real in s._locks:
                return
            s = s._parent
        fd = acquire_lock(real)
        if fd is not None:
            self._locks[real] = fd

    def _release_locks(self) -> None:
        for real, fd in self._locks.items():
            release_lock(fd, real)
        self._locks.clear()

    # --- context -----------------------------------------------------------------------

    def __enter__(self) -> "OutputSet":
        self._parent = _CURRENT.get()
        self._token = _CURRENT.set(self)
        return self

    def __exit__(self, exc_type, exc, tb) -> bool:
        try:
            if exc_type is None or _is_success_exit(exc):
                self.commit()
            else:
                self.abort()
        except BaseException:
            self.abort()
            raise
        finally:
            _CURRENT.reset(self._token)
            self._release_locks()
        return False


def current_output_set() -> OutputSet | None:
    return _CURRENT.get()


def _is_success_exit(exc) -> bool:
    """A command that ends itself with an exit code (3: a gate failed, 4: drift, 1: a
    batch job failed) has finished its outputs: they are kept.  Errors, Ctrl-C and running
    out of memory arrive as exceptions of their own, and discard them."""
    return isinstance(exc, SystemExit) or type(exc).__name__ == "Exit"     # click's Exit


def lock_path(path: str | Path) -> Path:
    p = Path(path)
    return p.with_name(f".{p.name}.lock")


def acquire_lock(path: str | Path, timeout: float = LOCK_TIMEOUT_S) -> int | None:
    """An exclusive ``flock`` on ``path``'s sidecar lock file; the descriptor, for
    ``release_lock``.

    The holder removes the lock file before it lets go (``release_lock``), so no lock file
    stays behind; a waiter that then wins the lock on the removed file sees that the path
    names another file (or none) and tries again, so two commands never both hold it.
    ``None`` where advisory locks do not exist (no ``fcntl``) or the folder cannot hold the
    lock file (missing, read-only: the write creates it or fails with its own message)."""
    try:
        import fcntl
    except ImportError:                  # Windows: no advisory locks, updates unserialised
        return None
    lp = lock_path(path)
    deadline = time.monotonic() + timeout
    while True:
        try:                             # (no folder yet: nothing to serialise against)
            fd = os.open(lp, os.O_RDWR | os.O_CREAT | getattr(os, "O_CLOEXEC", 0), 0o666)
        except OSError:
            return None
        while True:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                break
            except OSError as exc:
                if exc.errno not in (errno.EAGAIN, errno.EACCES, errno.EWOULDBLOCK):
                    os.close(fd)
                    return None              # a filesystem without flock: unserialised
                if time.monotonic() > deadline:
                    os.close(fd)
                    raise AuvModelError(f"another auvmodel command has held the lock {lp} "
                                        f"for {timeout:.0f} s", str(path),
                                        hint="wait for it to finish, or remove the lock "
                                        "file if no auvmodel command is running") from exc
                time.sleep(0.02)
        try:
            if os.stat(lp).st_ino == os.fstat(fd).st_ino:
                return fd
        except FileNotFoundError:
            pass
        os.close(fd)                         # the holder removed it meanwhile: again


def release_lock(fd: int, path: str | Path) -> None:
    """Remove the lock file of ``path`` (still holding it), then let go."""
    _unlink_quietly(str(lock_path(path)))
    os.close(fd)


def _unlink_quietly(path: str) -> None:
    try:
        os.unlink(path)
    except FileNotFoundError:
        pass


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


# --- folders swapped as one ----------------------------------------------------------

RENAME_EXCHANGE = 2               # linux/fs.h
_AT_FDCWD = -100


def exchange_directories(a: str | Path, b: str | Path) -> bool:
    """Swap two directories in one atomic step (Linux ``renameat2(RENAME_EXCHANGE)``).

    ``False`` where the call does not exist (another OS, an old C library) or the
    filesystem does not support it; the caller then falls back to two renames."""
    import ctypes
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError):
        return False
    renameat2.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p,
                          ctypes.c_uint]
    renameat2.restype = ctypes.c_int
    if renameat2(_AT_FDCWD, os.fsencode(str(a)), _AT_FDCWD, os.fsencode(str(b)),
                 RENAME_EXCHANGE) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP, errno.EOPNOTSUPP):
        return False
    raise OSError(err, os.strerror(err), str(b))


def fsync_directory(path: str | Path) -> None:
    """Make a rename in ``path`` durable (a no-op where folders cannot be opened)."""
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)
