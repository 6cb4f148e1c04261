"""Result files of any run: results.csv streamed as the run goes (a failed run keeps a valid CSV
up to its last point), JSON-safe values, atomic writes, and the summary of a general system."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np

from .errors import UserError
from .fmi_types import TEXT_KINDS
from .system import Results


def units_of(res: Results) -> dict:
    return {"time": "s", **{k: res.units.get(k, "") for k in res.columns}}


def json_safe(x):
    """JSON has no NaN: report a value the run did not reach as null. Nor bytes: a Binary value is
    given as its hexadecimal text, as the records hold it."""
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, (bytes, bytearray)):
        return bytes(x).hex()
    if isinstance(x, dict):
        return {k: json_safe(v) for k, v in x.items()}
    if isinstance(x, list):
        return [json_safe(v) for v in x]
    return x


def atomic_write(path: Path, text: str) -> None:
    tmp = path.with_suffix(path.suffix + ".part")
    tmp.write_text(text)
    os.replace(tmp, path)


class OutputWriteFailed(UserError):
    """A result file that could not be written (a full disk, a file-size limit, an I/O error)."""


class CsvSink:
    """Streams a CSV of the run as it goes: a valid CSV up to the last completed communication
    point, whatever stops the run. Rows are written in blocks of `flush_every`; a block that cannot
    be written whole (a full disk) is cut off at the last whole row and the run ends with
    OutputWriteFailed, so the file always ends on a whole row."""

    def __init__(self, path: Path, flush_every: int = 100):
        self.path = Path(path)
        self.fd: int | None = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        self.n = 0  # rows taken (the recorder compares it with its own count)
        self.good = 0  # bytes of the file that end on a whole row
        self.failed: str | None = None
        self._rows: list[str] = []
        self._last_t: float | None = None  # the time of the last row taken
        self.t_written: float | None = None  # the time of the last row the file holds whole
        self.flush_every = flush_every
        self._text: set = set()

    def header(self, names, text=(), exact=()) -> None:
        """text: the positions (in names) of String signals, written quoted as RFC 4180 quotes; exact:
        those of integers written in all their digits (FMI 3.0's 64-bit ones)."""
        self._text = set(text)
        self._exact = set(exact)
        self._write(csv_header(names))

    def row(self, t: float, values) -> None:
        # numbers need no quoting: only the header and text go through the quoting
        if self._text or self._exact:
            cells = [f"{t:.10g}", *(csv_text(v) if k in self._text else str(int(v)) if k in self._exact else f"{v:.10g}"
                                    for k, v in enumerate(values))]
            self._rows.append(",".join(cells) + "\n")
        else:
            self._rows.append(",".join(f"{v:.10g}" for v in (t, *values)) + "\n")
        self._last_t = t
        self.n += 1
        if len(self._rows) >= self.flush_every:
            self.flush()

    def flush(self) -> None:
        if self._rows:
            rows, self._rows = self._rows, []
            self._write("".join(rows))
            if self.failed is None:
                self.t_written = self._last_t

    def _write(self, text: str) -> None:
        if self.failed is not None or self.fd is None:
            return
        data = memoryview(text.encode())
        nbytes = len(data)
        try:
            while data:
                k = os.write(self.fd, data)
                data = data[k:]
        except OSError as exc:
            os.ftruncate(self.fd, self.good)
            os.lseek(self.fd, self.good, os.SEEK_SET)
            self.failed = f"{self.path.name}: cannot write ({exc.strerror or exc}); it ends at its last whole row"
            raise OutputWriteFailed(self.failed) from None
        self.good += nbytes

    def close(self) -> None:
        if self.fd is not None:
            try:
                self.flush()
            finally:
                os.close(self.fd)
                self.fd = None


def csv_header(names) -> str:
    """The CSV's first line: "time" and the signal names, quoted as RFC 4180 asks where a name holds a
    comma, a quote or a line break (a Modelica array element such as T[1,2] in a foreign system)."""
    import csv
    import io
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerow(["time", *names])
    return buf.getvalue()


def csv_text(value) -> str:
    """A String signal's value as one CSV cell: always quoted (so that text that looks like a number
    stays text to a reader that keeps quotes), a quote doubled."""
    return '"' + str(value).replace('"', '""') + '"'


def write_csv(res: Results, out_dir: Path) -> None:
    """results.csv of a run held in memory: time, then one column per recorded signal."""
    keys = list(res.columns)
    text = [k for k, n in enumerate(keys) if res.types.get(n) in TEXT_KINDS]
    exact = [k for k, n in enumerate(keys) if k not in text and res.columns[n].dtype == object]
    if text or exact:  # rows through the streaming writer, which quotes text and writes ints whole
        sink = CsvSink(Path(out_dir) / "results.csv.part")
        sink.header(keys, text=text, exact=exact)
        for i, t in enumerate(res.time):
            sink.row(float(t), [res.columns[k][i] for k in keys])
        sink.close()
        os.replace(Path(out_dir) / "results.csv.part", Path(out_dir) / "results.csv")
        return
    data = np.column_stack([res.time] + [res.columns[k] for k in keys])
    tmp = Path(out_dir) / "results.csv.part"
    np.savetxt(tmp, data, delimiter=",", header=csv_header(keys).rstrip("\n"), comments="", fmt="%.10g")
    os.replace(tmp, Path(out_dir) / "results.csv")


def files_of(folder: Path) -> dict:
    """{file name: {"bytes", "sha256"}} of the files in a folder: what a summary says its run wrote."""
    from .archive import sha256_of
    return {p.name: {"bytes": p.stat().st_size, "sha256": sha256_of(p)}
            for p in sorted(Path(folder).iterdir())
            if p.is_file() and p.name != "summary.json" and not p.name.startswith(".") and p.suffix != ".part"}


def final_value(res: Results, key: str):
    """A signal's last value as its type reads: text for a String (hexadecimal for a Binary), an int for an Integer or an
    Enumeration (a float beyond 2^53), true or false for a Boolean, a float otherwise."""
    v = res.columns[key][-1]
    t = res.types.get(key)
    if t in TEXT_KINDS:
        return str(v)
    if t in ("Integer", "Enumeration"):
        # a 64-bit integer beyond 2^53 is kept as the int it is; a float column holds the rest exactly
        # (read back from an older file, a float beyond 2^53 is what is known, not an exact integer)
        return v if isinstance(v, int) else int(v) if abs(v) <= 2 ** 53 else float(v)
    if t == "Boolean":
        return bool(v)
    return float(v)


def write_system_summary(res: Results, out_dir: Path, complete: bool = True, error: str | None = None,
                         extra: dict | None = None) -> dict:
    """summary.json of a general (SSP) system: the run's set-up and each recorded signal's final value.
    extra: more fields (the run id and the files the run wrote)."""
    out_dir = Path(out_dir)
    n = len(res.time)
    summary = json_safe({
        "system": res.scenario,
        "complete": complete,
        "error": error,
        "backend": res.backend,
        "step_size_s": res.step,
        "stop_time_s": float(res.time[-1]) if n else None,
        "wall_time_s": res.wall_time_s,
        "components": getattr(res, "components", {}),
        "held_inputs": getattr(res, "held", {}),
        "events": res.events,
        "warnings": getattr(res, "warnings", []),
        "fmu_sha256": res.checksums,
        "fmu_log": res.fmu_log,
        "final_values": {k: final_value(res, k) for k in res.columns} if n else {},
        "units": units_of(res),
        "types": dict(res.types),
        "terminated_by": getattr(res, "terminated_by", None),
        **(extra or {}),
    })
    atomic_write(out_dir / "summary.json", json.dumps(summary, indent=2) + "\n")
    return summary
