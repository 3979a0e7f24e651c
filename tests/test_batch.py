"""``hullcad batch``: every fixture, a corrupt file and one that fails the gate, on the local
cluster and on a scheduler with two workers started as a user would; killed half-way and
resumed; limits; manifests; exit codes."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from conftest import run_hullcad

from hullcad.batch import BatchError, HullOptions, Limits, make_jobs, run_batch, run_task
from hullcad.batch.isolate import run_forked
from hullcad.batch.rows import COLUMNS, RUN_COLUMNS, exit_code, new_row
from hullcad.batch.task import ROW_FILE
from hullcad.tolerance import FIT_MM, G1_DEG, GAP_MM

ROOT = Path(__file__).resolve().parent.parent
FIXTURES = ROOT / "fixtures"
CORRUPT = FIXTURES / "bad" / "nan-coordinate.hcn"
#: a hull that converts and fails the gate: type_a with its patches held to one bicubic
#: span each (16 poles, the layout not re-solved), which cannot follow its curves
LEAN = {"max_poles": 16, "fit_limits": False}
TINY = sorted(FIXTURES.glob("tiny_*.hcn"))
#: the fixtures a batch of the fixture folder leaves out: their conversions take minutes
#: each and are tested on their own; the batch's rows, limits and resumption do not depend
#: on the hull
HEAVY = {"series60_cb070", "type_b", "type_c"}
FLEET = sorted(p for p in FIXTURES.glob("*.hcn") if p.stem not in HEAVY)
#: seconds a whole ``hullcad batch`` run of the fixtures may take
BATCH_S = 1800


def summary(outdir: Path) -> dict:
    return json.loads((outdir / "summary.json").read_text())


def steady(rows: list[dict]) -> list[dict]:
    """Rows without the columns that depend on the run (time, memory, reuse)."""
    return [{k: v for k, v in row.items() if k not in RUN_COLUMNS} for row in rows]


@pytest.fixture(scope="module")
def fleet(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A folder of the fixture hulls but the heavy ones (links to them)."""
    folder = tmp_path_factory.mktemp("fleet")
    for path in FLEET:
        (folder / path.name).symlink_to(path)
    return folder


