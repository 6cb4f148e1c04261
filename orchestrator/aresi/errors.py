"""What the application reports to its user in one line, and the check of the environment made
before the Ares-I vehicle flies."""

from __future__ import annotations

from aresi_cosim.components.common.model import ModelError
from aresi_cosim.components.vehicle import compiled_step
from aresi_cosim.fmus.build import FmuBuildError
from aresi_cosim.fmus.loader import LoaderBuildError

from ..cosim.errors import UserError

# The user's mistakes, the failures of the FMUs and models they run, a build that cannot be done
# here, an interrupt. Anything else is a fault of ours.
ONE_LINE_ERRORS = (UserError, ModelError, FmuBuildError, LoaderBuildError)
USER_ERRORS = (*ONE_LINE_ERRORS, KeyboardInterrupt)


def check_environment() -> None:
    """A bad ARESI_VEHICLE_STEP is named before the vehicle flies (an FMU would meet it only at its
    initialization, and say so through its log). Systems without our vehicle never ask."""
    try:
        compiled_step.status()
    except compiled_step.CompiledStepError as exc:
        raise UserError(str(exc)) from None
