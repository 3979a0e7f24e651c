"""The cadquery hand-off as seen from hullcad's venv, where cadquery cannot be installed.

The cadquery side itself runs in its own venv: ``scripts/test_cadquery_extra.sh``.
"""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import conversion_of

from hullcad.convert import Conversion, write
from hullcad.exchange import read_brep, shell_volume
from hullcad.interop.cadquery import CadqueryError, load_brep, to_cadquery

FIXTURES = Path(__file__).resolve().parents[1] / "fixtures"
HAS_CADQUERY = importlib.util.find_spec("cadquery") is not None


@pytest.fixture(scope="module")
def closed() -> Conversion:
    return conversion_of("tiny_quad", close=True)


def test_the_cadquery_side_imports_no_ocp_nor_numpy() -> None:
    # so it imports in cadquery's venv (OCP 7.9) with hullcad installed --no-deps
    code = (
        "import sys, hullcad.interop.cadquery; "
        "print(sorted(m for m in ('OCP', 'numpy', 'build123d') if m in sys.modules))"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert run.stdout.strip() == "[]"


def test_to_cadquery_in_this_venv(closed: Conversion, tmp_path: Path) -> None:
    write(closed, brep=tmp_path / "hull.brep")
    if HAS_CADQUERY:  # a cadquery on hullcad's OCP: the solid passes as it is
        handoff = to_cadquery(closed)
        assert handoff.shape.isValid() and len(handoff.names) == len(handoff.shape.Faces())
        assert load_brep(tmp_path / "hull.brep").isValid()
    else:  # today: each says why and where to go instead
        with pytest.raises(CadqueryError, match="own venv"):
            to_cadquery(closed)
        with pytest.raises(CadqueryError, match="OCP 7.9"):
            load_brep(tmp_path / "hull.brep")


def test_brep_and_report_carry_what_cadquery_reads(closed: Conversion, tmp_path: Path) -> None:
    brep, report = tmp_path / "hull.brep", tmp_path / "report.json"
    write(closed, brep=brep, report=report)
    # format version 3: the newest OCCT 7.9 (cadquery's) reads
    assert "CASCADE Topology V3" in brep.read_text()[:200]
    assert shell_volume(read_brep(brep)) == pytest.approx(closed.closed.volume, rel=1e-9)
    assert json.loads(report.read_text())["face_names"] == closed.names
