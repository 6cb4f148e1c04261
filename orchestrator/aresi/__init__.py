"""The Ares-I application on the co-simulation engine: the component catalogue, the wiring of the
roles, scenarios, a run and its outcomes, plots, the benchmark, Monte Carlo campaigns, validation
against the dissertation, and the whole system as SSP or as one FMU.

The names below are the application's Python API (docs/orchestration.md)."""

from .runs.outcomes import loss_of_control, nominal_outcomes, trajectory_distance
from .runs.run_request import RunRequest
from .runs.runner import RECORD, export_ssp, make_slaves, run, run_inprocess, scenario_parameters
from .system.builds import fmu_specs, fmus_ready
from .system.catalogue import MODEL_CLASSES, ROLES, WRAPPERS, wrapper_class
from .system.roles import OPTIONAL_CONNECTIONS, aresi_wiring, aresi_wiring_for, check_role, role_requirements
from .system.scenarios import SCENARIO_DIR, Scenario, ScenarioError, get_scenario, load_scenario, read_toml, shipped

__all__ = [
    "MODEL_CLASSES", "OPTIONAL_CONNECTIONS", "RECORD", "ROLES", "RunRequest", "SCENARIO_DIR", "Scenario", "ScenarioError",
    "WRAPPERS", "aresi_wiring", "aresi_wiring_for", "check_role", "export_ssp", "fmu_specs", "fmus_ready",
    "get_scenario", "load_scenario", "loss_of_control", "make_slaves", "nominal_outcomes", "read_toml",
    "role_requirements", "run", "run_inprocess", "scenario_parameters", "shipped", "trajectory_distance",
    "wrapper_class",
]
