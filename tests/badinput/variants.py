"""FMUs with an edited model description, for tests that feed bad FMUs to the tools."""

from __future__ import annotations

import io
import zipfile
from pathlib import Path


def edited_fmu_bytes(data: bytes, edit) -> bytes:
    """An FMU archive's bytes with edit(modelDescription.xml bytes) applied, every other entry kept."""
    src, out = zipfile.ZipFile(io.BytesIO(data)), io.BytesIO()
    with zipfile.ZipFile(out, "w") as dst:
        for i in src.infolist():
            b = src.read(i.filename)
            dst.writestr(i, edit(b) if i.filename == "modelDescription.xml" else b)
    return out.getvalue()


def fmu_variant(src: Path, dst: Path, edit) -> Path:
    """A copy of the FMU `src` at `dst` with its model description edited."""
    Path(dst).write_bytes(edited_fmu_bytes(Path(src).read_bytes(), edit))
    return Path(dst)
