"""Numbers the docs state of the nominal ascent are the ones it flies: a change of the model that
leaves a page behind fails here."""

from pathlib import Path

import numpy as np
import pytest

from aresi_cosim.orchestrator.aresi import run, trajectory_distance
from aresi_cosim.orchestrator.aresi.runs.outcomes import IN_FLIGHT_QBAR_PSF

pytestmark = pytest.mark.slow  # full ascents

DOCS = Path(__file__).resolve().parents[2] / "docs"


def _flat(name):
    return " ".join((DOCS / name).read_text().split())


@pytest.fixture(scope="module")
def nominal():
    return run("nominal", backend="inprocess")


def test_when_the_nominal_ascent_is_in_flight(nominal):
    i = int(np.flatnonzero(nominal["vehicle.qbar"] >= IN_FLIGHT_QBAR_PSF)[0])
    assert (f"nominal ascent passes {IN_FLIGHT_QBAR_PSF:g} psf {nominal.time[i]:.1f} s after liftoff, at about "
            f"{nominal['vehicle.v_rel'][i]:.0f} ft/s") in _flat("orchestration.md")


def test_guidance_at_a_lower_rate_moves_the_vehicle_as_the_docs_say(nominal):
    d5, d10 = (float(trajectory_distance(run("nominal", backend="inprocess", rates={"guidance": m}), nominal).max())
               for m in (5, 10))
    assert 0.0 < d5 < d10  # the slower the command, the further the vehicle strays
    said = f"vehicle up to {d5:.0f} ft from the every-step run by 120 s"
    assert said in _flat("orchestration.md") and f"every 10 steps up to {d10:.0f} ft" in _flat("orchestration.md")
    assert (f"moves the vehicle up to {d5:.0f} ft from the every-step run by 120 s, and every 10 steps up to "
            f"{d10:.0f} ft") in _flat("experiments.md")
