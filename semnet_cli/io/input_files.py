"""The files a command reads, checked as a whole before any is read (docs/model.md §8, "Inputs").

Every command names its inputs once, and the same rules hold for all of them:

- **each input once**: the same file given twice (any spelling of its path, a symbolic or
  hard link: compared as :func:`semnet_cli.io.atomic.same_file` compares outputs) is
  refused, never counted twice (:func:`refuse_repeated`), and so is a copy of a file given
  beside it (the same bytes: :func:`refuse_copies`);
- **a regular file where one is needed**: a world, a network or a session read in full is
  a regular file; a FIFO, a device or a folder there is refused before it is opened, so
  nothing waits on a pipe nobody writes (:func:`require_regular`);
- **a name that goes into a file is text**: a session's name is stored in the files made
  from it (network files list their sessions); a name that is not UTF-8 could be written
  but not read back, so it is refused (:func:`require_text_name`);
- **an input does not change while it is read**: :class:`InputStamps` notes each file's
  identity, size and modification time before the work and checks them again before
  anything is written; a file replaced or rewritten meanwhile fails the command.
"""

from __future__ import annotations

import hashlib
import os
import stat
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from semnet_cli.errors import InputFileError, ParameterError
from semnet_cli.io.atomic import same_file, stamp

#: An ``--input`` / ``--live`` that begins with one of these names a robot's server (docs/live.md).
LIVE_PREFIXES = ("ws://", "wss://")


def is_live(name: str) -> bool:
    """Whether an ``--input`` / ``--live`` names a robot's server rather than a file (told
    from its name alone, so that a command on files never loads the live client)."""
    return name.startswith(LIVE_PREFIXES)


def refuse_repeated(paths: Sequence[str | Path], what: str = "input") -> None:
    """A one-line error when two of ``paths`` are one file (``-``, stdin, is left alone)."""
    seen: list[str | Path] = []
    for path in paths:
        if str(path) == "-":
            continue
        for earlier in seen:
            if same_file(path, earlier):
                spelled = "" if os.path.normpath(earlier) == os.path.normpath(path) else f" (as {earlier})"
                raise ParameterError(f"this {what} is given twice{spelled}; give each file once", path)
        seen.append(path)


def refuse_copies(paths: Sequence[str | Path], what: str = "input") -> None:
    """A one-line error when two of ``paths`` are regular files with the same bytes (a copy
    given beside its original would be counted twice as surely as the file given twice).
    Only files of equal size are compared, by SHA-256, so distinct inputs cost a stat."""
    by_size: dict[int, list[str | Path]] = {}
    for path in paths:
        try:
            st = os.stat(path)
        except (OSError, ValueError):
            continue  # stdin, or a file the reader will name as missing
        if stat.S_ISREG(st.st_mode):
            by_size.setdefault(st.st_size, []).append(path)
    for group in by_size.values():
        seen: dict[str, str | Path] = {}
        for path in group if len(group) > 1 else ():
            digest = _digest(path)
            if digest in seen:
                raise ParameterError(
                    f"this {what} holds the same bytes as {seen[digest]} (a copy?); give each once", path
                )
            seen[digest] = path


def _digest(path: str | Path) -> str:
    sha = hashlib.sha256()
    try:
        with open(path, "rb") as f:
            for block in iter(lambda: f.read(1 << 20), b""):
                sha.update(block)
    except OSError as exc:
        raise InputFileError(f"cannot read: {exc.strerror}", path) from exc
    return sha.hexdigest()


def require_regular(path: str | Path, what: str) -> None:
    """A one-line error unless ``path`` is a regular file (followed through symbolic links);
    a missing file is left to the reader, which names it."""
    try:
        mode = os.stat(path).st_mode
    except OSError:
        return
    if stat.S_ISDIR(mode):
        raise InputFileError(f"is a folder; give a {what} file", path)
    if not stat.S_ISREG(mode):
        raise InputFileError(f"is not a regular file (a pipe or a device); give a {what} file", path)


def require_text_name(path: str | Path) -> None:
    """A one-line error unless the file's name is UTF-8 text (module docstring)."""
    name = Path(path).name
    try:
        os.fsencode(name).decode("utf-8")
        name.encode("utf-8")
    except UnicodeError:
        shown = name.encode("utf-8", "surrogateescape").decode("utf-8", "replace")
        raise InputFileError(
            f"the file name {shown!r} is not UTF-8 text: it is stored in the files made from it; rename the file",
            os.fsencode(path).decode("utf-8", "replace"),
        ) from None


@dataclass
class InputStamps:
    """Each input's identity, size and modification time when the work began (module docstring)."""

    paths: list[str] = field(default_factory=list)
    before: list[tuple[int, int, int, int] | None] = field(default_factory=list)

    @staticmethod
    def of(paths: Iterable[str | Path]) -> InputStamps:
        chosen = [str(p) for p in paths if str(p) != "-"]
        return InputStamps(chosen, [stamp(p) for p in chosen])

    def check(self) -> None:
        """A one-line error naming the first input that changed since :meth:`of`."""
        for path, before in zip(self.paths, self.before):
            if stamp(path) != before:
                raise InputFileError("changed while this command read it; nothing written: run it again", path)
