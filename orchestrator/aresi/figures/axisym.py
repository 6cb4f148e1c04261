"""Chapters 4.3.3 and 5: the axisymmetric body of Tables 4.4 and 5.3 flown with the flight controller
(orchestrator.aresi.studies.axisym), on the sphere q1^2 + q4^2 + z^2 = 1 (z^2 = q2^2 + q3^2) and in time."""

from __future__ import annotations

import numpy as np

from ..studies import axisym as ax
from ..runs.plots import DEG
from .registry import figure

T44 = "Table 4.4 case {k} on the axisymmetric body (p = 0, the original law, h = 0.01 s, 300 s)"
T53 = "Table 5.3 case {k} on the axisymmetric body (p = 0.005 rad/s, {law}, h = 0.02 s, 1500 s)"
LAW = {1: "the original law", 2: "the modified law 5.15"}


def _z(run):
    return np.hypot(run["q2"], run["q3"])


def _sphere(fig, title_runs: dict, zoom=None):
    a = fig.add_subplot(1, 1, 1, projection="3d")
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 40), np.linspace(0, np.pi / 2, 12))
    a.plot_wireframe(np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v), color="0.85", lw=0.4)
    for label, run in title_runs.items():
        a.plot(run["q1"], run["q4"], _z(run), lw=0.9, label=label)
    a.set_xlabel("q1 (-)")
    a.set_ylabel("q4 (-)")
    a.set_zlabel("z = |(q2, q3)| (-)")
    if zoom is not None:
        (x0, x1), (y0, y1), (z0, z1) = zoom
        a.set_xlim(x0, x1)
        a.set_ylim(y0, y1)
        a.set_zlim(z0, z1)
    if title_runs:
        a.legend(fontsize=8)
    return a


def _time(fig, run, series, ylabel):
    a = fig.add_subplot(1, 1, 1)
    for y, label in series:
        a.plot(run["time"], y, label=label)
    a.set_xlabel("time (s)")
    a.set_ylabel(ylabel)
    a.grid(True, alpha=0.3)
    a.legend(fontsize=8)


def _phase(fig, run, x, y, xlabel, ylabel, mark=None):
    a = fig.add_subplot(1, 1, 1)
    a.plot(run[x] if isinstance(x, str) else x, run[y] if isinstance(y, str) else y, lw=0.8)
    a.set_xlabel(xlabel)
    a.set_ylabel(ylabel)
    a.set_aspect("equal", adjustable="datalim")
    a.grid(True, alpha=0.3)
    if mark is not None:
        mark(a)
    return a


def _rates(fig, run):
    _time(fig, run, [(run["q"] * DEG, "q"), (run["r"] * DEG, "r")], "body rate (deg/s)")


def _quat(fig, run, which=(1, 2, 3, 4)):
    _time(fig, run, [(run[f"q{k}"], f"q{k}") for k in which], "quaternion (-)")


def _controls(fig, run):
    _time(fig, run, [(run["delta_y"] * DEG, "delta_y"), (run["delta_z"] * DEG, "delta_z")],
          "control input, gimbal angle (deg)")


def _euler(fig, run):
    e = ax.euler_deg(run)
    _time(fig, run, [(e[:, k], f"theta{k + 1}") for k in range(3)], "Euler angle 1-2-3, unwrapped (deg)")


def _q2q3(fig, run):
    _phase(fig, run, "q2", "q3", "q2 (-)", "q3 (-)")


@figure("4.9", "the three cases of Table 4.4 (axisymmetric body, p = 0, the original law, 300 s)", (7, 6))
def _f4_9(ctx, fig):
    _sphere(fig, {f"case {k}": r for k, r in ctx.table44.items()})


@figure("4.10", "the set M of 4.20 (q2 = q3 = q = r = 0): the circle z = 0 of the sphere", (7, 6))
def _f4_10(ctx, fig):
    a = _sphere(fig, {})
    th = np.linspace(0, 2 * np.pi, 400)
    a.plot(np.cos(th), np.sin(th), 0 * th, color="tab:red", lw=2, label="M")
    a.legend(fontsize=8)


