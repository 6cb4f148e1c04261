"""The layout of the one import package, and its compiled part.

The repository's top-level folders components/, fmus/, analysis/ and orchestrator/ are the
subpackages aresi_cosim.components, .fmus, .analysis and .orchestrator of one package, aresi_cosim.
src/aresi_cosim/ holds its __init__ and one link to each folder, so the package is a plain folder
tree: a wheel installs exactly one top-level name, `pip install -e .` adds src/ to sys.path (a
path, not an import hook, so mypy, pyright and jedi resolve every import), and the checkout keeps
its folders (docs/decisions.md, "One package, four folders").

The vehicle's step in C (components/vehicle/compiled_step.c) is optional: where no C compiler is at
hand the install goes on, and the vehicle steps in Python (components/vehicle/compiled_step.py).
Everything else is declared in pyproject.toml.
"""

import hashlib
from pathlib import Path

from setuptools import Extension, find_packages, setup

PACKAGE = "aresi_cosim"
PACKAGES = find_packages("src")  # through the links: aresi_cosim and every subpackage of the four folders

SOURCE = "components/vehicle/compiled_step.c"
# the Python side uses the binary only when it was built from the compiled_step.c beside it
DIGEST = hashlib.sha256((Path(__file__).parent / SOURCE).read_bytes()).hexdigest()

setup(
    packages=PACKAGES,
    package_dir={"": "src"},
    ext_modules=[
        Extension(
            f"{PACKAGE}.components.vehicle._compiled_step",
            [SOURCE],
            define_macros=[("Py_LIMITED_API", "0x030B0000"), ("SOURCE_SHA256", f'"{DIGEST}"')],
            # the same arithmetic as the Python model: no fused multiply-add, and pow() called, not
            # folded into x * x (glibc's pow(x, 2.0) is not always x * x)
            extra_compile_args=["-O2", "-std=gnu11", "-ffp-contract=off", "-fno-builtin-pow"],
            py_limited_api=True,
            optional=True,
        )
    ],
    options={"bdist_wheel": {"py_limited_api": "cp311"}},
)
