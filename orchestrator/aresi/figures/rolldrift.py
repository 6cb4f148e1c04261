"""Chapter 4, the vehicle without roll control: the unstable baseline, the criterion 4.11, the Table 4.3
loci, the modified command (4.24-4.29) and the gain adjustment (4.30-4.31)."""

from __future__ import annotations

import numpy as np

from aresi_cosim.analysis import rolldrift as rd
from aresi_cosim.components.common.quaternion import euler123_from_quat, quat_from_euler123

from ..runs.outcomes import trajectory_distance
from . import ascent
from .registry import figure

DRIFT = "scenario roll-drift (the RCS failed, a -600 ft*lbf roll disturbance), in-process"
MODIFIED = "scenario roll-drift-modified-command (controller mode 1, the RCS failed), in-process"
GAMMA = "scenario roll-drift-gain-adjust (Kd times gamma = 4 and sgn(q4e), 4.30-4.31, the RCS failed), in-process"


@figure("4.1", f"{DRIFT}: vehicle.q1-q4 and guidance.q1c-q4c")
def _f4_1(ctx, fig):
    ascent.quaternion(fig, ctx.run("roll-drift"))


@figure("4.2", f"{DRIFT}: Euler angles 1-2-3 of vehicle.q1-q4")
def _f4_2(ctx, fig):
    ascent.euler(fig, ctx.run("roll-drift"))


@figure("4.3", f"{DRIFT}: vehicle.delta_y, delta_z and the controller's commands")
def _f4_3(ctx, fig):
    ascent.gimbal(fig, ctx.run("roll-drift"))


@figure("4.5", "the curve B = (1 - q4e^2) / q4e of 4.13, with B of Table 4.1 at 60 s and its critical q4e (4.11)")
def _f4_5(ctx, fig):
    t = rd.TABLE_4_1
    b = rd.criterion_B(t["T"], t["l"], t["I"], t["Kp"], t["Kd"])
    q4 = np.linspace(0.05, 1.0, 400)
    ax = fig.add_subplot(1, 1, 1)
    ax.plot(q4, (1 - q4**2) / q4, label="B = (1 - q4e^2) / q4e: stable above")
    ax.axhline(b, color="tab:red", ls="--", lw=0.8, label=f"B = {b:.4f} at 60 s (Table 4.1)")
    ax.axvline(rd.q4e_critical(b), color="tab:red", ls=":", lw=0.8, label=f"critical q4e = {rd.q4e_critical(b):.4f}")
    ax.set_ylim(0, 5)
    ax.set_xlabel("q4e (-)")
    ax.set_ylabel("B = K Kd^2 / Kp (-)")
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=8)


def _table43(ctx, fig, case: int, gamma: float = 1.0, gamma_yaw: float | None = None):
    from aresi_cosim.analysis.loci import draw_locus
    par = rd.table43_params_from(ctx.operating_point)
    r = rd.table43_loci(par, gamma=gamma, gamma_yaw=gamma_yaw)[case]
    draw_locus(fig.add_subplot(1, 1, 1), r["poles"], r["poles_k1"],
               f"k = 1: largest real part {r['max_real_k1']:+.4f} 1/s", (-2.0, 0.5), (-1.5, 1.5),
               locus_label="locus, loop gain factor k = 0.01 to 10")


LOCI = "E.7 at the rigid ascent's state at 60 s (analysis.rolldrift.table43_loci)"


@figure("4.6", f"Table 4.3 case 1: roll error 30 deg, no aerodynamics; {LOCI}", (7, 6))
def _f4_6(ctx, fig):
    _table43(ctx, fig, 1)


@figure("4.7", f"Table 4.3 case 2: roll error 80 deg, no aerodynamics; {LOCI}", (7, 6))
def _f4_7(ctx, fig):
    _table43(ctx, fig, 2)


@figure("4.8", f"Table 4.3 case 3: roll error 80 deg with the aerodynamics; {LOCI}", (7, 6))
def _f4_8(ctx, fig):
    _table43(ctx, fig, 3)


@figure("4.33", f"Table 4.3 case 3 with the pitch channel's derivative gain times gamma = 4 (yaw's as it was); "
                f"{LOCI}", (7, 6))
def _f4_33(ctx, fig):
    _table43(ctx, fig, 3, gamma=4.0, gamma_yaw=1.0)


def new_command(res) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """4.24-4.27 recomputed from a run: the Euler angles (deg) of the original command and of the new one
    (the body's own theta1 with the commanded theta2c, theta3c), and the new command's quaternion."""
    e_c = np.array([euler123_from_quat([res[f"guidance.q{k}c"][i] for k in (1, 2, 3, 4)])
                    for i in range(len(res.time))])
    th1 = np.array([euler123_from_quat([res[f"vehicle.q{k}"][i] for k in (1, 2, 3, 4)])[0]
                    for i in range(len(res.time))])
    e_new = np.column_stack([th1, e_c[:, 1], e_c[:, 2]])
    q_new = np.array([quat_from_euler123(*row) for row in e_new])
    # the sign nearest the body's quaternion, as the controller takes it
    q_body = np.column_stack([res[f"vehicle.q{k}"] for k in (1, 2, 3, 4)])
    q_new *= np.sign(np.sum(q_new * q_body, axis=1))[:, None]
    return np.degrees(np.unwrap(e_c, axis=0)), np.degrees(np.unwrap(e_new, axis=0)), q_new


