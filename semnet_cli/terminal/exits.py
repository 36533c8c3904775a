"""How a command's end reaches the user: an exit code and, for an error, one line on stderr.

0 success; 1 a check the user asked for failed (``--expect``); 2 bad usage or bad input,
as ``semnet: error: FILE:LINE: what is wrong``, never a traceback unless ``--debug``;
128 + N when signal N ended the command, with every temporary file removed
(:mod:`semnet_cli.io.stop`, :mod:`semnet_cli.io.atomic`).
"""

from __future__ import annotations

import errno
import os
import signal
import sys

import typer

from semnet_cli.errors import CheckFailed, SemnetError
from semnet_cli.io.atomic import unfinished_files_removed
from semnet_cli.io.stop import handle_signals, last_abort
from semnet_cli.terminal.console import stderr


def run_command(app: typer.Typer, args: list[str], debug: bool = False) -> int:
    """Parse ``args`` and run ``app``'s command; returns the exit code. The option parser runs
    here, not in typer's standalone mode, so that every error, usage errors included, is
    one line; ``debug`` lets the traceback through instead."""
    command = typer.main.get_command(app)
    with handle_signals(), unfinished_files_removed():
        try:
            with command.make_context("semnet", args) as ctx:
                command.invoke(ctx)
        except SemnetError as exc:
            if debug:
                raise
            return _error(exc.render())
        except CheckFailed as exc:
            stderr.print(f"semnet: {exc}", highlight=False, markup=False)
            return 1
        except typer.Exit as exc:
            return exc.exit_code
        except typer.TyperException as exc:  # the option parser's errors: one line, with where to look
            if debug:
                raise
            context = getattr(exc, "ctx", None)
            where = f" (see '{context.command_path} --help')" if context is not None else ""
            message = " ".join(exc.format_message().split()).rstrip(".")
            return _error(f"{message}{where}", getattr(exc, "exit_code", 2))
        except KeyboardInterrupt as exc:
            if debug:
                raise
            signum = getattr(exc, "signum", last_abort() or signal.SIGINT)
            notes = "".join(f"; {note}" for note in getattr(exc, "notes", []))  # what it finished (a batch's)
            stderr.print(
                f"semnet: interrupted ({signal.Signals(signum).name}); nothing half-written was left{notes}",
                highlight=False,
                markup=False,
            )
            return 128 + signum
        except BrokenPipeError:  # stdout closed early (| head): quietly, as other tools do
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
            return 128 + signal.SIGPIPE
        except OSError as exc:  # a file-system error not met where the file is named
            if debug:
                raise
            where = f"{exc.filename}: " if exc.filename else ""
            return _error(f"{where}{exc.strerror or errno.errorcode.get(exc.errno or 0, str(exc))}")
    return 0


def _error(message: str, code: int = 2) -> int:
    stderr.print(f"semnet: error: {message}", highlight=False, markup=False, soft_wrap=True)
    return code
