"""The reference thrust and mass tables have the shape a launch engineer expects of a solid first
stage (public-facts.md): a smooth curve with an early peak, a bucket near max Q, a second hump and a
tail-off, through Table 3.1's thrust at 60 s; and a cg that moves forward after 60 s."""

import numpy as np

from aresi_cosim.components.vehicle.reference_data import ReferenceData

P_60S_PSF = 531.0  # the ambient pressure the data assume at 60 s (tools/fit_reference_data.py)


def _thrust():
    d = ReferenceData()
    p = d.table("propulsion")
    return np.array(p["time_s"]), np.array(p["vacuum_thrust_lbf"]), d


def test_the_thrust_is_smooth_with_no_flat_floor_and_no_minimum_at_a_table_time():
    t, y, _ = _thrust()
    slope = np.diff(y) / np.diff(t)
    # no kink: the slope changes by less than 25 klbf/s from one 0.5 s interval to the next
    # (measured 17.9 klbf/s, at the rounded peak; the piecewise-linear table before it: 127 klbf/s)
    assert np.max(np.abs(np.diff(slope))[t[1:-1] < 110.0]) < 2.5e4
    # no flat floor: nowhere before the tail-off does the thrust hold within 0.2 % for 10 s
    for i in range(len(t)):
        j = np.searchsorted(t, t[i] + 10.0)
        if j < len(t) and t[j] < 110.0:
            assert np.ptp(y[i:j + 1]) > 2e-3 * y[i], t[i]
    # the bucket: its lowest point between the early peak and the second hump is not at 60 s
    mid = (t > 20.0) & (t < 75.0)
    t_min = float(t[mid][np.argmin(y[mid])])
    assert 61.0 <= t_min <= 66.0
    # early peak, then a second hump above the bucket
    assert 3.0 <= float(t[np.argmax(y)]) <= 10.0
    late = (t > 70.0) & (t < 90.0)
    assert y[late].max() > 1.15 * y[mid].min()


def test_the_thrust_passes_table_31_at_60_s():
    t, y, d = _thrust()
    delivered = np.interp(60.0, t, y) - P_60S_PSF * d.geometry.nozzle_exit_area_ft2  # eq 2.42
    assert abs(delivered - 2.361e6) < 1.0


def test_the_cg_moves_forward_after_60_s_as_the_mass_buildup_says():
    d = ReferenceData()
    mp = d.table("mass_properties")
    c, cg, iyy = (np.array(mp[k]) for k in ("propellant_consumed_slug", "cg_x_ft", "Iyy"))
    # the dissertation's anchors: lift-off and Table 3.1's 53.19 ft gimbal arm at 60 s
    assert cg[0] == 220.31 and abs(d.geometry.gimbal_station_ft - cg[1] - 53.19) < 1e-9
    assert iyy[1] == 2.186e8
    # after 60 s the cg moves forward (smaller station) and the inertia falls, monotonically
    assert np.all(np.diff(cg[1:]) < 0) and np.all(np.diff(iyy[1:]) < 0)
    assert 30.0 < cg[1] - cg[-1] < 60.0
