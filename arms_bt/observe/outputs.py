"""Output files of a command: checked before any work, locked while written, replaced whole.

- :func:`check_outputs`: each output's folder exists and takes a new file
  (probed by creating one, which also holds for root and read-only mounts)
  and its device has at least ``MIN_FREE`` free;
  the output is not a folder, a device, a pipe or a socket, not an input
  file, and no two outputs are one file. A symlink is written through: the
  file it points to is the output.
- :class:`OutputLock`: an exclusive ``flock`` on ``.NAME.lock`` beside each
  output, held for the whole command; a second run on the same outputs gets
  :class:`~arms_bt.errors.OutputBusy` at once (exit status 5). The lock file
  is removed at the end (a stale one, after a kill, is harmless: the kernel
  drops the lock with the process).
- :func:`write_atomic`: a unique temporary file in the target's folder, then
  a rename over the target: a reader sees the old file or the new one whole.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import stat
import tempfile
from collections.abc import Sequence
from pathlib import Path
from types import TracebackType

from arms_bt.errors import InputError, OutputBusy

__all__ = ["MIN_FREE", "OutputLock", "check_outputs", "free_bytes", "write_atomic"]


def _kind(mode: int) -> str | None:
    """What a non-regular file is, or None for a regular file."""
    if stat.S_ISREG(mode):
        return None
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISFIFO(mode):
        return "a pipe"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


MIN_FREE = 1 << 20  # [bytes] free on an output's device, checked before any work (a run's recording takes several MB)


def free_bytes(folder: Path) -> int | None:
    """Bytes free to this user on the device holding ``folder`` (None where that cannot be read)."""
    try:
        st = os.statvfs(folder)
    except (OSError, AttributeError):  # no statvfs (Windows) or a file system that does not say
        return None
    return st.f_bavail * st.f_frsize


def _same(a: Path, b: Path) -> bool:
    if a == b:
        return True
    try:
        return os.path.samefile(a, b)  # hard links, bind mounts
    except OSError:
        return False


def check_outputs(outputs: Sequence[tuple[str, Path | None]], inputs: Sequence[Path] = ()) -> list[Path]:
    """The real paths of the given (option, path) outputs, in order, or InputError naming the first problem."""
    targets: list[tuple[str, Path, Path]] = []
    for option, path in outputs:
        if path is None:
            continue
        target = Path(os.path.realpath(path))  # through symlinks, to the file that will be written
        try:
            st = os.stat(target)
        except FileNotFoundError:
            st = None
        except OSError as exc:
            raise InputError(f"{option} {path}: cannot use it: {exc.strerror or exc}") from None
        if st is not None and (kind := _kind(st.st_mode)) is not None:
            raise InputError(f"{option} {path} is {kind}, not a file: give a file name")
        for i in inputs:
            if _same(target, Path(os.path.realpath(i))):
                raise InputError(f"{option} {path} is the input file {i}: an output would overwrite it")
        for other_option, _, other in targets:
            if _same(target, other):
                raise InputError(f"{other_option} and {option} name the same file {path}: give each its own")
        folder = target.parent
        if not folder.is_dir():
            raise InputError(f"{option} {path}: the folder {path.parent} does not exist")
        try:
            fd, probe = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".probe", dir=folder)
        except OSError as exc:
            raise InputError(f"{option} {path}: cannot write in the folder {path.parent}: {exc.strerror or exc}") from None
        os.close(fd)
        os.unlink(probe)
        free = free_bytes(folder)
        if free is not None and free < MIN_FREE:
            raise InputError(f"{option} {path}: the device holding {path.parent} is full ({free:,} bytes free; "
                             f"an output needs at least {MIN_FREE >> 20} MiB)")
        if st is not None and not os.access(target, os.W_OK):
            raise InputError(f"{option} {path}: the file exists and is read-only")
        targets.append((option, path, target))
    return [t for _, _, t in targets]


class OutputLock:
    """Exclusive locks on a command's outputs (``.NAME.lock`` beside each), taken at once or OutputBusy."""

    def __init__(self, targets: Sequence[Path]) -> None:
        self.targets = sorted(set(targets))
        self._held: list[tuple[Path, int]] = []

    def __enter__(self) -> OutputLock:
        try:
            for target in self.targets:
                self._held.append((target, self._take(target)))
        except BaseException:
            self.release()
            raise
        return self

    def __exit__(self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None) -> None:
        self.release()

    @staticmethod
    def _take(target: Path) -> int:
        lock = target.with_name(f".{target.name}.lock")
        while True:
            fd = os.open(lock, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = os.read(fd, 32).decode("ascii", "replace").strip()
                os.close(fd)
                who = f" (pid {holder})" if holder.isdigit() else ""
                raise OutputBusy(f"{target} is being written by another arms-bt run{who}; "
                                 "wait for it or choose another output") from None
            try:  # the lock file may have been removed by its last holder between open and flock: then again
                same = os.fstat(fd).st_ino == os.stat(lock).st_ino
            except FileNotFoundError:
                same = False
            if same:
                os.ftruncate(fd, 0)
                os.write(fd, f"{os.getpid()}\n".encode())
                return fd
            os.close(fd)

    def release(self) -> None:
        while self._held:
            target, fd = self._held.pop()
            with contextlib.suppress(OSError):
                os.unlink(target.with_name(f".{target.name}.lock"))
            os.close(fd)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_atomic(path: Path, data: bytes) -> None:
    """``data`` into ``path`` whole or not at all (symlinks written through; an existing file's mode kept)."""
    target = Path(os.path.realpath(path))
    try:
        mode = stat.S_IMODE(os.stat(target).st_mode)
    except FileNotFoundError:
        mode = 0o666 & ~_umask()
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, mode)
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
