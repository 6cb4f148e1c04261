"""Result files beside results.csv, and reading a results folder back.

results.mat   MATLAB v5 (scipy.io.savemat): `time`, one variable per signal named as MATLAB allows
              (vehicle.altitude -> vehicle_altitude), `units` (a struct of the same fields) and
              `signals` (a struct: field -> the signal's own name).
results.parquet  one column per signal (and `time`), each field's unit in its metadata
              (b"unit").

load_results(DIR) reads a folder written by `aresi run` (parquet if there, else the CSV) with the
units of its summary, as a Results.
"""

from __future__ import annotations

import json
import os
import re
from collections.abc import Set as AbstractSet
from pathlib import Path

import numpy as np

from .errors import InvalidInput, MissingFile, did_you_mean
from .fmi_types import FLOAT_EXACT, TEXT_KINDS
from .system import Results

FORMATS = ("csv", "mat", "parquet")


def parse_formats(text: str) -> list[str]:
    """'csv,mat' -> ['csv', 'mat']; InvalidInput naming an unknown format."""
    out = []
    for f in (s.strip().lower() for s in text.split(",")):
        if f not in FORMATS:
            raise InvalidInput(f"--format {text}: unknown format {f!r}{did_you_mean(f, FORMATS)}; use any of "
                               f"{', '.join(FORMATS)}, comma-separated")
        if f not in out:
            out.append(f)
    return out


def matlab_name(signal: str, taken: set) -> str:
    """A MATLAB identifier for a signal name: letters, digits and _, starting with a letter, at most 63."""
    name = re.sub(r"\W", "_", signal)
    if not name or not name[0].isalpha():
        name = "s_" + name
    name = name[:63]
    base, k = name, 2
    while name in taken:
        suffix = f"_{k}"
        name = base[:63 - len(suffix)] + suffix
        k += 1
    taken.add(name)
    return name


def _ints(col) -> np.ndarray:
    """A column of Python ints (64-bit integers beyond 2^53) as the numpy integers that hold them all."""
    return np.asarray(col, dtype=np.uint64 if min(col) >= 0 else np.int64)


def write_mat(res: Results, path: Path) -> Path:
    from scipy.io import savemat
    taken = {"time", "units", "signals"}
    data: dict[str, object] = {"time": np.asarray(res.time, dtype=float).reshape(-1, 1)}
    units, signals = {"time": "s"}, {"time": "time"}
    for key, col in res.columns.items():
        name = matlab_name(key, taken)
        # a String signal is a column cell array of char arrays, as MATLAB keeps text per sample
        data[name] = (np.asarray(col, dtype=object) if res.types.get(key) in TEXT_KINDS
                      else _ints(col) if col.dtype == object else np.asarray(col, dtype=float)).reshape(-1, 1)
        units[name] = res.units.get(key, "") or ""
        signals[name] = key
    data["units"], data["signals"] = units, signals
    tmp = Path(path).with_name(Path(path).name + ".part")
    savemat(tmp, data, format="5", long_field_names=True, do_compression=True, oned_as="column")
    os.replace(tmp, path)
    return Path(path)


def write_parquet(res: Results, path: Path) -> Path:
    import pyarrow as pa
    import pyarrow.parquet as pq
    fields = [pa.field("time", pa.float64(), metadata={b"unit": b"s"})]
    arrays = [pa.array(np.asarray(res.time, dtype=float))]
    for key, col in res.columns.items():
        meta = {b"unit": (res.units.get(key, "") or "").encode()}
        if key in res.types:
            meta[b"fmi_type"] = res.types[key].encode()
        text = res.types.get(key) in TEXT_KINDS
        if not text and col.dtype == object:  # 64-bit integers beyond 2^53, as the integers they are
            ints = _ints(col)
            fields.append(pa.field(key, pa.from_numpy_dtype(ints.dtype), metadata=meta))
            arrays.append(pa.array(ints))
            continue
        fields.append(pa.field(key, pa.string() if text else pa.float64(), metadata=meta))
        arrays.append(pa.array([str(v) for v in col], type=pa.string()) if text else pa.array(np.asarray(col, dtype=float)))
    table = pa.Table.from_arrays(arrays, schema=pa.schema(fields))
    tmp = Path(path).with_name(Path(path).name + ".part")
    pq.write_table(table, tmp)
    os.replace(tmp, path)
    return Path(path)


def write_formats(res: Results, folder: Path, formats) -> list[Path]:
    """The files of `formats` other than csv (which a run streams as it goes)."""
    out = []
    if "mat" in formats:
        out.append(write_mat(res, Path(folder) / "results.mat"))
    if "parquet" in formats:
        out.append(write_parquet(res, Path(folder) / "results.parquet"))
    return out


def check_summary(summary, path) -> None:
    """InvalidInput unless `summary` has the shape of a run's summary.json where readers rely on it."""
    if not isinstance(summary, dict):
        raise InvalidInput(f"{path}: not a JSON object (damaged, or not a run's summary)")
    for key, kind in (("units", dict), ("types", dict), ("events", list), ("fmu_log", list), ("fmu_sha256", dict),
                      ("final_values", dict), ("variant", dict), ("warnings", list), ("components", dict),
                      ("held_inputs", dict)):
        if summary.get(key) is not None and not isinstance(summary[key], kind):
            raise InvalidInput(f"{path}: {key} is not a JSON {'object' if kind is dict else 'array'}")


