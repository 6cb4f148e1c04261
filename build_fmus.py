#!/usr/bin/env python3
"""Build the Ares-I FMUs, the nominal Ares-I system (AresI.ssp, and AresISystem.fmu as one FMU) into
fmus/, and their interface docs into docs/fmus/. The same as `aresi build`.

Usage: python build_fmus.py [--out DIR] [--quiet]
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from orchestrator.cli import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main(["build", *sys.argv[1:]]))
