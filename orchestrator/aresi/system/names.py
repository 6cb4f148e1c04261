"""How a user names a thing the application ships or builds: by its name (a built FMU
`AresiRCSDegraded`, a shipped scenario `wind`, a shipped dispersion spec `table34`), anything else
by a path, which ends in the kind's suffix or has a folder in it. One rule for --set, scenarios,
SSP overrides and `aresi montecarlo`. A pathlib.Path given through the Python API is a path."""

from __future__ import annotations

import os


def is_path(text, suffix: str = ".fmu") -> bool:
    if isinstance(text, os.PathLike):
        return True
    return text.endswith(suffix) or "/" in text
