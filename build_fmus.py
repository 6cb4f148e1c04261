#!/usr/bin/env python3
"""Build the Ares-I FMUs, the nominal Ares-I system (AresI.ssp, and AresISystem.fmu as one FMU) into
fmus/, and their interface docs into docs/fmus/. The same as `aresi build`.

Usage: python build_fmus.py [--out DIR] [--quiet]
"""

import sys
from pathlib import Path

# the checkout's package (src/aresi_cosim links its folders), installed or not
sys.path.insert(0, str(Path(__file__).resolve().parent / "src"))

try:
    from aresi_cosim.orchestrator.cli import main
except ModuleNotFoundError as exc:  # a dependency, not our package: the install brings them
    sys.exit(f"build_fmus.py: {exc.name} is not installed here: run `python3 -m pip install -e .` first")

if __name__ == "__main__":
    sys.exit(main(["build", *sys.argv[1:]]))