@figure("4.27", f"{MODIFIED}: the original command (guidance) and the new one of 4.24-4.27, recomputed from "
                "vehicle.q1-q4 and guidance.q1c-q4c as the controller computes it")
def _f4_27(ctx, fig):
    r = ctx.run("roll-drift-modified-command")
    e_c, e_new, _ = new_command(r)
    colors = ("tab:blue", "tab:orange", "tab:green")
    s = [(e_c[:, k], f"theta{k + 1}c original", "--", colors[k]) for k in range(3)]
    s += [(e_new[:, k], f"theta{k + 1}c new", "-", colors[k]) for k in range(3)]
    ascent.one(fig, r, s, "commanded Euler angle 1-2-3 (deg)")


@figure("4.28", f"{MODIFIED}: the original command quaternion (guidance) and the new one of 4.27")
def _f4_28(ctx, fig):
    r = ctx.run("roll-drift-modified-command")
    _, _, q_new = new_command(r)
    colors = ("tab:blue", "tab:orange", "tab:green", "tab:red")
    s = [(r[f"guidance.q{k}c"], f"q{k}c original", "--", colors[k - 1]) for k in (1, 2, 3, 4)]
    s += [(q_new[:, k - 1], f"q{k}c new", "-", colors[k - 1]) for k in (1, 2, 3, 4)]
    ascent.one(fig, r, s, "command quaternion (-)")


@figure("4.29", f"{MODIFIED}: vehicle.q1-q4")
def _f4_29(ctx, fig):
    ascent.quaternion(fig, ctx.run("roll-drift-modified-command"), command=False)


@figure("4.30", f"{MODIFIED}: Euler angles 1-2-3 of vehicle.q1-q4")
def _f4_30(ctx, fig):
    ascent.euler(fig, ctx.run("roll-drift-modified-command"))


@figure("4.31", f"{MODIFIED}: vehicle.delta_y, delta_z and the controller's commands")
def _f4_31(ctx, fig):
    ascent.gimbal(fig, ctx.run("roll-drift-modified-command"))


def _trajectories(fig, runs: dict):
    a, b = fig.subplots(1, 2)
    ref = next(iter(runs.values()))
    for label, r in runs.items():
        line, = a.plot(ascent.downrange_ft(r) / ascent.NMI_FT, r["vehicle.pos_pad_up"] / 1e3, label=label)
        if r is not ref:
            b.plot(r.time, trajectory_distance(r, ref), label=label, color=line.get_color())
    a.set_xlabel("downrange along the launch azimuth (nmi)")
    a.set_ylabel("height above the pad (kft)")
    b.set_xlabel("time (s)")
    b.set_ylabel(f"distance from '{next(iter(runs))}' (ft)")
    for ax in (a, b):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)


@figure("4.32", "the nominal ascent (baseline law, RCS working), roll-drift-modified-command (RCS failed) and the "
                "same law with the RCS working (nominal with controller mode 1), in-process", (11, 4.5),
        disagrees="the text calls the modified command's trajectory identical to the nominal; the distance panel shows "
                  "them up to about 840 ft apart, 0.4 % of the distance flown (aresi validate: "
                  "modified_command_max_deviation_ft)")
def _f4_32(ctx, fig):
    _trajectories(fig, {"nominal: baseline law, RCS": ctx.nominal,
                        "modified command, RCS failed": ctx.run("roll-drift-modified-command"),
                        "modified command, RCS working": ctx.run("nominal", mode=1)})


@figure("4.34", f"{GAMMA}: vehicle.q1-q4 and guidance.q1c-q4c")
def _f4_34(ctx, fig):
    ascent.quaternion(fig, ctx.run("roll-drift-gain-adjust"))


@figure("4.35", f"{GAMMA}: Euler angles 1-2-3 of vehicle.q1-q4")
def _f4_35(ctx, fig):
    ascent.euler(fig, ctx.run("roll-drift-gain-adjust"))


@figure("4.36", f"{GAMMA}: vehicle.delta_y, delta_z and the controller's commands")
def _f4_36(ctx, fig):
    ascent.gimbal(fig, ctx.run("roll-drift-gain-adjust"))


@figure("4.37", "the nominal ascent against roll-drift-gain-adjust (no roll control, Kd times 4), in-process",
        (11, 4.5))
def _f4_37(ctx, fig):
    _trajectories(fig, {"nominal: baseline law, RCS": ctx.nominal,
                        "gain adjustment gamma = 4, RCS failed": ctx.run("roll-drift-gain-adjust")})

