"""A whole nominal ascent with the vehicle stepping in C is the ascent with it stepping in Python,
every recorded signal at every communication point, to the last bit."""

import numpy as np
import pytest

from aresi_cosim.components.vehicle import compiled_step
from aresi_cosim.orchestrator.aresi import run

pytestmark = pytest.mark.slow


def test_the_nominal_ascent_is_the_same_in_c_and_in_python(monkeypatch):
    # the run cache keys a run by the step it was flown with: the C run may be another test's, flown
    # in this session with this code; the Python one is flown here
    flown = {}
    for choice in ("python", "compiled"):
        monkeypatch.setenv(compiled_step.ENV_VAR, choice)
        flown[choice] = run("nominal", backend="inprocess")
    py, c = flown["python"], flown["compiled"]
    assert len(py.time) == 12001 and np.array_equal(py.time, c.time)
    assert set(py.columns) == set(c.columns)
    for k in py.columns:
        assert np.array_equal(py[k], c[k]), k
    assert 712.0 < float(np.max(c["vehicle.qbar"])) < 713.5  # the nominal max Q, 712.5 psf
