"""cadquery in its own venv, as CI can afford it: ``scripts/test_cadquery_extra.sh`` makes a
venv with cadquery (OCP 7.9) and runs ``tests_cadquery/`` there against this venv's hullcad
(OCP 8), the two sides joined by a BREP hand-off. About 70 s of install and 30 s of tests.

The script is started as soon as the session has collected this test (``conftest.py``,
``pytest_collection_finish``), so that its downloads run beside the other tests; the test
waits for it and reads what it printed."""

from __future__ import annotations

import re

import pytest
from conftest import CADQUERY_SIDE


def test_cadquery_reads_what_hullcad_hands_over(request: pytest.FixtureRequest) -> None:
    side = request.config.stash[CADQUERY_SIDE]
    returncode, output = side.wait(timeout=1200)
    assert returncode == 0, output[-6000:]
    summary = output.strip().splitlines()[-1]
    assert re.search(r"\b\d+ passed\b", summary), summary
    assert not re.search(r"\b\d+ (failed|errors?)\b", summary), summary
