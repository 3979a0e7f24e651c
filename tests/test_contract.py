"""The command line's contract under hostile use (issues 12 and 15), kept as a sweep over
commands x methods x inputs.

For every command, method and input: exit 0 or 4 with a valid result, or exit 2 with exactly
one line on stderr naming the file and what is wrong; never a traceback; no partial output
(an output folder is left as it was); bounded memory. Most cases run in-process through
:func:`hullcad.cli.run` (what the ``hullcad`` script runs); subprocesses only where a fresh
process is the point: memory, two writers at once, another user, the real entry point.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest

from hullcad.cli import run
from hullcad.tolerance import MAX_NETWORK_BYTES, SEW_SHARE

ROOT = Path(__file__).resolve().parent.parent
FIXTURES = ROOT / "fixtures"
BAD = FIXTURES / "bad"
METHODS = ["split", "recursive", "ga", "joint", "exact"]
TINY = sorted(p.stem for p in FIXTURES.glob("tiny_*.hcn"))
ALL = sorted(p.stem for p in FIXTURES.glob("*.hcn"))
#: every method where it takes seconds; on the biggest fixtures (1500 to 1900 faces) the
#: cheapest only: ga takes minutes there, exact 5 to 15 s (tests/test_partition.py has them)
SMALL = TINY + ["type_a"]
BIG = ["type_b", "type_c"]


@dataclass(frozen=True)
class Result:
    code: int
    out: str
    err: str


def invoke(*args: str | Path) -> Result:
    """The command line run in-process on ``args``, its streams captured."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = run([str(a) for a in args])
    return Result(code, out.getvalue(), err.getvalue())


def snapshot(folder: Path) -> dict[str, bytes]:
    """Every file under ``folder`` (hidden ones too: a temporary left behind shows)."""
    return {
        str(p.relative_to(folder)): p.read_bytes() if p.is_file() else b"<dir>"
        for p in sorted(folder.rglob("*"))
        if not p.is_symlink()
    }


def refused(result: Result, name: str | Path) -> str:
    """Exit 2 with one line naming ``name``; the line."""
    assert "Traceback" not in result.err, result.err
    assert result.code == 2, (result.code, result.err)
    lines = result.err.splitlines()
    assert len(lines) == 1, result.err
    assert lines[0].startswith("hullcad: ") and str(name) in lines[0], lines[0]
    assert result.out == ""
    return lines[0]


def valid(path: Path) -> None:
    """``path`` holds a whole file of the format its extension names."""
    data = path.read_bytes()
    suffix = path.suffix.lower()
    if suffix in (".igs", ".iges"):
        assert data.rstrip().splitlines()[-1][72:73] == b"T", path
    elif suffix in (".stp", ".step"):
        assert data.startswith(b"ISO-10303-21;") and data.rstrip().endswith(b"END-ISO-10303-21;")
    elif suffix == ".json":
        json.loads(data, parse_constant=lambda c: pytest.fail(f"{path} holds {c}"))
    elif suffix == ".png":
        assert data.startswith(b"\x89PNG\r\n\x1a\n") and data.endswith(b"IEND\xaeB`\x82")
    elif suffix == ".pdf":
        assert data.startswith(b"%PDF-") and data.rstrip().endswith(b"%%EOF")
    elif suffix == ".svg":
        assert b"<svg" in data[:2000] and data.rstrip().endswith(b"</svg>")
    elif suffix == ".vtu":
        assert data.startswith(b"<?xml") and data.rstrip().endswith(b"</VTKFile>")
    elif suffix == ".obj":
        assert data.startswith(b"# hullcad hexmesh") and b"\nf " in data
    else:
        pytest.fail(f"no check for {path}")


