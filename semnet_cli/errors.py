"""Errors that reach the user as one line: ``semnet: error: FILE:LINE: what is wrong``."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path


class SemnetError(Exception):
    """A problem with the user's input; the CLI prints it as one line and exits 2."""

    def __init__(self, message: str, path: str | Path | None = None, line: int | None = None) -> None:
        self.message = message
        self.path = str(path) if path is not None else None
        self.line = line
        super().__init__(self.render())

    def __reduce__(self) -> tuple[type[SemnetError], tuple[str, str | None, int | None]]:
        """Pickled as made (a worker process's error reaches the caller with its place)."""
        return (type(self), (self.message, self.path, self.line))

    def render(self) -> str:
        """The error as ``FILE:LINE: message`` (place parts omitted when unknown)."""
        place = ""
        if self.path is not None:
            place = self.path if self.line is None else f"{self.path}:{self.line}"
            place += ": "
        return place + self.message


class InputFileError(SemnetError):
    """A file the user named holds something wrong (an ontology, network, world, topic map
    or session): the error names the file and, where known, the line."""


class LogFormatError(InputFileError):
    """A log or bag cannot be read or decoded: its container, a schema, a message payload.
    The place names the file and, where known, the topic and the message's time."""


class ParameterError(SemnetError):
    """An option or parameter value is out of range, of the wrong type, or conflicts with
    another (``--rate 0``, ``--out`` with ``--out-dir``)."""


class FitError(SemnetError):
    """Learning cannot go on with these samples; ``behavior`` is None for the history. The
    place (``path``) is the phase's first session file, when the caller knows it."""

    def __init__(
        self, message: str, behavior: str | None = None, path: str | Path | None = None, line: int | None = None
    ) -> None:
        super().__init__(message, path, line)
        self.behavior = behavior

    def __reduce__(self) -> tuple[type[FitError], tuple[str, str | None, str | None, int | None]]:  # type: ignore[override]
        return (type(self), (self.message, self.behavior, self.path, self.line))


class NotFittedError(SemnetError, ValueError, AttributeError):
    """An estimator (``ContextLearner``) was asked to predict before it was fitted.

    As scikit-learn defines its own: a ValueError and an AttributeError (so that
    ``hasattr`` on a learned attribute is False before ``fit``), with scikit-learn's
    message; and a SemnetError, so the CLI would print it as one line."""

    @classmethod
    def of(cls, estimator: object) -> NotFittedError:
        """The error for ``estimator``, in scikit-learn's words."""
        return cls(
            f"This {type(estimator).__name__} instance is not fitted yet. Call 'fit' with appropriate arguments "
            "before using this estimator."
        )


class CheckFailed(Exception):
    """A check the user asked for (``--expect``) failed: exit code 1."""


@dataclass
class ProblemList:
    """Collects every problem found in one file so that all of them are reported at once."""

    path: str
    problems: list[tuple[int | None, str]] = field(default_factory=list)

    def add(self, line: int | None, message: str) -> None:
        self.problems.append((line, message))

    def raise_if_any(self) -> None:
        """Raise one :class:`InputFileError` listing every problem (first one on the error line)."""
        if not self.problems:
            return
        self.problems.sort(key=lambda p: p[0] or 0)
        line, message = self.problems[0]
        if len(self.problems) > 1:
            rest = "; ".join(f"line {ln}: {msg}" if ln else msg for ln, msg in self.problems[1:])
            message = f"{message} (and {len(self.problems) - 1} more: {rest})"
        raise InputFileError(message, self.path, line)


def existing_file(path: str | Path, kind: str) -> Path:
    """``path`` as a Path, or a one-line error if it is missing or a folder (``kind``: what it should be)."""
    p = Path(path)
    if not p.exists():
        raise InputFileError("no such file", p)
    if p.is_dir():
        raise InputFileError(f"is a folder, not {kind}", p)
    return p