@figure("4.11", "M in the q1-q4 plane coloured by the largest real part of 4.7 at each q4e (Table 4.1's gains): "
                f"stable only above the 4.11 bound q4 = {ax.Q4E_CRITICAL:.4f}", (6.4, 6))
def _f4_11(ctx, fig):
    from matplotlib.collections import LineCollection

    from aresi_cosim.analysis import rolldrift as rd
    a = fig.add_subplot(1, 1, 1)
    q1, q4, worst = rd.arc_stability()
    pts = np.column_stack([q1, q4]).reshape(-1, 1, 2)
    segs = np.concatenate([pts[:-1], pts[1:]], axis=1)
    mid = 0.5 * (worst[:-1] + worst[1:])
    lim = float(np.max(np.abs(worst)))
    lc = LineCollection(segs, cmap="RdYlGn_r", norm=matplotlib_norm(-lim, lim), linewidths=4)
    lc.set_array(mid)
    a.add_collection(lc)
    bar = fig.colorbar(lc, ax=a, shrink=0.8)
    bar.set_label("largest real part of 4.7 (1/s): stable below 0")
    a.axhline(ax.Q4E_CRITICAL, color="0.3", ls=":", lw=0.9, label=f"q4 = {ax.Q4E_CRITICAL:.4f} (4.11)")
    a.set_xlim(-1.15, 1.15)
    a.set_ylim(-1.15, 1.15)
    a.set_xlabel("q1 (-)")
    a.set_ylabel("q4 (-)")
    a.set_aspect("equal")
    a.grid(True, alpha=0.3)
    a.legend(fontsize=8, loc="lower left")


def matplotlib_norm(lo: float, hi: float):
    from matplotlib.colors import TwoSlopeNorm
    return TwoSlopeNorm(vcenter=0.0, vmin=lo, vmax=hi)


def _register_table44():
    figs = {1: ("4.12", "4.13", "4.14", "4.15", None), 2: ("4.16", "4.17", "4.18", "4.19", None),
            3: ("4.20", "4.21", "4.22", "4.24", "4.23")}
    for k, (f_w, f_q, f_p, f_u, f_3d) in figs.items():
        src = T44.format(k=k)
        figure(f_w, f"{src}: q, r")(lambda ctx, fig, k=k: _rates(fig, ctx.table44[k]))
        figure(f_q, f"{src}: q1-q4")(lambda ctx, fig, k=k: _quat(fig, ctx.table44[k]))
        figure(f_p, f"{src}: q3 against q2", (6, 6))(lambda ctx, fig, k=k: _q2q3(fig, ctx.table44[k]))
        figure(f_u, f"{src}: delta_y, delta_z")(lambda ctx, fig, k=k: _controls(fig, ctx.table44[k]))
        if f_3d:
            figure(f_3d, f"{src}: (q1, q2, q3)", (7, 6))(lambda ctx, fig, k=k: _q123(fig, ctx.table44[k]))


def _q123(fig, run):
    a = fig.add_subplot(1, 1, 1, projection="3d")
    a.plot(run["q1"], run["q2"], run["q3"], lw=0.8)
    a.set_xlabel("q1 (-)")
    a.set_ylabel("q2 (-)")
    a.set_zlabel("q3 (-)")


_register_table44()


@figure("4.25", "the axisymmetric body from q1 = 0, 0.2, 0.4, 0.6 (q2 = q3 = 0.01, p = 0, the original law, 100 s)",
        (13, 3.8))
def _f4_25(ctx, fig):
    axes = fig.subplots(1, 4)
    for a, (q1, run) in zip(axes, ctx.q1_family.items()):
        a.plot(run["q2"], run["q3"], lw=0.8)
        a.set_title(f"q1 = {q1:g}", fontsize=9)
        a.set_xlabel("q2 (-)")
        a.set_ylabel("q3 (-)")
        a.set_aspect("equal", adjustable="datalim")
        a.grid(True, alpha=0.3)


def _m2_point():
    m = ax.m2()
    return m["c1"], abs(m["c4"]), m["R"]


