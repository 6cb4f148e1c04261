"""aresi-cosim: FMI 2.0 co-simulation component set of the Ares-I first-stage ascent flight control.

The one import package of the distribution. Its subpackages are the repository's top-level folders,
linked into src/aresi_cosim/ (a wheel holds their files):

  aresi_cosim.components     the models of the five roles, pure Python (components/)
  aresi_cosim.fmus           the FMU wrappers, their build and the loader (fmus/)
  aresi_cosim.analysis       the linear analyses of model data (analysis/)
  aresi_cosim.orchestrator   the co-simulation engine (cosim), the Ares-I application (aresi) and
                             the command line (cli) (orchestrator/)

`python -m aresi_cosim` is the `aresi` command."""
