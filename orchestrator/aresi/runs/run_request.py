"""One request for one run of a scenario: every choice `run()` takes, in one frozen record.

The run cache's key is derived from the fields, so a new field is in the key unless its declaration
says why not: either it changes nothing a cached run holds (NOT_IN_KEY), or a run that sets it is
never read from the cache (CACHED_ONLY_UNSET). tests/aresi/test_run_request.py holds every field to
one of the three.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

from ...cosim.errors import known_options

# why a field is not in the run cache's key
NOT_IN_KEY = "not_in_key"
# a run with this field set (not its default) is flown every time, never read back
CACHED_ONLY_UNSET = "cached_only_unset"


def _not_in_key(default, why: str):
    return field(default=default, metadata={NOT_IN_KEY: why})


def _only_unset(default, why: str):
    return field(default=default, metadata={CACHED_ONLY_UNSET: why})


@dataclass(frozen=True)
class RunRequest:
    """A run of `scenario` (a shipped name, a TOML path or a Scenario), as `run()` flies it; each
    field's meaning is in run()'s documentation."""

    scenario: Any = "nominal"
    overrides: dict | None = None  # {"instance.variable": value}, as --param gives them
    stop_time: float | None = None
    step: float | None = None
    algorithm: Any = "jacobi"  # a name of cosim.algorithms, or an Algorithm
    backend: str = "fmu"
    fmu_dir: Path | None = _not_in_key(None, "where built FMUs are: a cached run is an in-process one")
    swaps: dict | None = _only_unset(None, "a swapped FMU runs its own binary, which no code digest covers")
    data: Any = _only_unset(None, "reference data of the caller's, which the key does not hold")
    record: dict | None = None
    sink: Any = _only_unset(None, "streams every point to the caller as it is flown")
    progress: Any = _only_unset(None, "reports to the caller as it flies")
    rates: dict | None = None
    keep: bool = _only_unset(True, "keeps only the last point: a result not worth keeping")
    step_timeout: float | None = _only_unset(None, "a wall-clock guard of a flight, which a read-back has no use for")
    build_missing: bool = _not_in_key(True, "builds FMUs, which an in-process run does not use")
    overrides_from: str = "overrides"
    record_patterns: list | None = None
    output_interval: float | None = None
    reuse: bool = _not_in_key(True, "whether the cache is read at all")
    stop_on_loss_of_control: bool = False
    events: list | None = None
    fmi: int = _not_in_key(2, "the FMI version of the FMUs flown: a cached run is an in-process one")

    @classmethod
    def of(cls, scenario: Any = "nominal", /, **options) -> RunRequest:
        """The request for `scenario` with `options` (RunRequest's field names); a misspelt name is
        refused naming it."""
        if isinstance(scenario, RunRequest):
            return dataclasses.replace(scenario, **_checked(options))
        return cls(scenario, **_checked(options))

    def changed(self, **fields_) -> RunRequest:
        """The same request with some fields (the scenario among them) replaced."""
        return dataclasses.replace(self, **_checked(fields_, scenario=True))

    def cacheable(self) -> bool:
        """Whether no field that keeps a run from the cache is set."""
        return self.reuse and self.backend == "inprocess" and all(
            getattr(self, f.name) is f.default for f in fields(self) if CACHED_ONLY_UNSET in f.metadata)

    def key_parts(self) -> dict:
        """The fields that make the run what it is, by name (the scenario as given: run() puts the
        resolved one in its place)."""
        return {f.name: getattr(self, f.name) for f in fields(self)
                if NOT_IN_KEY not in f.metadata and CACHED_ONLY_UNSET not in f.metadata}


def _checked(options: dict, scenario: bool = False) -> dict:
    return known_options(options, RunRequest, "run", () if scenario else ("scenario",))
