"""What the tests share: each fixture hull converted once per test process, whatever module
asks for it (conversions are deterministic, and tests do not change their results)."""

from __future__ import annotations

import inspect
import subprocess
import sys
from functools import cache
from pathlib import Path
from typing import Any

from hullcad.convert import Conversion, Surfaced, assembled, convert, surfaced
from hullcad.network import read_network

ROOT = Path(__file__).resolve().parents[1]
FIXTURES = ROOT / "fixtures"


#: convert's keyword defaults: an option given at its default is the same conversion
_DEFAULTS = {
    name: p.default
    for name, p in inspect.signature(convert).parameters.items()
    if p.default is not inspect.Parameter.empty
}
#: the options that shape what is done with the patches, not the patches
_ASSEMBLY = ("mirror", "close")


def conversion_of(name: str, **options: Any) -> Conversion:
    """``fixtures/NAME.hcn`` converted with ``options``, cached for the test process: the
    patches once per hull and layout options (mirrored or closed, a conversion sews the
    same patches), and options given at their defaults are left out of the key."""
    given = {k: v for k, v in options.items() if k not in _DEFAULTS or _DEFAULTS[k] != v}
    assembly = tuple(sorted((k, v) for k, v in given.items() if k in _ASSEMBLY))
    layout = tuple(sorted((k, v) for k, v in given.items() if k not in _ASSEMBLY))
    return _assembled(name, layout, assembly)


@cache
def _surfaced(name: str, layout: tuple[tuple[str, Any], ...]) -> Surfaced:
    return surfaced(read_network(FIXTURES / f"{name}.hcn"), **dict(layout))


@cache
def _assembled(
    name: str, layout: tuple[tuple[str, Any], ...], assembly: tuple[tuple[str, Any], ...]
) -> Conversion:
    return assembled(_surfaced(name, layout), **dict(assembly))


def run_hullcad(
    *args: str | Path, timeout: float = 600, **kwargs: Any
) -> subprocess.CompletedProcess[str]:
    """``python -m hullcad ARGS`` in a child, from the repository root, output captured."""
    return subprocess.run(
        [sys.executable, "-m", "hullcad", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=timeout,
        **kwargs,
    )
