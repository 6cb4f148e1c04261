"""One request for one campaign: every choice `run_campaign()` takes, in one frozen record, checked
when it is made (a request that exists can be flown)."""

from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from ...cosim.errors import InvalidInput, known_options

MAX_RUNS = 1_000_000  # one JSON record a run in one folder; more is a campaign split over folders


class CampaignError(InvalidInput):
    pass


def check_seed(seed) -> int:
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise CampaignError(f"--seed {seed}: a whole number >= 0")
    return seed


def check_scheduler(address: str) -> str:
    """A Dask scheduler address with its port: tcp://HOST:PORT (or HOST:PORT, or tls://...)."""
    if not re.fullmatch(r"((tcp|tls|ucx)://)?\[?[\w.:-]*[\w\]]:\d{1,5}", address or ""):
        raise CampaignError(f"--scheduler {address!r}: expected an address with a port, e.g. tcp://host:8786")
    return address


@dataclass(frozen=True)
class Campaign:
    """`runs` runs of the dispersion spec `spec` (a shipped name or a TOML path) with `seed`, into the
    folder `out`; started again on the same folder, the runs on disk are kept."""

    spec: Any
    runs: int
    out: Path
    seed: int = 0
    workers: int | None = None  # local worker processes (default: one per core); not with scheduler
    scheduler: str | None = None  # a Dask scheduler's address to fly on instead of a local cluster
    fmu_dir: Path | None = None  # where the FMUs are built (default: the checkout's or the user's cache)
    progress: Callable | None = None  # progress(done, failed, total, runs per second)
    client: Any = None  # a Dask client of the caller's to fly on (left open)
    on_client: Callable | None = None  # on_client(client) once the client is up
    plots: bool = True  # False: runs.csv and statistics.json without the figures

    def __post_init__(self):
        if self.runs < 1:
            raise CampaignError(f"--runs {self.runs}: at least one run")
        if self.runs > MAX_RUNS:
            raise CampaignError(f"--runs {self.runs}: at most {MAX_RUNS:,} runs in one campaign folder")
        check_seed(self.seed)
        if self.workers is not None and self.workers < 1:
            raise CampaignError(f"--workers {self.workers}: at least one worker (leave it out for one per core)")
        if self.scheduler is not None:
            check_scheduler(self.scheduler)
        object.__setattr__(self, "out", Path(self.out))

    @classmethod
    def of(cls, spec: Any, runs: int, out, /, **options) -> Campaign:
        """The request for a campaign with `options` (Campaign's field names); a misspelt name is
        refused naming it."""
        return cls(spec, runs, out, **_checked(options))

    def changed(self, **options) -> Campaign:
        """The same campaign with some fields replaced (checked again)."""
        return dataclasses.replace(self, **_checked(options, all_fields=True))


def _checked(options: dict, all_fields: bool = False) -> dict:
    return known_options(options, Campaign, "run_campaign", () if all_fields else ("spec", "runs", "out"))