def succeeded(result: Result, *outputs: Path) -> None:
    """Exit 0 or 4, only warning lines on stderr, every output whole."""
    assert "Traceback" not in result.err, result.err
    assert result.code in (0, 4), (result.code, result.err)
    for line in result.err.splitlines():
        assert line.startswith("hullcad: warning: ") or result.code == 4, line
    for path in outputs:
        valid(path)
    leftovers = {p.name for o in outputs for p in o.parent.iterdir() if p.name.startswith(".")}
    assert not leftovers, leftovers


# -- every fixture, every method ----------------------------------------------------------------


@pytest.mark.parametrize("name", ALL)
def test_faces_on_every_fixture(name: str) -> None:
    result = invoke("faces", FIXTURES / f"{name}.hcn", "--json")
    succeeded(result)
    summary = json.loads(result.out)
    assert summary["faces"] == sum(summary["face_sides"].values()) > 0


CASES = [
    (n, m)
    for n in ALL
    for m in (METHODS if n in SMALL else ["split"] if n in BIG else ["split", "exact"])
]


@pytest.mark.parametrize("name,method", CASES)
def test_partition_every_method(name: str, method: str) -> None:
    result = invoke("partition", FIXTURES / f"{name}.hcn", "--method", method, "--json")
    succeeded(result)
    summary = json.loads(result.out)
    assert summary["patches"] >= summary["regions"] >= 1
    assert summary["lower_bound"] is None or summary["lower_bound"] <= summary["patches"]


@pytest.mark.parametrize("name,method", [(n, m) for n in TINY for m in METHODS])
def test_convert_every_method_on_the_tiny_fixtures(name: str, method: str, tmp_path: Path) -> None:
    out = {k: tmp_path / f"hull.{k}" for k in ("igs", "stp", "json")}
    result = invoke(
        "convert", FIXTURES / f"{name}.hcn", "--method", method,
        "-o", out["igs"], "--step", out["stp"], "--report", out["json"],
    )  # fmt: skip
    succeeded(result, *out.values())
    report = json.loads(out["json"].read_text())
    assert report["method"] == method and report["patches"] >= 1
    # every length names its unit (model units are not mm)
    assert "sewing_tolerance_mm" in report and "sewing_tolerance" not in report
    assert report["sewing_tolerance_mm"] == pytest.approx(
        SEW_SHARE * 1000 * _diagonal_m(FIXTURES / f"{name}.hcn"), rel=1e-6
    )


def _diagonal_m(path: Path) -> float:
    from hullcad.network import read_network

    low, high = read_network(path).bbox()
    return float(sum((high - low) ** 2) ** 0.5)


@pytest.mark.parametrize("suffix", [".igs", ".stp", ".brep"])
def test_convert_writes_the_format_its_output_names(suffix: str, tmp_path: Path) -> None:
    out = tmp_path / f"hull{suffix}"
    succeeded(invoke("convert", FIXTURES / "tiny_quad.hcn", "-o", out))
    head = out.read_bytes()[:200]
    if suffix == ".stp":
        assert head.startswith(b"ISO-10303-21;")
    elif suffix == ".igs":
        valid(out)
    else:
        assert b"CASCADE Topology" in head
    if suffix != ".brep":
        check = invoke("check", out, "--network", FIXTURES / "tiny_quad.hcn", "--json")
        succeeded(check)
        assert json.loads(check.out)["faces"] == 1


@pytest.mark.parametrize("suffix", [".png", ".pdf", ".svg"])
def test_pictures_in_the_format_named(suffix: str, tmp_path: Path) -> None:
    plot, layout = tmp_path / f"net{suffix}", tmp_path / f"layout{suffix}"
    succeeded(invoke("plot", FIXTURES / "tiny_merge.hcn", "-o", plot), plot)
    partition = invoke("partition", FIXTURES / "tiny_merge.hcn", "--plot", layout, "--json")
    succeeded(partition, layout)
    again = tmp_path / "again" / f"net{suffix}"
    again.parent.mkdir()
    invoke("plot", FIXTURES / "tiny_merge.hcn", "-o", again)
    assert again.read_bytes() == plot.read_bytes()  # no date, no random ids


