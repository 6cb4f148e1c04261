"""What `aresi build` makes: every FMU of builds.py, the nominal system as SSP and as one FMU, and
(in a checkout) the FMUs' interface pages."""

from __future__ import annotations

from pathlib import Path

from aresi_cosim.fmus import build as fmu_build

from ..system.builds import default_fmu_dir, fmu_specs
from ..runs.runner import export_ssp
from .system_fmu import build_system_fmu


def build_everything(out=None, quiet: bool = False) -> Path:
    """`aresi build`: every FMU, the nominal system as SSP and as one FMU, and (in a checkout) the
    FMUs' interface pages; the folder they went into."""
    out = Path(out) if out else default_fmu_dir()
    # every file the build would replace is proven its own before any is written
    for name in [f"{s.fmu_name}.fmu" for s in fmu_specs()] + ["AresI.ssp", "AresISystem.fmu"]:
        fmu_build.claim(out / name)
        fmu_build.claim(out / fmu_build.FMI3_DIR / name)
    fmu_build.build_all(out, fmu_specs(), quiet=quiet)
    ssp = export_ssp(out / "AresI.ssp", fmu_dir=out)
    fmu_build.record(ssp)
    # the same system of the FMI 3.0 twins, beside them
    ssp3 = export_ssp(out / fmu_build.FMI3_DIR / "AresI.ssp", fmu_dir=out / fmu_build.FMI3_DIR)
    fmu_build.record(ssp3)
    if not quiet:
        print(f"wrote {ssp} (the nominal Ares-I system: the five role FMUs, wiring and parameters) and {ssp3} "
              "(the same of their FMI 3.0 twins)")
    system = build_system_fmu(out)
    if not quiet:
        print(f"built {system} (the nominal Ares-I system as one FMU, for tools that take a single FMU)")
    if (fmu_build.ROOT / "docs").is_dir():
        fmu_build.write_interface_docs(fmu_build.ROOT / "docs" / "fmus", fmu_specs())
    return out
