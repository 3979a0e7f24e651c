"""What the tests share: each fixture hull's patches made once per test run, whatever
module or xdist worker asks for them, and each conversion assembled once per test process
(conversions are deterministic, and tests do not change their results)."""

from __future__ import annotations

import copyreg
import fcntl
import hashlib
import inspect
import os
import pickle
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, fields
from functools import cache
from pathlib import Path
from typing import Any

import pytest
from OCP.Geom import Geom_BSplineCurve, Geom_BSplineSurface
from threadpoolctl import threadpool_limits

import hullcad.threads  # noqa: F401  (numpy's and scipy's BLAS loaded, to be limited)
from hullcad.convert import (
    Conversion,
    Surfaced,
    assembled,
    convert,
    surfaced,
)
from hullcad.network import read_network
from hullcad.options import LayoutOptions
from hullcad.surface.bspline import from_net, to_net
from hullcad.surface.curves import from_numpy, to_numpy

ROOT = Path(__file__).resolve().parents[1]
FIXTURES = ROOT / "fixtures"


#: convert's keyword defaults and its layout options': an option given at its default is
#: the same conversion
_DEFAULTS = {
    **{
        name: p.default
        for name, p in inspect.signature(convert).parameters.items()
        if p.default is not inspect.Parameter.empty
    },
    **{f.name: f.default for f in fields(LayoutOptions)},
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


# a layout's patches cross between test processes as pickles: OCCT's B-spline curves and
# surfaces as their numpy arrays (exact: the same poles, knots and degrees)
copyreg.pickle(Geom_BSplineCurve, lambda c: (from_numpy, to_numpy(c)))
copyreg.pickle(Geom_BSplineSurface, lambda s: (from_net, (to_net(s),)))


@cache
def _surfaced(name: str, layout: tuple[tuple[str, Any], ...]) -> Surfaced:
    """The hull's patches: made once per test run, whichever xdist worker asks first (the
    others wait for it and read them back), then kept by each process."""
    key = hashlib.sha256(repr((name, layout)).encode()).hexdigest()[:16]
    path = _shared_folder() / "surfaced" / f"{name}-{key}.pickle"
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path.with_suffix(".lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # released when the file is closed
        if path.exists():
            return pickle.loads(path.read_bytes())
        done = surfaced(read_network(FIXTURES / f"{name}.hcn"), **dict(layout))
        part = path.with_suffix(".part")
        part.write_bytes(pickle.dumps(done))
        part.rename(path)
        return done


#: the folder every process of one test run shares (set when pytest configures it)
_SHARED: list[Path] = []


def _shared_folder() -> Path:
    if not _SHARED:  # imported outside pytest (a script): a folder of this process's own
        _SHARED.append(Path(tempfile.mkdtemp(prefix="hullcad-tests-")))
    return _SHARED[0]


#: BLAS variables a test run sets to one thread unless they are given
_BLAS_THREADS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS")


@pytest.hookimpl(trylast=True)  # after the tmp_path plugin has made its factory
def pytest_configure(config: pytest.Config) -> None:
    """Note the run's temporary folder (pytest keeps the last few runs' and removes older
    ones); each xdist worker has its own below the run's, which all of them share. The
    workers take every core, so each, and the hullcad children it starts, uses one BLAS
    thread unless the variables say otherwise (more would only contend for the cores;
    the test of thread counts sets them in its own children)."""
    base = config._tmp_path_factory.getbasetemp()  # type: ignore[attr-defined]
    _SHARED[:] = [base.parent if hasattr(config, "workerinput") else base]
    if not any(name in os.environ for name in _BLAS_THREADS):
        os.environ.update(dict.fromkeys(_BLAS_THREADS, "1"))
        threadpool_limits(limits=1, user_api="blas")  # the libraries already loaded


@cache
def _assembled(
    name: str, layout: tuple[tuple[str, Any], ...], assembly: tuple[tuple[str, Any], ...]
) -> Conversion:
    return assembled(_surfaced(name, layout), **dict(assembly))


def run_hullcad(
    *args: str | Path, timeout: float = 600, cwd: Path = ROOT, **kwargs: Any
) -> subprocess.CompletedProcess[str]:
    """``python -m hullcad ARGS`` in a child (from the repository root unless ``cwd``
    says), output captured."""
    return subprocess.run(
        [sys.executable, "-m", "hullcad", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=timeout,
        **kwargs,
    )


#: the test of the cadquery side (its own venv: scripts/test_cadquery_extra.sh)
CADQUERY_TEST = "test_cadquery_extra.py"


@dataclass(frozen=True)
class CadquerySide:
    """The cadquery side's script, run once per session in the background: its output goes
    to ``folder/log`` and its exit code to ``folder/rc`` when it ends."""

    folder: Path

    def wait(self, timeout: float) -> tuple[int, str]:
        """The script's exit code and output, once it has ended."""
        deadline = time.monotonic() + timeout
        while not (self.folder / "rc").exists():
            if time.monotonic() > deadline:
                raise TimeoutError(f"the cadquery side did not end within {timeout:g} s")
            time.sleep(1.0)
        log = (self.folder / "log").read_text(errors="replace")
        return int((self.folder / "rc").read_text()), log


CADQUERY_SIDE = pytest.StashKey[CadquerySide]()


def pytest_collection_finish(session: pytest.Session) -> None:
    """Start the cadquery side's script when its test is to run: its install (downloads,
    mostly) then runs beside the other tests. Of several xdist workers, the first to get
    here starts it (one folder per run), and any of them can wait for it."""
    if not any(item.path.name == CADQUERY_TEST for item in session.items):
        return
    folder = _shared_folder() / "cadquery-side"
    session.config.stash[CADQUERY_SIDE] = CadquerySide(folder)
    try:
        folder.mkdir()
    except FileExistsError:
        return  # another worker started it
    env = dict(os.environ, CQ_VENV=str(folder / "cqvenv"), HULLCAD_VENV=sys.prefix)
    script = ROOT / "scripts" / "test_cadquery_extra.sh"
    subprocess.Popen(
        ["bash", "-c", f'bash "{script}" > log 2>&1; echo $? > rc.part && mv rc.part rc'],
        cwd=folder,
        env=env,
        stdin=subprocess.DEVNULL,
        start_new_session=True,
    )