def load_results(folder) -> Results:
    """A results folder written by `aresi run` (or `run --ssp`), read back: the signals, their units,
    the step, the scenario (or system) and the FMU log of its summary."""
    folder = Path(folder)
    if not folder.is_dir():
        raise MissingFile(f"{folder}: no such results folder")
    summary = {}
    if (folder / "summary.json").is_file():
        try:
            summary = json.loads((folder / "summary.json").read_text())
        except ValueError as exc:
            raise InvalidInput(f"{folder / 'summary.json'}: not valid JSON ({exc})") from None
    check_summary(summary, folder / "summary.json")
    units = summary.get("units", {})
    types = {k: t for k, t in (summary.get("types") or {}).items() if t in ("Integer", "Enumeration", "Boolean", *TEXT_KINDS)}
    if (folder / "results.parquet").is_file():
        time, columns, file_units, file_types = _read_parquet(folder / "results.parquet")
        units, types = {**file_units, **units}, {**file_types, **types}
    elif (folder / "results.csv").is_file():
        time, columns = _read_csv(folder / "results.csv", {k for k, t in types.items() if t in TEXT_KINDS},
                                  {k for k, t in types.items() if t in ("Integer", "Enumeration")})
    else:
        raise MissingFile(f"{folder}: holds no results.csv or results.parquet")
    res = Results(summary.get("scenario") or summary.get("system") or folder.name, time, columns,
                  summary.get("wall_time_s") or 0.0, summary.get("step_size_s") or
                  (float(time[1] - time[0]) if len(time) > 1 else 0.0), summary.get("backend", ""))
    res.units = {k: units.get(k, "") for k in columns}
    res.types = {k: types[k] for k in columns if k in types}
    res.events = summary.get("events", [])
    res.checksums = summary.get("fmu_sha256", {})
    res.fmu_log = summary.get("fmu_log", [])
    return res


def _read_csv(path: Path, text: AbstractSet[str] = frozenset(), integers: AbstractSet[str] = frozenset()):
    """time and {column: values}; the columns in `text` (String and Binary signals, as the summary
    says) as text, those in `integers` as Python ints where a value passes what a float holds."""
    import csv
    with open(path, newline="") as f:
        reader = csv.reader(f)
        try:
            head = next(reader)
        except StopIteration:
            raise InvalidInput(f"{path}: empty") from None
        rows = [r for r in reader if r]
    if not head or head[0] != "time":
        raise InvalidInput(f"{path}: the first column is not time")
    _no_twice(path, head)
    if not rows:
        raise InvalidInput(f"{path}: holds a header and no rows (the run recorded no point)")
    if text & set(head):
        if any(len(r) != len(head) for r in rows):
            raise InvalidInput(f"{path}: not a table with {len(head)} columns")
        cols = {}
        for i, k in enumerate(head):
            values = [r[i] for r in rows]
            if k in text:
                cols[k] = np.array(values, dtype=object)
                continue
            try:
                cols[k] = np.array(values, dtype=float)
            except ValueError:
                raise InvalidInput(f"{path}: column {k!r} is not a column of numbers") from None
        return cols.pop("time"), _whole(path, cols, rows, head, integers)
    try:
        data = np.array(rows, dtype=float).reshape(len(rows), len(head))
    except ValueError:
        raise InvalidInput(f"{path}: not a table of numbers with {len(head)} columns") from None
    return data[:, 0], _whole(path, {k: data[:, i] for i, k in enumerate(head) if i}, rows, head, integers)


def _whole(path: Path, cols: dict, rows: list, head: list, integers: AbstractSet[str]) -> dict:
    """The integer columns with a value beyond 2^53 read again from their text, as the ints written."""
    for i, k in enumerate(head):
        if k in integers and k in cols and np.any(np.abs(cols[k]) > FLOAT_EXACT):
            try:
                cols[k] = np.array([int(r[i]) for r in rows], dtype=object)
            except ValueError:
                raise InvalidInput(f"{path}: column {k!r} is not a column of integers") from None
    return cols


def _no_twice(path, names) -> None:
    seen = set()
    for n in names:
        if n in seen:
            raise InvalidInput(f"{path}: two columns are named {n!r}; one would hide the other")
        seen.add(n)


def _read_parquet(path: Path):
    import pyarrow.parquet as pq
    try:
        table = pq.read_table(path)
        units = {f.name: (f.metadata or {}).get(b"unit", b"").decode("utf-8", "replace") for f in table.schema}
        types = {f.name: (f.metadata or {})[b"fmi_type"].decode("utf-8", "replace") for f in table.schema
                 if b"fmi_type" in (f.metadata or {})}
        _no_twice(path, table.column_names)
        import pyarrow as pa
        cols = {n: np.array(table.column(n).to_pylist(), dtype=object) if pa.types.is_string(table.schema.field(n).type)
                or pa.types.is_integer(table.schema.field(n).type) else np.asarray(table.column(n).to_numpy(), dtype=float)
                for n in table.column_names}
    except InvalidInput:
        raise
    except Exception as exc:  # noqa: BLE001 -- pyarrow's errors for a damaged file are many kinds
        first = (str(exc).strip().splitlines() or [type(exc).__name__])[0][:160]
        raise InvalidInput(f"{path}: not a readable Parquet table of numbers ({first})") from None
    if "time" not in cols:
        raise InvalidInput(f"{path}: has no time column")
    if not len(cols["time"]):
        raise InvalidInput(f"{path}: holds no rows (the run recorded no point)")
    return cols.pop("time"), cols, units, types


__all__ = ["FORMATS", "load_results", "parse_formats", "write_formats", "write_mat", "write_parquet"]
