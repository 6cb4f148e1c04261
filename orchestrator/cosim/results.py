"""Result files of any run: results.csv streamed as the run goes (a failed run keeps a valid CSV
up to its last point), JSON-safe values, atomic writes, and the summary of a general system."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np

from .system import Results


def units_of(res: Results) -> dict:
    return {"time": "s", **{k: res.units.get(k, "") for k in res.columns}}


def json_safe(x):
    """JSON has no NaN: report a value the run did not reach as null."""
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: json_safe(v) for k, v in x.items()}
    if isinstance(x, list):
        return [json_safe(v) for v in x]
    return x


def atomic_write(path: Path, text: str) -> None:
    tmp = path.with_suffix(path.suffix + ".part")
    tmp.write_text(text)
    os.replace(tmp, path)


class CsvSink:
    """Streams results.csv as the run goes: a valid CSV up to the last completed communication
    point, whatever stops the run. Flushed every `flush_every` rows and at close."""

    def __init__(self, out_dir: Path, flush_every: int = 100):
        self.out_dir = Path(out_dir)
        self.out_dir.mkdir(parents=True, exist_ok=True)
        for stale in ("results.csv", "summary.json"):  # never leave a previous run's files looking current
            (self.out_dir / stale).unlink(missing_ok=True)
        self.f = open(self.out_dir / "results.csv", "w", buffering=1 << 16)
        self.n = 0
        self.flush_every = flush_every

    def header(self, names) -> None:
        self.f.write(",".join(["time", *names]) + "\n")
        self.f.flush()

    def row(self, t: float, values) -> None:
        line = ",".join(f"{v:.10g}" for v in (t, *values)) + "\n"
        self.n += 1
        self.f.write(line)
        if self.n % self.flush_every == 0:
            self.f.flush()

    def close(self) -> None:
        if not self.f.closed:
            self.f.flush()
            self.f.close()


def write_csv(res: Results, out_dir: Path) -> None:
    """results.csv of a run held in memory: time, then one column per recorded signal."""
    keys = list(res.columns)
    data = np.column_stack([res.time] + [res.columns[k] for k in keys])
    tmp = Path(out_dir) / "results.csv.part"
    np.savetxt(tmp, data, delimiter=",", header=",".join(["time"] + keys), comments="", fmt="%.10g")
    os.replace(tmp, Path(out_dir) / "results.csv")


def write_system_summary(res: Results, out_dir: Path, complete: bool = True, error: str | None = None) -> dict:
    """summary.json of a general (SSP) system: the run's set-up and each recorded signal's final value."""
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
        "events": res.events,
        "fmu_sha256": res.checksums,
        "fmu_log": res.fmu_log,
        "final_values": {k: float(v[-1]) for k, v in res.columns.items()} if n else {},
        "units": units_of(res),
    })
    atomic_write(out_dir / "summary.json", json.dumps(summary, indent=2) + "\n")
    return summary
