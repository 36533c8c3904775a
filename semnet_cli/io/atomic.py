"""The one way semnet writes a file: under a temporary name beside the target, then renamed.

A rename within one folder is atomic, so a reader (or a crash) sees either the old file or
the whole new one, never a half-written file (docs/model.md §8). Every writer of the
package (session and perform logs, network files, figures) goes through
:class:`AtomicFile`, and so through the checks that belong to every output:

- **an output never overwrites an input**: each writer names the files its command reads
  (``inputs``), and a target that is the same file as one of them (any spelling of its
  path, a symbolic or hard link: compared by device and inode, or by resolved path while
  it does not exist) is refused, whatever ``--replace`` says (:func:`refuse_inputs`);
- **the umask is respected**: the file gets mode 0666 less the umask, as any tool gives
  (``tempfile.mkstemp`` alone would leave it 0600);
- **file-system trouble is a one-line error naming the target**: a folder, a device or a
  pipe given as the output, a read-only folder, a full disk; the temporary file is removed.

A target that is a symbolic link is written through: the link keeps pointing at the new
file. :func:`locked` serialises read-modify-write updates of one file (``learn`` adding
contexts to a network), and :func:`stamp` tells whether a file changed meanwhile.
"""

from __future__ import annotations

import errno
import fcntl
import glob
import os
import sys
import tempfile
import threading
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager, suppress
from pathlib import Path
from types import TracebackType
from typing import IO, Literal

from semnet_cli.errors import ParameterError, SemnetError
from semnet_cli.io.stop import signals_held

TEMP_SUFFIX = ".part"

#: Every temporary file made and not yet renamed into place or removed. A signal can abort
#: a command between an AtomicFile's creation and the ``with`` block that owns it (a
#: writer still setting up); the CLI removes what is left here on its way out
#: (:func:`remove_unfinished`), so no abort leaves a ``.part`` file behind.
_UNFINISHED: set[Path] = set()


@contextmanager
def unfinished_files_removed() -> Iterator[None]:
    """Run a command; whichever way it ends, no temporary file of it is left (the CLI's
    entry point wraps every command in this)."""
    try:
        yield
    finally:
        remove_unfinished()
        _NOTED_INPUTS.clear()


def remove_unfinished() -> list[Path]:
    """Remove every temporary file still unfinished (see :data:`_UNFINISHED`); returns them."""
    left = sorted(_UNFINISHED)
    for path in left:
        path.unlink(missing_ok=True)
        _UNFINISHED.discard(path)
    return left


def _identity(path: str | Path) -> tuple[int, int] | None:
    try:
        st = os.stat(path)  # follows symbolic links
    except (OSError, ValueError):
        return None
    return st.st_dev, st.st_ino


def same_file(a: str | Path, b: str | Path) -> bool:
    """Whether two paths name one file: the same device and inode, or (when either does not
    exist) the same path once every symbolic link is resolved."""
    ia, ib = _identity(a), _identity(b)
    if ia is not None and ib is not None:
        return ia == ib
    return os.path.realpath(a) == os.path.realpath(b)


#: Files the command read that no caller lists among a writer's ``inputs``: those named
#: inside another input (an ``@LIST`` file of ``--input`` paths). :func:`refuse_inputs`
#: protects them too, so that every file an option names is an input; the CLI forgets
#: them when its command ends (:func:`unfinished_files_removed`).
_NOTED_INPUTS: list[Path] = []


def note_input(path: str | Path) -> None:
    """Count ``path`` among the command's inputs for every output check (see :data:`_NOTED_INPUTS`)."""
    _NOTED_INPUTS.append(Path(path))


def _inside(target: str | Path, folder: str | Path) -> bool:
    """Whether ``target`` lies in the folder ``folder`` (at any depth, links resolved)."""
    if not os.path.isdir(folder):
        return False
    real_target, real_folder = os.path.realpath(target), os.path.realpath(folder)
    return os.path.commonpath([real_target, real_folder]) == real_folder and real_target != real_folder


def refuse_inputs(target: str | Path, inputs: Iterable[str | Path]) -> None:
    """A one-line error if ``target`` is the same file as any of ``inputs`` or of the noted
    inputs, or lies inside an input that is a folder (a rosbag2 bag: its metadata.yaml and
    storage files are the input) (module docstring)."""
    for item in [*inputs, *_NOTED_INPUTS]:
        if str(item) == "-":
            continue
        if same_file(target, item):
            shown = f" ({item})" if os.path.normpath(item) != os.path.normpath(target) else ""
            raise ParameterError(f"this output is an input of the command{shown}; choose another output file", target)
        if _inside(target, item):
            raise ParameterError(
                f"this output is inside an input folder of the command ({item}); choose another output file", target
            )


def stamp(path: str | Path) -> tuple[int, int, int, int] | None:
    """What changes when a file is rewritten (device, inode, size, modification time), or None."""
    try:
        st = os.stat(path)
    except OSError:
        return None
    return st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns


