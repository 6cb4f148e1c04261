"""Which backend opens an FMU: by the FMI version its model description declares."""

from __future__ import annotations

from pathlib import Path

from .fmu import FmuSlave, fmi_version
from .fmu3 import Fmu3Slave


def open_fmu(path, instance_name: str, label: str | None = None):
    """The slave of an FMI 2.0 (FmuSlave) or FMI 3.0 (Fmu3Slave) co-simulation FMU."""
    if fmi_version(Path(path), label) == "3.0":
        return Fmu3Slave(path, instance_name, label=label)
    return FmuSlave(path, instance_name, label=label)
