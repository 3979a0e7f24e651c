"""What the tests share: each fixture hull converted once per test process, whatever module
asks for it (conversions are deterministic, and tests do not change their results)."""

from __future__ import annotations

from functools import cache
from pathlib import Path
from typing import Any

from hullcad.convert import Conversion, convert
from hullcad.network import read_network

FIXTURES = Path(__file__).resolve().parents[1] / "fixtures"


@cache
def conversion_of(name: str, **options: Any) -> Conversion:
    """``fixtures/NAME.hcn`` converted with ``options`` (cached for the session)."""
    return convert(read_network(FIXTURES / f"{name}.hcn"), **options)
