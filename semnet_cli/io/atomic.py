"""The one way semnet writes a file: under a temporary name beside the target, then renamed.

A rename within one folder is atomic, so a reader (or a crash) sees either the old file or
the whole new one, never a half-written file (docs/model.md §8). Every writer of the
package (session and perform logs, network files, figures) goes through
:class:`AtomicFile`.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from types import TracebackType
from typing import IO, Literal

TEMP_SUFFIX = ".part"


class AtomicFile:
    """A file being written to ``target``; :meth:`commit` moves it into place, :meth:`abort` drops it.

    ``keep_suffix`` ends the temporary name with the target's own suffix (``.part.png``),
    for writers that choose a format by file name. As a context manager it commits on a
    normal exit and aborts on an exception.
    """

    def __init__(self, target: str | Path, *, keep_suffix: bool = False) -> None:
        self.target = Path(target)
        self.target.parent.mkdir(parents=True, exist_ok=True)
        suffix = TEMP_SUFFIX + (self.target.suffix if keep_suffix else "")
        fd, temp = tempfile.mkstemp(prefix=f".{self.target.name}.", suffix=suffix, dir=self.target.parent)
        os.close(fd)
        self.temp_path = Path(temp)
        self.done = False

    def open_binary(self) -> IO[bytes]:
        """The temporary file, opened for writing bytes."""
        return self.temp_path.open("wb")

    def commit(self) -> Path:
        """Move the finished temporary file into place; returns the target."""
        if not self.done:
            self.done = True
            os.replace(self.temp_path, self.target)
        return self.target

    def abort(self) -> None:
        """Remove the temporary file: nothing is left behind."""
        if not self.done:
            self.done = True
            self.temp_path.unlink(missing_ok=True)

    def __enter__(self) -> AtomicFile:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> Literal[False]:
        if exc_type is None:
            self.commit()
        else:
            self.abort()
        return False


def write_atomic(target: str | Path, write: Callable[[Path], None], *, keep_suffix: bool = False) -> Path:
    """Call ``write(temporary_path)``, then rename the result to ``target`` (removed on any error)."""
    with AtomicFile(target, keep_suffix=keep_suffix) as file:
        write(file.temp_path)
    return file.target


def write_text_atomic(target: str | Path, text: str) -> Path:
    """Write a UTF-8 text file atomically."""

    def write(path: Path) -> None:
        path.write_text(text, encoding="utf-8")

    return write_atomic(target, write)
