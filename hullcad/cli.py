"""The ``hullcad`` command line: a thin layer over the pipeline's functions.

Every command checks its outputs before computing (:mod:`hullcad.outputs`: formats by
extension, folders, aliases of the inputs) and writes them all or none. Errors are one line on
stderr: exit 2 for bad input, options or outputs (see :func:`hullcad.cli_support.run_app`).
"""

from __future__ import annotations

import signal
import sys
from collections.abc import Sequence

from hullcad.cli_support import (
    run_app,
)
from hullcad.commands.common import (
    app,
)


def run(args: Sequence[str] | None = None) -> int:
    """The command line on ``args``; its exit code (errors printed as one line)."""
    return run_app(app, args)


def _terminated(signum: int, frame: object) -> None:
    raise SystemExit(128 + signum)  # unwinds, so that no temporary output is left behind


def main() -> None:
    """Entry point: run the app; errors become one line on stderr and exit code 2. SIGTERM
    ends it as Ctrl-C does, cleaning up."""
    signal.signal(signal.SIGTERM, _terminated)
    sys.exit(run())