_UMASK_LOCK = threading.Lock()


def _umask() -> int:
    """The process's umask, read without changing it where the system says it (Linux), else
    set and restored under a lock (the umask is per process: threads must not race on it)."""
    try:
        with open("/proc/self/status", encoding="ascii") as status:
            for line in status:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    with _UMASK_LOCK:
        mask = os.umask(0o022)
        os.umask(mask)
    return mask


def file_mode() -> int:
    """The mode a new file gets here: 0666 less the process's umask."""
    return 0o666 & ~_umask()


#: The longest file name most file systems take (bytes).
NAME_MAX = 255
#: The room a temporary name needs besides the target's name: the dot, mkstemp's eight
#: random characters and its dot.
_TEMP_EXTRA = 1 + 1 + 8


def _temp_stem(name: str, suffix: str) -> str:
    """The target's name as it starts a temporary name: cut short when the whole would be
    longer than :data:`NAME_MAX` (a long but valid output name must not fail for its
    temporary name; the temporary name is never seen)."""
    room = NAME_MAX - _TEMP_EXTRA - len(os.fsencode(suffix))
    encoded = os.fsencode(name)
    if len(encoded) <= room:
        return name
    cut = encoded[: max(room, 1)]
    return cut.decode("utf-8", "ignore") if cut.isascii() or _is_utf8(encoded) else os.fsdecode(cut)


def _is_utf8(data: bytes) -> bool:
    try:
        data.decode("utf-8")
    except UnicodeDecodeError:
        return False
    return True


def remove_temporaries_of(target: str | Path) -> list[Path]:
    """Remove the temporary files :class:`AtomicFile` made for ``target`` in another process
    that died before it could (a batch's worker killed: its ``.part`` file has no owner
    left); returns them. Only for a target no living process is writing."""
    real = Path(os.path.realpath(target))
    stem = _temp_stem(real.name, TEMP_SUFFIX)
    left = sorted(
        p
        for p in real.parent.glob(f".{glob.escape(stem)}.*{TEMP_SUFFIX}")
        if len(p.name) == len(stem) + _TEMP_EXTRA + len(TEMP_SUFFIX)
    )
    for path in left:
        path.unlink(missing_ok=True)
    return left


def make_folders(folder: Path) -> list[Path]:
    """Make ``folder`` and the missing folders above it; returns those made, deepest first
    (for :func:`remove_empty_folders`: a failed command leaves no folder it made)."""
    missing: list[Path] = []
    current = folder
    while not current.exists() and current != current.parent:
        missing.append(current)
        current = current.parent
    folder.mkdir(parents=True, exist_ok=True)
    return missing


def remove_empty_folders(folders: Iterable[Path]) -> None:
    """Remove each of ``folders`` (deepest first) that is still empty; a folder someone
    else has put a file in meanwhile stays."""
    for folder in folders:
        try:
            folder.rmdir()
        except OSError:
            return


#: The file-system errors that say the output's name is wrong (a ParameterError, as the
#: option that named it is); the others (permission, read-only, space) are the system's.
_NAME_ERRNOS = (errno.EISDIR, errno.ENOTDIR, errno.ENAMETOOLONG)


def os_error(exc: OSError, target: str | Path) -> SemnetError:
    """A file-system error while writing ``target`` as a one-line error (raise it ``from exc``)."""
    reasons = {
        errno.EISDIR: "is a folder; give a file name",
        errno.ENOTDIR: "a part of this path is a file, not a folder",
        errno.EROFS: "cannot write here: read-only file system",
        errno.EACCES: "cannot write here: permission denied",
        errno.EPERM: "cannot write here: operation not permitted",
        errno.ENOSPC: "cannot write: no space left on the device",
        errno.EDQUOT: "cannot write: disk quota exceeded",
        errno.ENAMETOOLONG: "file name too long",
    }
    kind = ParameterError if exc.errno in _NAME_ERRNOS else SemnetError
    return kind(reasons.get(exc.errno or 0, f"cannot write: {exc.strerror or exc}"), target)