@pytest.fixture(scope="module")
def failing(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A manifest of one hull that fails the gate (LEAN), a copy under a name of its own
    (a link would be the fleet's type_a: a batch takes a file once)."""
    folder = tmp_path_factory.mktemp("failing")
    shutil.copyfile(FIXTURES / "type_a.hcn", folder / "type_a_lean.hcn")
    manifest = folder / "lean.csv"
    manifest.write_text(
        f"input,{','.join(LEAN)}\ntype_a_lean.hcn,{','.join(map(str, LEAN.values()))}\n"
    )
    return manifest


@pytest.fixture(scope="module")
def local(
    fleet: Path, failing: Path, tmp_path_factory: pytest.TempPathFactory
) -> tuple[Path, subprocess.CompletedProcess, dict]:
    """The batch of the fleet's folder and the two odd ones on the local cluster's default
    workers: OUTDIR, the run, its summary (as written then: later tests run again into the
    same OUTDIR)."""
    out = tmp_path_factory.mktemp("local")
    result = run_hullcad("batch", fleet, CORRUPT, failing, "-o", out, timeout=BATCH_S)
    return out, result, summary(out)


def test_rows_and_exit_code_on_the_fleet(
    local: tuple[Path, subprocess.CompletedProcess, dict], failing: Path
):
    out, result, written = local
    assert result.returncode == 2, result.stderr  # the corrupt file could not be read
    rows = written["hulls"]
    fixtures = FLEET  # the rows in the folder's order, then the files named
    assert [Path(r["input"]).resolve() for r in rows] == [
        *fixtures,
        CORRUPT,
        failing.parent / "type_a_lean.hcn",
    ]
    assert all(list(r) == list(COLUMNS) for r in rows)
    for row, path in zip(rows[: len(fixtures)], fixtures, strict=True):
        assert row["status"] == "passed", (row["name"], row["error"])
        report = json.loads((out / "hulls" / path.stem / f"{path.stem}.report.json").read_text())
        assert row["patches"] == report["patches"] >= 1
        assert row["poles"] == sum(u * v for u, v in (p["poles"] for p in report["per_patch"]))
        assert (
            row["gaps"] == 0 and row["max_gap_mm"] <= GAP_MM and row["g1_smooth_max_deg"] <= G1_DEG
        )
        assert row["network_max_mm"] <= FIT_MM and row["error"] is None and row["volume_m3"] is None
        assert row["seconds"] > 0 and row["peak_mb"] > 0 and row["cached"] is False
        for kind, file in files_of(out, path.stem).items():
            assert file.stat().st_size > 0, kind
    corrupt, failing = rows[-2:]
    assert corrupt["status"] == "unreadable" and corrupt["patches"] is None
    assert corrupt["error"] == f"{CORRUPT}:7: polycurve A: x coordinate 'nan' is not finite"
    assert result.stderr.strip().splitlines() == [f"hullcad: {corrupt['error']}"]
    # the patches stray from the designer's curves between their points
    assert failing["status"] == "failed" and failing["name"] == "type_a_lean"
    assert failing["error"].startswith("STEP: curve_max_mm = ")
    assert "IGES: curve_max_mm = " in failing["error"]
    assert written["counts"] == {"passed": len(fixtures), "failed": 1, "unreadable": 1}


def files_of(out: Path, name: str) -> dict[str, Path]:
    """A converted hull's files in ``out``."""
    folder = out / "hulls" / name
    return {
        "iges": folder / f"{name}.igs",
        "step": folder / f"{name}.stp",
        "layout": folder / f"{name}.layout.png",
    }


def test_csv_and_html_hold_the_rows(local: tuple[Path, subprocess.CompletedProcess, dict]) -> None:
    import csv

    out, _, written = local
    rows = written["hulls"]
    with (out / "summary.csv").open() as table:
        cells = list(csv.DictReader(table))
    assert [c["name"] for c in cells] == [r["name"] for r in rows]
    assert [c["status"] for c in cells] == [r["status"] for r in rows]
    assert [c["patches"] for c in cells] == [
        "" if r["patches"] is None else str(r["patches"]) for r in rows
    ]
    page = (out / "summary.html").read_text()
    pictures = [r["name"] for r in rows if r["patches"] is not None]
    assert page.count("<img ") == len(pictures)
    for name in pictures:
        assert f'src="hulls/{name}/{name}.layout.png"' in page
    assert "x coordinate &#x27;nan&#x27; is not finite" in page


def test_done_hulls_are_skipped_and_exit_codes_follow_the_rows(
    local: tuple[Path, subprocess.CompletedProcess, dict], fleet: Path, failing: Path
) -> None:
    out, _, _ = local
    # all done before: no conversion
    failed = run_hullcad("batch", fleet, failing, "-o", out, timeout=BATCH_S)
    assert failed.returncode == 4, failed.stderr
    assert summary(out)["converted"] == 0
    assert all(r["cached"] for r in summary(out)["hulls"])
    passed = run_hullcad("batch", fleet, "-o", out, timeout=BATCH_S)
    assert passed.returncode == 0, passed.stderr
    assert summary(out)["counts"] == {"passed": len(FLEET)}


# ------------------------------------------------------------------------------------------
# an explicit scheduler and two workers, started as a user would


@pytest.fixture
def scheduler(tmp_path: Path) -> Iterator[str]:
    """``dask scheduler`` and two ``dask worker`` processes on loopback; the address."""
    from distributed import Client

    dask = Path(sys.executable).parent / "dask"
    info = tmp_path / "scheduler.json"
    common = ["--no-dashboard"]
    procs = [
        subprocess.Popen(
            [dask, "scheduler", "--host", "127.0.0.1", "--port", "0", "--scheduler-file", info]
            + common,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
    ]
    try:
        deadline = time.monotonic() + 120
        while not info.exists():
            assert time.monotonic() < deadline, "the scheduler did not start"
            time.sleep(0.2)
        for k in range(2):
            args = ["worker", "--scheduler-file", info, "--nthreads", "1", "--name", f"w{k}"]
            args += ["--local-directory", tmp_path / f"w{k}", *common]
            procs.append(
                subprocess.Popen(
                    [dask, *args], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
                )
            )
        address = json.loads(info.read_text())["address"]
        with Client(address, timeout=60) as client:
            client.wait_for_workers(2, timeout=300)
            assert len(client.scheduler_info()["workers"]) == 2
        yield address
    finally:
        for proc in reversed(procs):
            proc.terminate()
        for proc in procs:
            try:
                proc.wait(timeout=60)
            except subprocess.TimeoutExpired:
                proc.kill()


def test_explicit_scheduler_gives_the_same_summary(
    local: tuple[Path, subprocess.CompletedProcess, dict],
    fleet: Path,
    failing: Path,
    scheduler: str,
    tmp_path: Path,
) -> None:
    # the small hulls and the two odd ones (as the local run named them): the rows a
    # scheduler makes are what matters, and the whole fleet through it again would double
    # the suite's longest test
    out = tmp_path / "remote"
    small = [fleet / p.name for p in TINY] + [fleet / "wigley.hcn", fleet / "type_a.hcn"]
    inputs = [*small, CORRUPT, failing]
    result = run_hullcad("batch", *inputs, "-o", out, "--scheduler", scheduler, timeout=BATCH_S)
    assert result.returncode == 2, result.stderr
    remote = summary(out)
    assert remote["where"] == scheduler and remote["converted"] == len(remote["hulls"])
    assert len(remote["hulls"]) == len(inputs)
    names = {r["name"] for r in remote["hulls"]}
    ours = [r for r in local[2]["hulls"] if r["name"] in names]

    def by_name(rows: list[dict]) -> list[dict]:
        return sorted(steady(rows), key=lambda r: r["name"])

    assert by_name(remote["hulls"]) == by_name(ours)


# ------------------------------------------------------------------------------------------
# killed half-way, run again


def test_killed_batch_resumes_with_only_what_was_left(tmp_path: Path) -> None:
    # the tiny hulls go first: the batch is killed after two of them, with three or more left
    inputs = [*TINY, FIXTURES / "type_a.hcn", FIXTURES / "wigley.hcn"]
    out = tmp_path / "out"
    args = [sys.executable, "-m", "hullcad", "batch", *map(str, inputs), "-o", str(out)]
    batch = subprocess.Popen(
        [*args, "--workers", "1"],
        cwd=ROOT,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,  # its own process group: workers and hulls are killed with it
    )
    deadline = time.monotonic() + 600
    while len(list(out.glob(f"hulls/*/{ROW_FILE}"))) < 2:
        assert batch.poll() is None, "the batch ended before it could be killed"
        assert time.monotonic() < deadline, "no hull done in time"
        time.sleep(0.05)
    os.killpg(batch.pid, signal.SIGKILL)
    batch.wait()
    done = {p.parent.name: p.stat().st_mtime_ns for p in out.glob(f"hulls/*/{ROW_FILE}")}
    assert 2 <= len(done) < len(inputs)
    assert not (out / "summary.json").exists()
    result = run_hullcad("batch", *inputs, "-o", out, "--workers", "1", timeout=BATCH_S)
    assert result.returncode == 0, result.stderr
    rows = summary(out)["hulls"]
    assert {r["name"] for r in rows if r["cached"]} == set(done)
    assert summary(out)["converted"] == len(inputs) - len(done)
    assert all(r["status"] == "passed" for r in rows)
    for name, mtime in done.items():  # the hulls done before were left alone
        assert (out / "hulls" / name / ROW_FILE).stat().st_mtime_ns == mtime
    assert not list(out.glob("hulls/*/.*"))  # no temporary file of the killed hull is left


# ------------------------------------------------------------------------------------------
# limits, in this process (the serial loop runs the same task)


def test_a_hull_past_its_limits_is_reported_and_the_others_go_on(tmp_path: Path) -> None:
    # a hull's process starts with what a child of this one has resident (and, after other
    # tests, may fit its work in freed heap), so the limit is half of that: past from the start
    limit = child_start_mb() / 2
    manifest = tmp_path / "hulls.csv"
    manifest.write_text(
        "input,timeout,memory_mb\n"
        f"{TINY[0]},,\n"
        f"{FIXTURES / 'type_a.hcn'},0.3,\n"
        f"{FIXTURES / 'type_a_plus.hcn'},,{limit:.0f}\n"
    )
    out = tmp_path / "out"
    jobs = make_jobs([manifest], out, HullOptions(plots=False))
    result = run_batch(jobs, out, serial=True, progress=False)
    first, slow, big = result.rows
    assert first["status"] == "passed"
    assert slow["status"] == "timeout" and slow["error"] == "timeout: stopped after 0.3 s"
    assert 0.3 <= slow["seconds"] < 5
    assert big["status"] == "memory" and big["error"].startswith("memory: ")
    assert f"past the {limit:.0f} MB limit" in big["error"]
    assert big["peak_mb"] > limit
    assert result.exit_code == 4
    assert not (Path(jobs[1].folder) / ROW_FILE).exists()  # tried again next time
    again = run_batch(jobs, out, serial=True, progress=False)
    assert [r["cached"] for r in again.rows] == [True, False, False]
    roomy = [replace(j, limits=Limits()) for j in jobs[1:]]
    assert [run_task(j)["status"] for j in roomy] == ["passed", "passed"]


def _touch_mb(size_mb: int) -> int:
    """Fill ``size_mb`` of fresh memory (numpy maps large arrays anew) and return at once."""
    return int(np.ones(size_mb << 17).sum())


def test_a_child_past_its_memory_between_two_looks_is_still_stopped() -> None:
    limit = child_start_mb() + 60
    past = run_forked(_touch_mb, 200, memory_mb=limit)  # done well inside one look
    assert past.failure == "memory" and past.value is None
    assert past.peak_mb > limit
    within = run_forked(_touch_mb, 1, memory_mb=limit)
    assert within.failure is None and within.value == 1 << 17


def child_start_mb() -> float:
    """The peak resident memory (MB) of a child of this process that does nothing."""
    return run_forked(_touch_mb, 0).peak_mb


# ------------------------------------------------------------------------------------------
# jobs, keys and manifests


def test_keys_follow_content_and_options(tmp_path: Path) -> None:
    net = tmp_path / "hull.hcn"
    net.write_bytes(TINY[0].read_bytes())
    key = make_jobs([net], tmp_path)[0].key
    assert make_jobs([net], tmp_path)[0].key == key
    assert make_jobs([net], tmp_path, HullOptions(close=True))[0].key != key
    net.write_bytes(TINY[0].read_bytes() + b"# edited\n")
    assert make_jobs([net], tmp_path)[0].key != key


def test_an_edited_hull_is_converted_again(tmp_path: Path) -> None:
    inputs = tmp_path / "in"
    inputs.mkdir()
    for path in TINY[:2]:
        (inputs / path.name).write_bytes(path.read_bytes())
    out = tmp_path / "out"
    options = HullOptions(check=False, plots=False)
    first = run_batch(make_jobs([inputs], out, options), out, serial=True, progress=False)
    assert [r["status"] for r in first.rows] == ["converted", "converted"]
    assert first.exit_code == 0
    edited = inputs / TINY[1].name
    edited.write_text(edited.read_text() + "# edited\n")
    again = run_batch(make_jobs([inputs], out, options), out, serial=True, progress=False)
    assert [r["cached"] for r in again.rows] == [True, False]
    assert steady(again.rows)[1] == {**steady(first.rows)[1], "key": again.rows[1]["key"]}


def test_manifests_set_options_per_hull(tmp_path: Path) -> None:
    data = [
        {"input": str(TINY[0]), "close": True, "method": "split"},
        {"input": os.path.relpath(TINY[1], tmp_path)},
    ]
    manifest = tmp_path / "hulls.json"
    manifest.write_text(json.dumps({"hulls": data}))
    jobs = make_jobs([manifest], tmp_path / "out", HullOptions(gate="pdq"))
    assert [Path(j.path) for j in jobs] == TINY[:2]
    assert jobs[0].options == HullOptions(close=True, method="split", gate="pdq")
    assert jobs[1].options == HullOptions(gate="pdq")
    (tmp_path / "list.csv").write_text(f"input,close\n{TINY[0]},yes\n{TINY[0]},yes\n")
    assert len(make_jobs([tmp_path / "list.csv"], tmp_path)) == 1  # the same hull once
    # the layout's fit options too, as their types (CSV gives text)
    (tmp_path / "fit.csv").write_text(
        f"input,fit_tol_mm,max_poles,fit_limits\n{TINY[0]},0.25,900,no\n"
    )
    (job,) = make_jobs([tmp_path / "fit.csv"], tmp_path)
    assert job.options == HullOptions(fit_tol_mm=0.25, max_poles=900, fit_limits=False)
    assert isinstance(job.options.max_poles, int)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("input,colour\nx.hcn,red\n", "hulls.csv:2: unknown column 'colour'"),
        ("input,close\nx.hcn,maybe\n", "hulls.csv:2: close must be true or false, not 'maybe'"),
        (
            "input,timeout\nx.hcn,-1\n",
            "hulls.csv:2: timeout -1.0 is not a finite number above zero",
        ),
        ("input,method\nx.hcn,best\n", "method 'best' is not one of"),
        ("input,max_poles\nx.hcn,0\n", "hulls.csv:2: max_poles 0 is not a finite number above"),
        ("close\nyes\n", "hulls.csv:2: no 'input'"),
    ],
)
def test_bad_manifest_is_one_line_and_exit_2(tmp_path: Path, text: str, message: str) -> None:
    manifest = tmp_path / "hulls.csv"
    manifest.write_text(text)
    with pytest.raises(BatchError, match="^.*" + message.replace("(", r"\(")):
        make_jobs([manifest], tmp_path / "out")
    result = run_hullcad("batch", manifest, "-o", tmp_path / "out", timeout=BATCH_S)
    assert result.returncode == 2
    assert len(result.stderr.strip().splitlines()) == 1 and message in result.stderr
    assert not (tmp_path / "out").exists()


def test_exit_code_ranks_unreadable_over_failed() -> None:
    rows = [new_row(status=s) for s in ("passed", "failed", "timeout")]
    assert exit_code(rows) == 4
    assert exit_code([*rows, new_row(status="unreadable")]) == 2
    assert exit_code(rows[:1]) == 0
