"""The hulls of a batch: inputs (files, folders, manifests) expanded into jobs.

A :class:`Job` is plain data (paths, options, limits), so it crosses to Dask workers as
it is. Its ``key`` hashes the input's bytes with the options that shape the outputs: a hull
whose outputs were made under the same key is not converted again.
"""

from __future__ import annotations

import csv
import hashlib
import json
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path
from typing import Any

from hullcad import __version__
from hullcad.errors import HullcadError
from hullcad.formats import NETWORK_SUFFIXES
from hullcad.options import POSITIVE, RULES, LayoutOptions, OptionError, check_all

#: seconds a hull's task may run before it is stopped and reported as a timeout
DEFAULT_TIMEOUT_S = 1800.0
#: memory (MB of address space) a hull's task may add to its worker's before it is stopped
DEFAULT_MEMORY_MB = 8192.0


class BatchError(HullcadError):
    """A batch that cannot start: a bad manifest or option, located by file and line."""


@dataclass(frozen=True)
class HullOptions(LayoutOptions):
    """What is done to one hull: its layout options and the rest; every field shapes its
    outputs (and so its key)."""

    mirror: bool = False
    close: bool = False
    check: bool = True
    gate: str = "strict"
    find_intersections: bool = False
    plots: bool = True


@dataclass(frozen=True)
class Limits:
    """What one hull's task may use; a task past them is stopped and reported."""

    timeout_s: float | None = DEFAULT_TIMEOUT_S
    memory_mb: float | None = DEFAULT_MEMORY_MB


@dataclass(frozen=True)
class Job:
    """One hull: its input as given and as an absolute path, its folder under OUTDIR/hulls,
    the options and limits, and the key of its input content and options."""

    input: str
    path: str
    name: str
    folder: str
    options: HullOptions = field(default_factory=HullOptions)
    limits: Limits = field(default_factory=Limits)
    key: str = ""


#: manifest columns besides ``input``: the options, then the limits
OPTION_FIELDS = {f.name: f for f in fields(HullOptions)}
LIMIT_FIELDS = {"timeout": "timeout_s", "memory_mb": "memory_mb"}


def content_key(path: str | os.PathLike[str], options: HullOptions) -> str:
    """SHA-256 of the input's bytes, the options and hullcad's version (a missing file
    hashes as empty: it is unreadable however often it is tried)."""
    digest = hashlib.sha256()
    try:
        digest.update(Path(path).read_bytes())
    except OSError:
        digest.update(b"\0missing")
    digest.update(json.dumps(asdict(options), sort_keys=True).encode())
    digest.update(__version__.encode())
    return digest.hexdigest()


@dataclass(frozen=True)
class Entry:
    """An input before it is a job: its path as given, absolute, and per-hull overrides."""

    input: str
    path: Path
    options: Mapping[str, Any] = field(default_factory=dict)
    limits: Mapping[str, Any] = field(default_factory=dict)


def is_manifest(path: Path) -> bool:
    """A CSV file, or a JSON file holding a list of hulls (or ``{"hulls": [...]}``)."""
    suffix = path.suffix.lower()
    if suffix == ".csv":
        return True
    if suffix != ".json" or not path.is_file():
        return False
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        return False  # left to the network reader, which names what is wrong
    return isinstance(data, list) or (isinstance(data, dict) and "hulls" in data)


def entries(inputs: Sequence[str | os.PathLike[str]]) -> list[Entry]:
    """Every hull the inputs name, in order: files as they are, a folder's network files
    (sorted, not recursive), a manifest's rows."""
    out: list[Entry] = []
    for given in inputs:
        path = Path(given)
        if path.is_dir():
            found = sorted(p for p in path.iterdir() if p.suffix.lower() in NETWORK_SUFFIXES)
            out += [Entry(str(p), p.resolve()) for p in found if p.is_file()]
        elif is_manifest(path):
            out += manifest_entries(path)
        else:
            out.append(Entry(str(given), path.resolve()))
    return out