@figure("5.1", "M1 (q2 = q3 = q = r = 0: the circle z = 0) and M2 of 5.13 (q1 = c1, |q4| = |c4|, z = R: points of "
               "the sphere), from Table 5.2's constants", (7, 6))
def _f5_1(ctx, fig):
    a = _sphere(fig, {})
    th = np.linspace(0, 2 * np.pi, 400)
    a.plot(np.cos(th), np.sin(th), 0 * th, color="tab:blue", lw=2, label="M1")
    c1, c4, r = _m2_point()
    pts = np.array([(s1 * c1, s4 * c4, r) for s1 in (1, -1) for s4 in (1, -1)])
    a.scatter(pts[:, 0], pts[:, 1], pts[:, 2], color="tab:red", s=30, label="M2")
    a.legend(fontsize=8)


@figure("5.2", "M1 (the apex z = 0) and M2 (the circle of radius R = |(q2, q3)| at z = R) on the cone "
               "z = sqrt(q2^2 + q3^2), from Table 5.2's constants", (7, 6))
def _f5_2(ctx, fig):
    a = fig.add_subplot(1, 1, 1, projection="3d")
    _, _, r = _m2_point()
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 40), np.linspace(0, 1.6 * r, 10))
    a.plot_wireframe(v * np.cos(u), v * np.sin(u), v, color="0.85", lw=0.4)
    th = np.linspace(0, 2 * np.pi, 200)
    a.plot(r * np.cos(th), r * np.sin(th), r + 0 * th, color="tab:red", lw=2, label=f"M2 (R = {r:.4f})")
    a.scatter([0], [0], [0], color="tab:blue", s=30, label="M1")
    a.set_xlabel("q2 (-)")
    a.set_ylabel("q3 (-)")
    a.set_zlabel("z (-)")
    a.legend(fontsize=8)


STEADY = (f"a run started on M2 of 5.9-5.13 with Table 5.1's constants (q1 = c1, q4 = +0.6268, the sign of "
          f"Table 5.2, |(q2, q3)| = R, (q, r) = tau rot(theta) (q2, q3)), the original law, p = 0.005 rad/s, "
          f"{ax.M2_RUN_S:g} s stepped at {1000 * ax.M2_STEP_S:g} ms (axisym.m2_start); |(q2, q3)| stays within 1 % of "
          "R and |(q, r)| / |(q2, q3)| within 0.1 % of |tau|; the departure shrinks with the step, over which the "
          "controller holds its command (at the tables' 20 ms, 4 % and 0.4 %)")


@figure("5.3", f"{STEADY}: q, r")
def _f5_3(ctx, fig):
    _rates(fig, ctx.m2_run)


@figure("5.4", f"{STEADY}: q1-q4")
def _f5_4(ctx, fig):
    _quat(fig, ctx.m2_run)


@figure("5.5", f"{STEADY}: Euler angles 1-2-3")
def _f5_5(ctx, fig):
    _euler(fig, ctx.m2_run)


def _circle(radius, label):
    def mark(a):
        th = np.linspace(0, 2 * np.pi, 200)
        a.plot(radius * np.cos(th), radius * np.sin(th), "--", color="tab:red", lw=0.8, label=label)
        a.legend(fontsize=8)
    return mark


@figure("5.6", f"{STEADY}: r against q, with M2's circle |(q, r)| = |tau| R", (6, 6))
def _f5_6(ctx, fig):
    m = ax.m2()
    run = ctx.m2_run
    _phase(fig, run, run["q"] * DEG, run["r"] * DEG, "q (deg/s)", "r (deg/s)",
           _circle(abs(m["tau"]) * m["R"] * DEG, "M2: |tau| R (5.13)"))


@figure("5.7", f"{STEADY}: q3 against q2, with M2's circle of radius R", (6, 6))
def _f5_7(ctx, fig):
    run = ctx.m2_run
    _phase(fig, run, "q2", "q3", "q2 (-)", "q3 (-)", _circle(ax.m2()["R"], "M2: R (5.13)"))


@figure("5.8", f"{STEADY}: the ratio of the lengths of (q, r) and (q2, q3), and the angle from (q2, q3) to (q, r), "
               "against M2's |tau| of 5.13", (8, 6))