def test_hexmesh_check_and_demo(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import hullcad.commands.check

    shown: dict[str, list[float]] = {}
    real_bar = hullcad.commands.check.progress_bar

    @contextlib.contextmanager
    def recording(title: str, total: float) -> Iterator[object]:
        with real_bar(title, total) as update:

            def record(completed: float, **fields: object) -> None:
                shown.setdefault(title, []).append(completed / total)
                update(completed, **fields)

            yield record

    monkeypatch.setattr(hullcad.commands.check, "progress_bar", recording)
    vtu, png = tmp_path / "m.vtu", tmp_path / "m.svg"
    result = invoke("hexmesh", FIXTURES / "tiny_quad.hcn", "--size", "1", "-o", vtu, "--som",
                    "--plot", png, "--json")  # fmt: skip
    succeeded(result, vtu, vtu.with_suffix(".obj"), png)
    assert json.loads(result.out)["cells"] > 10
    assert result.err == ""  # the bars are drawn on a terminal only
    som = shown["SOM"]  # one step per epoch, onward, within the bar
    assert len(som) >= 2 and som == sorted(som) and som[0] > 0 and som[-1] <= 1
    demo = tmp_path / "new" / "demo"
    succeeded(invoke("demo", "-o", demo))
    assert sorted(p.name for p in demo.iterdir()) == sorted(
        ["faces.json", "network.png", "layout.png", "hull.igs", "hull.stp", "report.json"]
    )
    for path in demo.iterdir():
        valid(path)


# -- bad inputs x commands -----------------------------------------------------------------------


def _huge(folder: Path) -> Path:
    """A network file just over the size limit: a valid head, then comment lines."""
    path = folder / "huge.hcn"
    with path.open("wb") as f:
        f.write(b"HULLCAD NETWORK 1\n")
        line = b"# " + b"x" * 1021 + b"\n"
        for _ in range(MAX_NETWORK_BYTES // len(line) + 2):
            f.write(line)
    return path


@pytest.fixture(scope="module")
def bad_inputs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """Every bad network: the fixtures/bad files and those made here (a folder, /dev/zero,
    a file over the limit, zero TOLERANCE, a name with a line break in it)."""
    folder = tmp_path_factory.mktemp("bad")
    inputs = {p.name: p for p in sorted(BAD.iterdir()) if p.name != "README.md"}
    (folder / "folder.hcn").mkdir()
    inputs["folder.hcn"] = folder / "folder.hcn"
    inputs["/dev/zero"] = Path("/dev/zero")
    inputs["huge.hcn"] = _huge(folder)
    zero = folder / "zero-tolerance.hcn"
    zero.write_text(
        (FIXTURES / "tiny_quad.hcn").read_text().replace("TOLERANCE 0.0005", "TOLERANCE 0")
    )
    inputs[zero.name] = zero
    newline = folder / "two\nlines.hcn"
    shutil.copyfile(BAD / "nan-coordinate.hcn", newline)
    inputs["newline"] = newline
    return inputs


def _commands(network: Path, out: Path, shape: Path) -> dict[str, list[str | Path]]:
    return {
        "faces": ["faces", network, "--json"],
        "plot": ["plot", network, "-o", out / "p.png"],
        "partition": ["partition", network, "--method", "ga", "--plot", out / "p.png"],
        "convert": ["convert", network, "-o", out / "h.igs", "--step", out / "h.stp"],
        "hexmesh": ["hexmesh", network, "--size", "1", "-o", out / "m.vtu"],
        "check": ["check", shape, "--network", network],
    }


@pytest.fixture(scope="module")
def tiny_step(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("shape") / "tiny.stp"
    succeeded(invoke("convert", FIXTURES / "tiny_quad.hcn", "-o", path), path)
    return path


@pytest.mark.parametrize("command", ["faces", "plot", "partition", "convert", "hexmesh", "check"])
def test_every_bad_network_is_one_line_and_no_output(
    command: str, bad_inputs: dict[str, Path], tiny_step: Path, tmp_path: Path
) -> None:
    for name, path in bad_inputs.items():
        args = _commands(path, tmp_path, tiny_step)[command]
        t0 = time.perf_counter()
        result = invoke(*args)
        assert str(tiny_step) not in result.err, (name, result.err)
        line = refused(result, str(path).replace("\n", "\\n"))
        assert "\n" not in line
        assert snapshot(tmp_path) == {}, name
        assert time.perf_counter() - t0 < 20, name  # refused at reading, before any work


NO_FACE = {
    "apart.hcn": "HULLCAD NETWORK 1\nPOLYCURVE A\n 0 0 0\n 1 0 0\nEND\n"
    "POLYCURVE B\n 0 1 0\n 1 1 1\nEND\n",
}
#: a network on one line spans no surface: every command that lays it out says so
ONE_LINE = {"one-curve.hcn": "HULLCAD NETWORK 1\nPOLYCURVE A\n 0 0 0\n 1 0 0\nEND\n"}


@pytest.mark.parametrize("method", METHODS)
def test_a_network_without_faces_is_one_line(method: str, tmp_path: Path) -> None:
    for name, text in {**NO_FACE, **ONE_LINE}.items():
        (tmp_path / name).write_text(text)
        commands = [
            ["partition", tmp_path / name, "--method", method],
            ["convert", tmp_path / name, "--method", method, "-o", tmp_path / "h.igs"],
        ]
        if name in NO_FACE:
            assert json.loads(invoke("faces", tmp_path / name, "--json").out)["faces"] == 0
        else:
            commands.append(["faces", tmp_path / name, "--json"])
        for args in commands:
            line = refused(invoke(*args), name)
            if name in NO_FACE:
                assert "the polycurves enclose no face" in line
            else:
                assert "every point lies on one line" in line and "span no surface" in line
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted({**NO_FACE, **ONE_LINE})


def test_check_refuses_what_is_not_a_shape(tmp_path: Path) -> None:
    (tmp_path / "empty.stp").write_bytes(b"")
    (tmp_path / "junk.igs").write_bytes(os.urandom(4000))
    (tmp_path / "folder.stp").mkdir()
    (tmp_path / "zero.stp").symlink_to("/dev/zero")
    shutil.copyfile(FIXTURES / "tiny_quad.hcn", tmp_path / "net.hcn")
    shutil.copyfile(FIXTURES / "tiny_quad.hcn", tmp_path / "net.step")
    cases = {
        "empty.stp": "empty file",
        "junk.igs": "",
        "folder.stp": "is a folder",
        "zero.stp": "not a regular file",
        "net.hcn": "a network, not a shape (`hullcad convert` makes one)",
        "net.step": ".hcn network text, not a STEP file",
        "missing.igs": "no such file",
    }
    before = snapshot(tmp_path)
    for name, fragment in cases.items():
        line = refused(invoke("check", tmp_path / name, "--plot", tmp_path / "c.png"), name)
        assert fragment in line, line
    assert snapshot(tmp_path) == before


def test_benign_variants_read_as_the_network(tmp_path: Path) -> None:
    """UTF-16, a byte-order mark, CRLF, tabs, repeated points: the same faces (warnings only)."""
    text = (FIXTURES / "tiny_merge.hcn").read_text()
    variants = {
        "bom.hcn": b"\xef\xbb\xbf" + text.encode(),
        "utf16.hcn": text.encode("utf-16"),
        "crlf.hcn": text.replace("\n", "\r\n").encode(),
        "tabs.hcn": text.replace("  ", "\t").replace(" ", "\t ").encode(),
        "ff-comment.hcn": text.replace("\n# ", "\n# \f\u2028 ", 1).encode(),
    }
    expected = invoke("faces", FIXTURES / "tiny_merge.hcn", "--json").out
    for name, data in variants.items():
        (tmp_path / name).write_bytes(data)
        result = invoke("faces", tmp_path / name, "--json")
        succeeded(result)
        assert result.out == expected, name


# -- outputs -------------------------------------------------------------------------------------


@pytest.fixture
def no_computation(monkeypatch: pytest.MonkeyPatch) -> None:
    """Outputs must be refused before any computation: reaching it fails the test."""

    def forbidden(*args: object, **kwargs: object) -> None:
        pytest.fail("computed before refusing the output")

    for target in (
        "hullcad.network.faces_of",
        "hullcad.commands.network.faces_of",
        "hullcad.commands.slice.faces_of",
        "hullcad.convert.convert",
    ):
        monkeypatch.setattr(target, forbidden)


def _output_cases(folder: Path) -> list[tuple[list[str | Path], str, str]]:
    """(arguments, path the line must name, fragment) for outputs that must be refused."""
    net = folder / "net.hcn"
    (folder / "out.igs").mkdir()
    (folder / "link.igs").symlink_to(net)
    (folder / "file").write_text("a file, not a folder")
    os.link(net, folder / "hard.igs")
    igs = folder / "h.igs"
    return [
        (["convert", net, "-o", net], "net.hcn", "-o writes IGES, STEP, BREP"),
        (["convert", net, "-o", folder / "link.igs"], "link.igs", "is the input"),
        (["convert", net, "-o", folder / "hard.igs"], "hard.igs", "is the input"),
        (["convert", net, "-o", igs, "--step", igs], "h.igs", "--step writes STEP"),
        (["convert", net, "-o", folder / "x.stp", "--step", folder / "x.stp"], "x.stp",
         "-o and --step both write STEP"),
        (["convert", net, "-o", folder / "x.stp", "--step", folder / "y.igs"], "y.igs",
         "--step writes STEP (.stp .step), not extension .igs"),
        (["convert", net, "-o", folder / "out.igs"], "out.igs", "is a folder"),
        (["convert", net, "-o", folder / "missing" / "h.igs"], "h.igs", "does not exist"),
        (["convert", net, "-o", folder / "file" / "h.igs"], "h.igs", "is not a folder"),
        (["convert", net, "-o", igs, "--report", folder / "missing" / "r.json"], "r.json",
         "does not exist"),
        (["convert", net, "-o", igs, "--report", folder / "r.txt"], "r.txt",
         "--report writes JSON"),
        (["plot", net, "-o", folder / "p.jpg"], "p.jpg", "-o writes PNG, PDF, SVG"),
        (["plot", net, "-o", folder / "dev.png"], "dev.png", "not a regular file"),
        (["partition", net, "--plot", folder / "missing" / "p.png"], "p.png", "does not exist"),
        (["hexmesh", net, "--size", "1", "-o", folder / "m.vtk"], "m.vtk", "-o writes VTU"),
        (["hexmesh", net, "--size", "1", "-o", folder / "m.vtu", "--plot", folder / "m.obj"],
         "m.obj", "--plot writes PNG"),
        (["demo", "-o", folder / "file"], "file", "is not a folder"),
        (["demo", "-o", folder / "net.hcn" / "x"], "x", "is not a folder"),
    ]  # fmt: skip


def test_outputs_are_checked_before_computing(tmp_path: Path, no_computation: None) -> None:
    shutil.copyfile(FIXTURES / "tiny_quad.hcn", tmp_path / "net.hcn")
    (tmp_path / "dev.png").symlink_to("/dev/null")
    cases = _output_cases(tmp_path)
    before = snapshot(tmp_path)
    for args, name, fragment in cases:
        line = refused(invoke(*args), name)
        assert fragment in line, (args, line)
        assert snapshot(tmp_path) == before, args
    assert (tmp_path / "net.hcn").read_bytes() == (FIXTURES / "tiny_quad.hcn").read_bytes()


def test_symlinked_output_is_written_through(tmp_path: Path) -> None:
    real = tmp_path / "real"
    real.mkdir()
    (tmp_path / "hull.stp").symlink_to(real / "hull.stp")
    succeeded(invoke("convert", FIXTURES / "tiny_quad.hcn", "-o", tmp_path / "hull.stp"))
    assert (tmp_path / "hull.stp").is_symlink()
    valid(real / "hull.stp")


def test_a_failing_writer_leaves_nothing(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The IGES is written, then the STEP writer fails (disk full): no file is left, and the
    files that were there before keep their content."""
    igs, stp, report = tmp_path / "h.igs", tmp_path / "h.stp", tmp_path / "r.json"
    igs.write_text("old")

    def full(shape: object, path: Path, *args: object, **kwargs: object) -> None:
        Path(path).write_bytes(b"half a STEP")
        raise OSError(28, "No space left on device", str(path))

    monkeypatch.setattr("hullcad.convert.write_step", full)
    args = ["convert", FIXTURES / "tiny_quad.hcn", "-o", igs, "--step", stp, "--report", report]
    line = refused(invoke(*args), "h.stp")
    assert "No space left on device" in line
    assert snapshot(tmp_path) == {"h.igs": b"old"}


def test_two_writers_of_one_output_leave_one_whole_file(tmp_path: Path) -> None:
    out = tmp_path / "p.png"
    whole = {}
    for name in ("tiny_quad", "tiny_pentagon"):
        succeeded(invoke("plot", FIXTURES / f"{name}.hcn", "-o", out), out)
        whole[name] = out.read_bytes()
    out.unlink()
    procs = [
        subprocess.Popen(
            [sys.executable, "-m", "hullcad", "plot", FIXTURES / f"{name}.hcn", "-o", out],
            stderr=subprocess.PIPE,
        )
        for name in whole
    ]
    for proc in procs:
        _, err = proc.communicate(timeout=120)
        assert proc.returncode == 0, err
    assert out.read_bytes() in whole.values()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.png"]


# -- processes of their own ----------------------------------------------------------------------


def _unprivileged() -> list[str]:
    """A command prefix that runs as a user without root's rights (root reads everything)."""
    if os.geteuid() != 0:
        return []
    if shutil.which("setpriv") is None:
        pytest.skip("running as root without setpriv: cannot drop the rights")
    prefix = ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups"]
    probe = subprocess.run(  # a checkout in a private folder (mktemp -d) is not theirs to read
        [*prefix, sys.executable, "-c", "import hullcad"], capture_output=True, timeout=60
    )
    if probe.returncode != 0:
        pytest.skip("an unprivileged user cannot import hullcad from this checkout")
    return prefix


def _open_folder() -> Path:
    """A new folder every user can reach (pytest's tmp folders are private to their owner)."""
    folder = Path(tempfile.mkdtemp(prefix="hullcad-contract-"))
    folder.chmod(0o777)
    return folder


@pytest.fixture
def shared() -> Iterator[Path]:
    folder = _open_folder()
    yield folder
    shutil.rmtree(folder, ignore_errors=True)


def _hullcad(*args: str | Path) -> Result:
    """``python -m hullcad ARGS`` in a fresh process."""
    config = _open_folder()  # matplotlib's cache
    done = subprocess.run(
        [sys.executable, "-m", "hullcad", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, "MPLCONFIGDIR": str(config)},
    )
    shutil.rmtree(config, ignore_errors=True)
    return Result(done.returncode, done.stdout, done.stderr)


#: the command line on sys.argv[2:], then the process's own peak memory (MB) into sys.argv[1]
MEASURED = """
import sys
from hullcad.cli import run
from hullcad.cli_support import peak_memory_mb
code = run(sys.argv[2:])
open(sys.argv[1], "w").write(str(peak_memory_mb()))
sys.exit(code)
"""


def _measured(folder: Path, *args: str | Path) -> tuple[Result, int]:
    """The command line in a fresh process: its result and its peak memory (MB)."""
    if not Path("/proc/self/status").exists():
        pytest.skip("no /proc: cannot read a process's peak memory")
    side = folder / "peak.txt"
    done = subprocess.run(
        [sys.executable, "-c", MEASURED, side, *map(str, args)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    peak = int(side.read_text())
    side.unlink()
    return Result(done.returncode, done.stdout, done.stderr), peak


#: runs each argument list of its JSON input through the command line in this one process and
#: prints [exit code, stdout, stderr] for each, as JSON
BATCH = """
import contextlib, io, json, sys
from hullcad.cli import run
results = []
for args in json.loads(sys.argv[1]):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = run(args)
    results.append([code, out.getvalue(), err.getvalue()])
print(json.dumps(results))
"""


def test_unreadable_input_and_read_only_folder(shared: Path) -> None:
    """As a user without root's rights (root may read and write anything), in one process."""
    prefix = _unprivileged()
    net = shared / "net.hcn"
    shutil.copyfile(FIXTURES / "tiny_quad.hcn", net)
    net.chmod(0o644)
    locked = shared / "locked"
    locked.mkdir()
    locked.chmod(0o555)
    secret = shared / "secret.hcn"
    shutil.copyfile(FIXTURES / "tiny_quad.hcn", secret)
    secret.chmod(0o000)
    cases = [
        (["faces", secret], "secret.hcn", "cannot read: Permission denied"),
        (["convert", net, "-o", locked / "h.igs"], "h.igs", "cannot write in"),
        (["convert", net, "-o", shared / "h.igs", "--step", locked / "h.stp"], "h.stp",
         "cannot write in"),
        (["convert", net, "-o", shared / "h.igs", "--report", locked / "r.json"], "r.json",
         "cannot write in"),
        (["plot", net, "-o", locked / "p.png"], "p.png", "cannot write in"),
        (["demo", "-o", locked / "demo"], "demo", "cannot write in"),
    ]  # fmt: skip
    batch = json.dumps([[str(a) for a in args] for args, _, _ in cases])
    env = {k: v for k, v in os.environ.items() if k != "MPLCONFIGDIR"}
    done = subprocess.run(  # no home: matplotlib's own complaints must not reach stderr
        [*prefix, sys.executable, "-c", BATCH, batch],
        capture_output=True,
        text=True,
        timeout=300,
        env={**env, "HOME": "/nonexistent"},
    )
    assert done.returncode == 0, done.stderr
    for (_args, name, fragment), (code, out, err) in zip(
        cases, json.loads(done.stdout), strict=True
    ):
        line = refused(Result(code, out, err), name)
        assert fragment in line, line
    assert sorted(p.name for p in shared.iterdir()) == ["locked", "net.hcn", "secret.hcn"]
    assert list(locked.iterdir()) == []


def test_endless_and_huge_inputs_in_bounded_memory(tmp_path: Path) -> None:
    huge = _huge(tmp_path)
    for path, fragment in [
        ("/dev/zero", "binary file (NUL bytes)"),
        (huge, "larger than 64 MiB, the limit for a network file"),
    ]:
        t0 = time.perf_counter()
        result, peak_mb = _measured(tmp_path, "faces", path)
        line = refused(result, path)
        assert fragment in line
        assert peak_mb < 1000, peak_mb  # main read 3.7 GB of /dev/zero, then a traceback
        assert time.perf_counter() - t0 < 60


def test_the_entry_point_keeps_the_contract(tmp_path: Path) -> None:
    version = _hullcad("--version")
    assert version.code == 0 and version.out.startswith("hullcad ")
    for args, fragment in [
        (["faces", BAD / "coordinate-beyond-bound.hcn"], "bound"),
        (["convert", FIXTURES / "tiny_quad.hcn"], "Missing option '-o'"),
        (["nosuchcommand"], "No such command"),
    ]:  # fmt: skip
        result = _hullcad(*args)
        assert "Traceback" not in result.err
        assert result.code == 2, result.err
        assert len(result.err.splitlines()) == 1 and fragment in result.err, result.err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    "args,fragment",
    [
        (["partition", "NET", "--method", "best"], "'best' is not one of split, recursive"),
        (["partition", "NET", "--seed", "-1"], "-1 is below zero"),
        (["partition", "NET", "--max-combs", "0"], "--max-combs"),
        (["partition", "NET", "--time-limit", "inf"], "inf is not a finite number above zero"),
        (["convert", "NET", "-o", "h.igs", "--triangles", "many"], "'many' is not one of"),
        (["hexmesh", "NET", "--size", "nan", "-o", "m.vtu"], "nan is not a finite number"),
        (["hexmesh", "NET", "--size", "-1", "-o", "m.vtu"], "-1.0 is not a finite number"),
        (["check", "h.stp", "--gate", "lax"], "'lax' is not one of strict, pdq"),
    ],
)
def test_option_values_are_checked(
    args: list[str], fragment: str, tmp_path: Path, no_computation: None
) -> None:
    net = str(FIXTURES / "tiny_quad.hcn")
    result = invoke(*[net if a == "NET" else str(tmp_path / a) if "." in a else a for a in args])
    assert fragment in refused(result, "Invalid value"), result.err
    assert list(tmp_path.iterdir()) == []


#: (option, a value its rule refuses, the command and flag that take it)
REFUSED = [
    ("method", "best", ["partition", "NET", "--method"]),
    ("triangles", "many", ["convert", "NET", "-o", "h.igs", "--triangles"]),
    ("time_limit", 0.0, ["partition", "NET", "--time-limit"]),
    ("seed", -1, ["partition", "NET", "--seed"]),
    ("fit_tol_mm", float("inf"), ["convert", "NET", "-o", "h.igs", "--fit-tol-mm"]),
    ("max_poles", 0, ["convert", "NET", "-o", "h.igs", "--max-poles"]),
    ("gate", "lax", ["check", "h.stp", "--gate"]),
]


@pytest.mark.parametrize(("name", "value", "args"), REFUSED, ids=[r[0] for r in REFUSED])
def test_one_rule_per_option_for_every_caller(
    name: str, value: object, args: list[str], tmp_path: Path
) -> None:
    """The command line, a batch manifest's options and the Python API refuse a value with
    the same words: one rule per option (``hullcad.options``), before any computation."""
    from hullcad.batch.jobs import BatchError, HullOptions, validate
    from hullcad.check.gates import limits
    from hullcad.convert import surfaced
    from hullcad.network import read_network
    from hullcad.options import RULES, OptionError

    problem = RULES[name].problem(value)
    assert problem is not None
    net = str(FIXTURES / "tiny_quad.hcn")
    cli = [net if a == "NET" else str(tmp_path / a) if "." in a else a for a in args]
    assert f"': {problem} (see" in refused(invoke(*cli, str(value)), "Invalid value")
    if name in HullOptions.__dataclass_fields__:
        with pytest.raises(BatchError, match=re.escape(f"hulls.csv:2: {name} {problem}")):
            validate(HullOptions(), "hulls.csv:2", **{name: value})
    with pytest.raises(OptionError, match=re.escape(f"{name} {problem}")):
        if name == "gate":
            limits(str(value))
        else:
            surfaced(read_network(FIXTURES / "tiny_quad.hcn"), **{name: value})
    assert list(tmp_path.iterdir()) == []


def test_help_has_no_raw_markup() -> None:
    result = invoke("hexmesh", "--help")
    assert result.code == 0
    assert "``" not in result.out and "seconds is the meshing" in " ".join(result.out.split())
    faces = invoke("faces", "--help")
    assert "print the figures as JSON" in faces.out
