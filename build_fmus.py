#!/usr/bin/env python3
"""Build the Ares-I FMUs, the nominal Ares-I system (AresI.ssp, and AresISystem.fmu as one FMU) into
fmus/, and their interface docs into docs/fmus/. The same as `aresi build`.

Usage: python build_fmus.py [--out DIR] [--quiet]
"""

import sys

try:
    from aresi_cosim.orchestrator.cli import main
except ModuleNotFoundError as exc:  # the checkout's folders become the package only when installed
    sys.exit(f"build_fmus.py: aresi-cosim is not installed here ({exc}): run `python3 -m pip install -e .` first")

if __name__ == "__main__":
    sys.exit(main(["build", *sys.argv[1:]]))
