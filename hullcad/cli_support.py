"""What every command shares: one-line errors and warnings, progress bars on stderr, checks of
option values.

:func:`run_app` is the command line's contract: exit 0 (or the command's own code, 4 for a
failed gate) with a result; exit 2 with one line on stderr for bad input, a bad option or an
output that cannot be written; never a traceback (an unforeseen failure is one line too, exit
1, and ``HULLCAD_DEBUG=1`` shows its traceback).
"""

from __future__ import annotations

import contextlib
import logging
import os
import re
import sys
import warnings
from collections.abc import Callable, Iterator, Sequence
from typing import Any, TextIO, TypeVar

import typer
from rich.console import Console

from hullcad.errors import HullcadError, NetworkWarning
from hullcad.network.model import Network
from hullcad.options import OptionError, checked

T = TypeVar("T")

#: click's base exception (typer vendors click in its newer releases, imports it in older)
ClickException: type[Exception] = next(
    c for c in typer.BadParameter.__mro__ if c.__name__ == "ClickException"
)
#: characters that would break a message's one line, shown escaped instead
_BREAKS = re.compile(r"[\x00-\x1f\x7f\x85\u2028\u2029]")


def one_line(text: str) -> str:
    """``text`` on one line: line breaks and control characters escaped (a file name may
    hold them)."""
    return _BREAKS.sub(lambda m: repr(m.group())[1:-1], text)


def _say(stream: TextIO, text: str) -> None:
    stream.write(f"hullcad: {one_line(text)}\n")
    stream.flush()


def _show_warning(
    message: Warning | str,
    category: type[Warning],
    filename: str,
    lineno: int,
    file: TextIO | None = None,
    line: str | None = None,
) -> None:
    _say(sys.stderr, f"warning: {message}")


@contextlib.contextmanager
def _quiet_logger(name: str) -> Iterator[None]:
    """Only errors from logger ``name`` in the block: matplotlib logs lines of its own on stderr
    (a cache folder it could not make in a read-only home) that would break the one line."""
    logger = logging.getLogger(name)
    level = logger.level
    logger.setLevel(logging.ERROR)
    try:
        yield
    finally:
        logger.setLevel(level)


def run_app(app: typer.Typer, args: Sequence[str] | None = None) -> int:
    """Run ``app`` on ``args`` (default: the process's) and return its exit code, having
    printed any error or warning as one line on stderr."""
    with warnings.catch_warnings(), _quiet_logger("matplotlib"):
        warnings.simplefilter("always", NetworkWarning)
        warnings.showwarning = _show_warning
        try:
            code = app(
                args=list(args) if args is not None else None,
                prog_name="hullcad",
                standalone_mode=False,
            )
            return code if isinstance(code, int) else 0
        except HullcadError as exc:
            _say(sys.stderr, str(exc))
            return 2
        except ClickException as exc:  # a usage error: unknown option, bad value, ...
            where = getattr(getattr(exc, "ctx", None), "command_path", None) or "hullcad"
            message = exc.format_message()  # type: ignore[attr-defined]
            if message:  # empty after the help shown for a command given no arguments
                _say(sys.stderr, f"{message} (see `{where} --help`)")
            return int(getattr(exc, "exit_code", 2))
        except (typer.Abort, KeyboardInterrupt):
            _say(sys.stderr, "interrupted")
            return 130
        except MemoryError:
            _say(sys.stderr, "out of memory: the input is too large for this machine")
            return 1
        except Exception as exc:
            if os.environ.get("HULLCAD_DEBUG"):
                raise
            _say(
                sys.stderr,
                f"internal error, please report it: {type(exc).__name__}: {exc} "
                "(HULLCAD_DEBUG=1 shows the traceback)",
            )
            return 1


@contextlib.contextmanager
def progress_bar(title: str, total: float) -> Iterator[Callable[..., None]]:
    """A rich progress bar on stderr, shown only on a terminal (in a pipe it would leave
    blank lines behind); yields ``update(completed, description=...)``."""
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    err = Console(stderr=True)
    with Progress(
        TextColumn("{task.description:<10}"),
        BarColumn(),
        TimeElapsedColumn(),
        console=err,
        transient=True,
        disable=not err.is_terminal,
    ) as bar:
        task = bar.add_task(title, total=total)

        def update(completed: float, **fields: Any) -> None:
            bar.update(task, completed=completed, **fields)

        yield update
        bar.update(task, completed=total)


def rule(name: str) -> Callable[[T], T]:
    """A typer callback: the option keeps its rule (:data:`hullcad.options.RULES`), else
    click's one line naming the option as it is typed."""

    def check(value: T) -> T:
        try:
            return checked(name, value)
        except OptionError as exc:
            raise typer.BadParameter(exc.problem) from None

    return check


def with_progress(network: Network, **options: Any) -> Any:
    """Run the conversion with a progress bar over its stages (on a terminal only)."""
    from hullcad.convert import STAGES, convert

    with progress_bar("faces", len(STAGES)) as update:

        def stage(name: str) -> None:
            update(STAGES.index(name), description=name)

        return convert(network, stage=stage, **options)


def peak_memory_mb() -> int | None:
    """This process's peak resident memory (MB): VmHWM, the high-water mark of its own address
    space (``ru_maxrss`` would count the process it was forked from, since Linux keeps the
    larger of the two across exec). None without /proc. For tests and benchmarks of memory."""
    try:
        with open("/proc/self/status") as status:
            return next(
                int(line.split()[1]) // 1024 for line in status if line.startswith("VmHWM:")
            )
    except (OSError, StopIteration):
        return None
