"""The cached-index lookup table gives np.interp's values for any query order."""

import numpy as np
import pytest

from aresi_cosim.components.common.tables import Table1D


def test_table_matches_np_interp_in_any_order():
    x = np.array([0.0, 0.5, 0.8, 1.0, 1.2, 2.0, 4.0])
    y = np.sin(x) * 3 + x
    t = Table1D(x, y)
    rng = np.random.default_rng(0)
    for xq in np.concatenate([np.linspace(-1, 5, 301), rng.uniform(-1, 5, 500)]):
        assert t(xq) == pytest.approx(np.interp(xq, x, y), abs=1e-12)


def test_table_refuses_bad_data():
    with pytest.raises(ValueError, match="increase"):
        Table1D([0, 1, 1], [0, 1, 2], name="bad")
    with pytest.raises(ValueError, match="non-finite"):
        Table1D([0, 1], [0, float("nan")])