class AtomicFile:
    """A file being written to ``target``; :meth:`commit` moves it into place, :meth:`abort` drops it.

    ``inputs`` are the files the writing command reads: ``target`` may be none of them.
    ``keep_suffix`` ends the temporary name with the target's own suffix (``.part.png``),
    for writers that choose a format by file name. As a context manager it commits on a
    normal exit and aborts on an exception; an OSError while writing becomes a one-line
    SemnetError.
    """

    def __init__(self, target: str | Path, *, inputs: Iterable[str | Path] = (), keep_suffix: bool = False) -> None:
        self.target = Path(target)
        self.inputs = [Path(p) for p in inputs if str(p) != "-"]
        refuse_inputs(self.target, self.inputs)
        if self.target.is_dir():
            raise ParameterError("is a folder; give a file name", self.target)
        if self.target.exists() and not self.target.is_file():  # renaming over /dev/full, say, as root
            raise ParameterError("is not a regular file (a device or a pipe); give a file name", self.target)
        self._real = Path(os.path.realpath(self.target))  # write through a symbolic link
        suffix = TEMP_SUFFIX + (self.target.suffix if keep_suffix else "")
        self._made_folders: list[Path] = []
        try:
            self._made_folders = make_folders(self._real.parent)
            with signals_held():  # registered before a signal can abort the command
                fd, temp = tempfile.mkstemp(
                    prefix=f".{_temp_stem(self._real.name, suffix)}.", suffix=suffix, dir=self._real.parent
                )
                _UNFINISHED.add(Path(temp))
        except OSError as exc:
            remove_empty_folders(self._made_folders)
            raise os_error(exc, self.target) from exc
        self.temp_path = Path(temp)
        self.done = False
        try:
            os.fchmod(fd, file_mode())
        finally:
            os.close(fd)

    def open_binary(self) -> IO[bytes]:
        """The temporary file, opened for writing bytes."""
        return self.temp_path.open("wb")

    def commit(self) -> Path:
        """Move the finished temporary file into place; returns the target."""
        if not self.done:
            try:
                refuse_inputs(self.target, self.inputs)  # still true now that every input was read
                os.replace(self.temp_path, self._real)
                _UNFINISHED.discard(self.temp_path)
            except OSError as exc:
                self.abort()
                raise os_error(exc, self.target) from exc
            except BaseException:
                self.abort()
                raise
            self.done = True
        return self.target

    def abort(self) -> None:
        """Remove the temporary file, and the folders made for it if they are still empty:
        nothing is left behind."""
        if not self.done:
            self.done = True
            self.temp_path.unlink(missing_ok=True)
            _UNFINISHED.discard(self.temp_path)
            remove_empty_folders(self._made_folders)

    def __enter__(self) -> AtomicFile:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> Literal[False]:
        if exc_type is None:
            self.commit()
            return False
        self.abort()
        if isinstance(exc, OSError):
            raise os_error(exc, self.target) from exc
        return False


def write_atomic(
    target: str | Path,
    write: Callable[[Path], None],
    *,
    inputs: Iterable[str | Path] = (),
    keep_suffix: bool = False,
) -> Path:
    """Call ``write(temporary_path)``, then rename the result to ``target`` (removed on any error)."""
    with AtomicFile(target, inputs=inputs, keep_suffix=keep_suffix) as file:
        write(file.temp_path)
    return file.target


def write_text_atomic(target: str | Path, text: str, *, inputs: Iterable[str | Path] = ()) -> Path:
    """Write a UTF-8 text file atomically."""

    def write(path: Path) -> None:
        path.write_text(text, encoding="utf-8")

    return write_atomic(target, write, inputs=inputs)


#: The descriptors of the locks this process holds (:func:`locked`).
_LOCK_FDS: set[int] = set()


def _close_locks_in_child() -> None:
    """In a forked child, close the parent's lock descriptors: the lock stays the parent's
    (closing a duplicate does not release an flock) and ends with it, never held on by a
    worker left behind."""
    for fd in list(_LOCK_FDS):
        with suppress(OSError):
            os.close(fd)
    _LOCK_FDS.clear()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_close_locks_in_child)


def _lock_waiting_notice(target: str | Path) -> None:
    print(
        f"semnet: waiting for {target}: another semnet command is updating a file in its folder",
        file=sys.stderr,
        flush=True,
    )


@contextmanager
def locked(target: str | Path, on_wait: Callable[[str | Path], None] = _lock_waiting_notice) -> Iterator[bool]:
    """Hold an exclusive lock for updating ``target`` while the block runs; yields whether
    the file system could lock at all (some network file systems cannot).

    The lock is ``fcntl.flock`` on the folder that holds (or will hold) the target: the
    target itself is replaced by a rename, so it cannot carry the lock, and a lock file
    beside it would be left behind. A second process waits until the first is done, then
    reads what the first wrote. Updates of different files in one folder wait for each
    other too, which costs a ``learn`` at most. While it waits, ``on_wait`` says so (by
    default one line on stderr), so a waiting command is never silent.
    """
    folder = Path(os.path.realpath(target)).parent
    while not folder.is_dir() and folder != folder.parent:
        folder = folder.parent  # the nearest folder that exists: nothing is created here
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError as exc:
        raise os_error(exc, target) from exc
    _LOCK_FDS.add(fd)
    try:
        try:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                on_wait(target)
                fcntl.flock(fd, fcntl.LOCK_EX)
        except OSError as exc:
            if exc.errno not in (errno.ENOLCK, errno.EOPNOTSUPP, errno.EBADF, errno.EINVAL):
                raise SemnetError(f"cannot lock its folder ({exc.strerror})", target) from exc
            yield False
            return
        yield True
    finally:
        _LOCK_FDS.discard(fd)
        os.close(fd)  # releases the lock