def manifest_entries(path: Path) -> list[Entry]:
    """The rows of a CSV or JSON manifest: ``input`` (relative to the manifest) and options."""
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise BatchError(f"{path}: cannot read the manifest: {exc}") from None
    if path.suffix.lower() == ".csv":
        reader = csv.DictReader(text.splitlines())
        rows = [(reader.line_num, {k: v for k, v in r.items() if v != ""}) for r in reader]
    else:
        data = json.loads(text)
        items = data["hulls"] if isinstance(data, dict) else data
        if not isinstance(items, list):
            raise BatchError(f"{path}: 'hulls' must be a list of hulls")
        rows = []
        for k, item in enumerate(items, 1):
            if not isinstance(item, dict):
                raise BatchError(f"{path}: hull {k}: not an object with 'input'")
            rows.append((k, item))
    return [_entry(path, where, row) for where, row in rows]


def _entry(manifest: Path, where: int, row: Mapping[str, Any]) -> Entry:
    """One manifest row as an entry; unknown columns and bad values name the row."""
    csv_file = manifest.suffix.lower() == ".csv"
    place = f"{manifest}:{where}" if csv_file else f"{manifest}: hull {where}"
    if None in row:
        raise BatchError(f"{place}: more cells than the header has columns")
    if "input" not in row:
        raise BatchError(f"{place}: no 'input'")
    unknown = sorted(set(row) - {"input", *OPTION_FIELDS, *LIMIT_FIELDS})
    if unknown:
        raise BatchError(f"{place}: unknown column {unknown[0]!r}")
    options = {k: _value(place, k, v) for k, v in row.items() if k in OPTION_FIELDS}
    try:
        check_all(**options)
    except OptionError as exc:
        raise BatchError(f"{place}: {exc}") from None
    limits = {LIMIT_FIELDS[k]: _number(place, k, v) for k, v in row.items() if k in LIMIT_FIELDS}
    given = Path(str(row["input"]))
    path = given if given.is_absolute() else manifest.parent / given
    return Entry(str(path), path.resolve(), options, limits)


def validate(options: HullOptions, place: str = "", **changes: Any) -> HullOptions:
    """``options`` with ``changes`` (a manifest row's), or a :class:`BatchError` naming the
    first value its rule refuses (options are checked when made)."""
    try:
        return replace(options, **changes)
    except OptionError as exc:
        raise BatchError(f"{place}: {exc}" if place else str(exc)) from None


def _value(place: str, name: str, value: Any) -> Any:
    """A manifest value as the option's type (CSV gives text)."""
    kind = OPTION_FIELDS[name].type
    if kind == "bool":
        if isinstance(value, bool):
            return value
        text = str(value).strip().lower()
        if text not in ("true", "false", "1", "0", "yes", "no"):
            raise BatchError(f"{place}: {name} must be true or false, not {value!r}")
        return text in ("true", "1", "yes")
    if kind == "float":
        return _number(place, name, value)
    if kind in ("int", "int | None"):
        try:
            return int(value)
        except (TypeError, ValueError):
            raise BatchError(f"{place}: {name} must be an integer, not {value!r}") from None
    return str(value)


def _number(place: str, name: str, value: Any) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise BatchError(f"{place}: {name} must be a number, not {value!r}") from None
    problem = RULES.get(name, POSITIVE).problem(number)
    if problem is not None:
        raise BatchError(f"{place}: {name} {problem}")
    return number


def folder_names(paths: Iterable[Path]) -> list[str]:
    """A folder name per input: its stem, with a short hash of its path where stems repeat."""
    paths = list(paths)
    stems = [p.stem for p in paths]
    return [
        s if stems.count(s) == 1 else f"{s}-{hashlib.sha1(str(p).encode()).hexdigest()[:8]}"
        for s, p in zip(stems, paths, strict=True)
    ]


def make_jobs(
    inputs: Sequence[str | os.PathLike[str]],
    outdir: str | os.PathLike[str],
    options: HullOptions = HullOptions(),
    limits: Limits = Limits(),
) -> list[Job]:
    """The jobs of a batch: command-line ``options`` and ``limits``, overridden per hull by
    a manifest's columns; the same input listed twice is one job."""
    validate(options)
    seen: dict[Path, Entry] = {}
    for entry in entries(inputs):
        seen.setdefault(entry.path, entry)
    found = list(seen.values())
    hulls = Path(outdir).resolve() / "hulls"
    jobs = []
    for entry, name in zip(found, folder_names(e.path for e in found), strict=True):
        opts = validate(options, entry.input, **entry.options)
        job = Job(
            input=entry.input,
            path=str(entry.path),
            name=name,
            folder=str(hulls / name),
            options=opts,
            limits=replace(limits, **entry.limits),
            key=content_key(entry.path, opts),
        )
        jobs.append(job)
    return jobs