def _f5_8(ctx, fig):
    run = ctx.m2_run
    m = ax.m2()
    a1, a2 = fig.subplots(2, 1, sharex=True)
    a1.plot(run["time"], np.hypot(run["q"], run["r"]) / _z(run), label="|(q, r)| / |(q2, q3)|")
    a1.axhline(abs(m["tau"]), color="tab:red", ls="--", lw=0.8, label=f"|tau| = {abs(m['tau']):.4f}")
    ang = np.degrees(np.angle((run["q"] + 1j * run["r"]) / (run["q2"] + 1j * run["q3"])))
    a2.plot(run["time"], ang)
    a1.set_ylabel("ratio (1/s)")
    a2.set_ylabel("angle from (q2, q3) to (q, r) (deg)")
    a2.set_xlabel("time (s)")
    a1.legend(fontsize=8)
    for a in (a1, a2):
        a.grid(True, alpha=0.3)


@figure("5.9", f"{STEADY}: delta_y, delta_z")
def _f5_9(ctx, fig):
    _controls(fig, ctx.m2_run)


def _register_table53():
    c1 = T53.format(k=1, law=LAW[1])
    c2 = T53.format(k=2, law=LAW[2])
    c1r, c4r, _ = _m2_point()
    near = ((c1r - 0.05, c1r + 0.05), (c4r - 0.05, c4r + 0.05), (0.0, 0.12))
    figure("5.10", c1, (7, 6))(lambda ctx, fig: _sphere(fig, {"case 1": ctx.table53[1]}))
    figure("5.11", f"{c1}, near M2", (7, 6))(
        lambda ctx, fig: _sphere(fig, {"case 1": _abs_q4(ctx.table53[1])}, zoom=near))
    figure("5.12", f"{c1}: q, r")(lambda ctx, fig: _rates(fig, ctx.table53[1]))
    figure("5.13", f"{c1}: q1, q2, q3")(lambda ctx, fig: _quat(fig, ctx.table53[1], (1, 2, 3)))
    figure("5.14", f"{c1}: Euler angles 1-2-3")(lambda ctx, fig: _euler(fig, ctx.table53[1]))
    figure("5.15", f"{c1}: delta_y, delta_z")(lambda ctx, fig: _controls(fig, ctx.table53[1]))
    figure("5.16", f"{c1}: r against q", (6, 6))(
        lambda ctx, fig: _phase(fig, ctx.table53[1], ctx.table53[1]["q"] * DEG, ctx.table53[1]["r"] * DEG,
                                "q (deg/s)", "r (deg/s)"))
    figure("5.17", f"{c1}: q3 against q2", (6, 6))(lambda ctx, fig: _q2q3(fig, ctx.table53[1]))
    figure("5.18", f"{c1}: q4 against q1", (6, 6))(
        lambda ctx, fig: _phase(fig, ctx.table53[1], "q1", "q4", "q1 (-)", "q4 (-)"))
    figure("5.19", c2, (7, 6))(lambda ctx, fig: _sphere(fig, {"case 2": ctx.table53[2]}))
    figure("5.20", f"{c2}, near the start", (7, 6))(
        lambda ctx, fig: _sphere(fig, {"case 2": _abs_q4(ctx.table53[2])}, zoom=near))
    figure("5.21", f"{c2}: q, r")(lambda ctx, fig: _rates(fig, ctx.table53[2]))
    figure("5.22", f"{c2}: q1, q2, q3")(lambda ctx, fig: _quat(fig, ctx.table53[2], (1, 2, 3)))
    figure("5.23", f"{c2}: Euler angles 1-2-3")(lambda ctx, fig: _euler(fig, ctx.table53[2]))
    figure("5.24", f"{c2}: delta_y, delta_z")(lambda ctx, fig: _controls(fig, ctx.table53[2]))


def _abs_q4(run):
    """The run with q4 taken positive (q and -q are the same attitude), to draw it beside M2's point."""
    d = run.data.copy()
    d[:, ax.COLUMNS.index("q4")] = np.abs(d[:, ax.COLUMNS.index("q4")])
    return ax.Run(d, run.label)


_register_table53()
