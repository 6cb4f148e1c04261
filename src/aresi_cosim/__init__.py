"""aresi-cosim: FMI 2.0 co-simulation component set of the Ares-I first-stage ascent flight control.

The one import package of the distribution. Its subpackages are the repository's top-level folders,
linked into src/aresi_cosim/ (a wheel holds their files):

  aresi_cosim.components     the models of the five roles, pure Python (components/)
  aresi_cosim.fmus           the FMU wrappers, their build and the loader (fmus/)
  aresi_cosim.analysis       the linear analyses of model data (analysis/)
  aresi_cosim.orchestrator   the co-simulation engine (cosim), the Ares-I application (aresi) and
                             the command line (cli) (orchestrator/)

`python -m aresi_cosim` is the `aresi` command.

The workflow's names are here too: `from aresi_cosim import run, get_scenario, System, load_results,
Results` (each imported when first used, so `import aresi_cosim` stays light)."""

from importlib import metadata as _metadata
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # what static tools read; at run time each name is imported on first use (below)
    from .orchestrator.aresi.runs.runner import run
    from .orchestrator.aresi.system.scenarios import Scenario, get_scenario
    from .orchestrator.cosim.formats import load_results
    from .orchestrator.cosim.system import Results, System

try:
    __version__ = _metadata.version("aresi-cosim")
except _metadata.PackageNotFoundError:  # a checkout on sys.path without an install
    __version__ = "0+unknown"

# name -> the module that defines it
_WORKFLOW = {"run": ".orchestrator.aresi.runs.runner",
             "get_scenario": ".orchestrator.aresi.system.scenarios",
             "Scenario": ".orchestrator.aresi.system.scenarios",
             "System": ".orchestrator.cosim.system",
             "Results": ".orchestrator.cosim.system",
             "load_results": ".orchestrator.cosim.formats"}
__all__ = ["__version__", *_WORKFLOW]


def __getattr__(name: str):
    if name in _WORKFLOW:
        import importlib
        return getattr(importlib.import_module(_WORKFLOW[name], __name__), name)
    raise AttributeError(f"module 'aresi_cosim' has no attribute {name!r}")


def __dir__():
    return sorted([*globals(), *_WORKFLOW])
