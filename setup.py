"""The compiled part of the package: the vehicle's step in C (components/vehicle/compiled_step.c).

Everything else is declared in pyproject.toml. The extension is optional: where no C compiler is at
hand the install goes on, and the vehicle steps in Python (components/vehicle/compiled_step.py).
"""

import hashlib
from pathlib import Path

from setuptools import Extension, setup

SOURCE = "components/vehicle/compiled_step.c"
# the Python side uses the binary only when it was built from the compiled_step.c beside it
DIGEST = hashlib.sha256((Path(__file__).parent / SOURCE).read_bytes()).hexdigest()

setup(
    ext_modules=[
        Extension(
            "components.vehicle._compiled_step",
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
