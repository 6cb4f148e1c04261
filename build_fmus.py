#!/usr/bin/env python3
"""Build the Ares-I FMUs into fmus/ (and their interface docs into docs/fmus/).

Usage: python build_fmus.py [--out DIR] [--quiet]
"""

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent
sys.path.insert(0, str(ROOT))

from orchestrator.fmu_build import build_all, write_interface_docs  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="Build the Ares-I FMUs")
    ap.add_argument("--out", default=str(ROOT / "fmus"), help="output folder (default fmus/)")
    ap.add_argument("--quiet", action="store_true")
    a = ap.parse_args(argv)
    build_all(Path(a.out), quiet=a.quiet)
    write_interface_docs(ROOT / "docs" / "fmus")
    return 0


if __name__ == "__main__":
    sys.exit(main())
