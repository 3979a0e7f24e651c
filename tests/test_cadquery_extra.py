"""cadquery in its own venv, as CI can afford it: ``scripts/test_cadquery_extra.sh`` makes a
venv with cadquery (OCP 7.9) and runs ``tests_cadquery/`` there against this venv's hullcad
(OCP 8), the two sides joined by a BREP hand-off. About 70 s of install and 30 s of tests."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_cadquery_reads_what_hullcad_hands_over(tmp_path: Path) -> None:
    env = dict(os.environ, CQ_VENV=str(tmp_path / "cqvenv"), HULLCAD_VENV=sys.prefix)
    result = subprocess.run(
        ["bash", str(ROOT / "scripts" / "test_cadquery_extra.sh")],
        env=env,
        capture_output=True,
        text=True,
        timeout=1200,
    )
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    summary = result.stdout.strip().splitlines()[-1]
    assert re.search(r"\b\d+ passed\b", summary), summary
    assert not re.search(r"\b\d+ (failed|errors?)\b", summary), summary
