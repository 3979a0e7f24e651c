"""Units M, MM, FT and IN through the whole pipeline: the network text and JSON, the IGES and
STEP unit flags, and the check's scaling to millimetres."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from hullcad.check.file_check import inspect_file
from hullcad.convert import convert, write
from hullcad.errors import NetworkError
from hullcad.exchange import read_shape
from hullcad.network import read_network
from hullcad.network.hcn import format_hcn, parse_hcn
from hullcad.network.jsonio import format_json, parse_json
from hullcad.network.model import Network
from hullcad.tolerance import FIT_MM, MM_PER_UNIT, unit_scale

FIXTURES = Path(__file__).parent.parent / "fixtures"
#: IGES global-section unit flag and name, and the STEP unit entity, for each unit
IGES_FLAGS = {"M": ("6", "M"), "MM": ("2", "MM"), "FT": ("4", "FT"), "IN": ("1", "INCH")}
STEP_UNITS = {
    "M": "SI_UNIT($,.METRE.)",
    "MM": "SI_UNIT(.MILLI.,.METRE.)",
    "FT": "CONVERSION_BASED_UNIT('FOOT'",
    "IN": "CONVERSION_BASED_UNIT('INCH'",
}


def in_units(network: Network, units: str) -> Network:
    """The same hull with its coordinates and tolerance expressed in ``units``."""
    k = unit_scale(network.units, units)
    curves = tuple(
        c.with_points(c.points * k, c.knuckles, c.crossings, c.point_lines)
        for c in network.polycurves
    )
    return Network(curves, units=units, tolerance=network.tolerance * k)  # type: ignore[arg-type]


def iges_global(path: Path) -> list[str]:
    text = "".join(line[:72] for line in path.read_text().splitlines() if line[72:73] == "G")
    return text.split(",")


def test_the_foot_and_the_inch_are_the_international_ones() -> None:
    assert MM_PER_UNIT == {"M": 1000.0, "MM": 1.0, "FT": 304.8, "IN": 25.4}
    assert unit_scale("FT", "IN") == pytest.approx(12.0, rel=1e-15)


@pytest.mark.parametrize("units", ["FT", "IN"])
def test_hcn_and_json_keep_feet_and_inches(units: str) -> None:
    net = in_units(read_network(FIXTURES / "tiny_quad.hcn"), units)
    back = parse_hcn(format_hcn(net))
    assert back.units == units and back == net
    assert parse_json(format_json(net)) == net
    assert back.tolerances.to_mm(1.0) == MM_PER_UNIT[units]


def test_unknown_units_name_the_four() -> None:
    text = (FIXTURES / "tiny_quad.hcn").read_text().replace("UNITS M", "UNITS YD")
    with pytest.raises(NetworkError, match=r"unknown UNITS 'YD' \(M, MM, FT or IN\)"):
        parse_hcn(text, "q.hcn")


@pytest.mark.parametrize("units", ["M", "MM", "FT", "IN"])
def test_files_declare_the_unit_and_check_scales_it(units: str, tmp_path: Path) -> None:
    """The same hull in four units: files carry the unit, and every check figure in mm agrees."""
    base = read_network(FIXTURES / "tiny_quad.hcn")
    net = in_units(base, units)
    iges, step = tmp_path / "q.igs", tmp_path / "q.stp"
    write(convert(net), iges=iges, step=step)
    flag, name = IGES_FLAGS[units]
    fields = iges_global(iges)
    assert (fields[13], fields[14]) == (flag, f"{len(name)}H{name}")
    assert STEP_UNITS[units] in step.read_text()
    span_mm = np.ptp(np.vstack([c.points for c in base.polycurves])[:, 0]) * 1000.0
    for path in (iges, step):
        from OCP.Bnd import Bnd_Box
        from OCP.BRepBndLib import BRepBndLib

        box = Bnd_Box()
        BRepBndLib.Add_s(read_shape(path, "MM"), box)
        assert box.CornerMax().X() - box.CornerMin().X() == pytest.approx(span_mm, rel=1e-6)
        report = inspect_file(path, net).report("strict")
        assert report.passed, report.failures
        assert report.network_max_mm is not None and report.network_max_mm < FIT_MM
