"""Figures of a run (PNG, SVG or PDF), like the dissertation's Figures 2.6-2.23. Every axis carries its
unit, every title the run it shows; commands are dashed against what was measured or delivered."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from aresi_cosim.components.common.quaternion import euler123_from_quat

DEG = 180.0 / math.pi
PLOT_FORMATS = ("png", "svg", "pdf")
PLOT_STEMS = ("trajectory", "envelope", "aero_angles", "controls", "rates_euler", "quaternions", "mass_thrust")
# the figures plot_run writes, in every format (a new run into a folder replaces all of them)
PLOT_NAMES = tuple(f"{s}.{f}" for s in PLOT_STEMS for f in PLOT_FORMATS)


def pyplot():
    """matplotlib's pyplot on the Agg backend, imported when the first figure is drawn: a run without
    figures (--no-plots) starts a second sooner without it."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def save_figure(fig, path: Path, label: str | None = None) -> Path:
    """Lay out, write (at 110 dpi for raster formats) and close a figure; the path written. label: what
    the run was (scenario, swapped parts, parameters), shown above the panels."""
    if label:
        fig.suptitle(label, fontsize=9, color="0.3")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    pyplot().close(fig)
    return path


LOSS_OF_CONTROL_COLOR = "black"
# what each figure of a run shows, for the report's captions (by file stem)
CAPTIONS = {
    "trajectory": "Trajectory in the launch-pad frame (east, north, up) and in the pitch plane (downrange, up)",
    "envelope": "Altitude, Mach number, dynamic pressure and relative speed against time",
    "aero_angles": "Angle of attack and sideslip in flight, and the bending load Q alpha_total",
    "controls": "Gimbal angles and their commands, and the roll torques: RCS, disturbance and command",
    "rates_euler": "Body rates p, q, r and the Euler angles C1<-C2<-C3 (unwrapped)",
    "quaternions": "Attitude quaternion with the guidance command, and the attitude-error quaternion",
    "mass_thrust": "Centre of gravity and pressure stations, delivered thrust and mass",
}


def panel(ax, t, series, ylabel, title, t_loc=None):
    """series: (y, label) or (y, label, style); a style "--" marks a command against its measurement."""
    for item in series:
        y, lab = item[0], item[1]
        style = item[2] if len(item) > 2 else "-"
        color = item[3] if len(item) > 3 else None
        ax.plot(t, y, style, label=lab, color=color)
    ax.set_xlabel("time (s)")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    if t_loc is not None:  # black dash-dot: red dotted is the roll disturbance's
        ax.axvline(t_loc, color=LOSS_OF_CONTROL_COLOR, linestyle="-.", linewidth=1.2,
                   label=f"loss of control, {t_loc:.1f} s")
    if len(series) > 1 or t_loc is not None:
        ax.legend(fontsize=8)


def euler_unwrapped_deg(q: np.ndarray) -> np.ndarray:
    """Euler angles 1-2-3 of each attitude quaternion, in degrees, unwrapped: a roll through 180 deg
    continues to 190 deg instead of jumping to -170 deg."""
    eul = np.array([euler123_from_quat(x) for x in q])
    return np.degrees(np.unwrap(eul, axis=0))


def plot_run(res, out_dir: Path, fmt: str = "png", label: str | None = None) -> list[Path]:
    """Write the standard set of figures for a run; return their paths. fmt: png, svg or pdf; label:
    what the run was, in every figure's title (default: the scenario)."""
    from .outcomes import loss_of_control

    if fmt not in PLOT_FORMATS:
        raise ValueError(f"unknown figure format {fmt!r}: use one of {', '.join(PLOT_FORMATS)}")
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    label = label or res.scenario
    t = res.time
    c = res.columns
    t_loc = loss_of_control(res)
    plt = pyplot()
    paths = []

    def save(fig, stem):
        paths.append(save_figure(fig, out_dir / f"{stem}.{fmt}", label))

    fig = plt.figure(figsize=(11, 5))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    ax.plot(c["vehicle.pos_pad_east"] / 6076.1, c["vehicle.pos_pad_north"] / 6076.1, c["vehicle.pos_pad_up"] / 1e3)
    ax.set_xlabel("east (nmi)")
    ax.set_ylabel("north (nmi)")
    ax.set_zlabel("up (kft)")
    ax.set_title("Trajectory, launch-pad frame (Fig. 2.6)")
    ax2 = fig.add_subplot(1, 2, 2)
    down = np.hypot(c["vehicle.pos_pad_east"], c["vehicle.pos_pad_north"])
    ax2.plot(down / 6076.1, c["vehicle.pos_pad_up"] / 1e3)
    ax2.set_xlabel("downrange (nmi)")
    ax2.set_ylabel("up (kft)")
    ax2.set_title("Trajectory in the pitch plane (Fig. 2.7)")
    ax2.grid(True, alpha=0.3)
    save(fig, "trajectory")

    fig, axs = plt.subplots(2, 2, figsize=(11, 7))
    panel(axs[0, 0], t, [(c["vehicle.altitude"] / 1e3, "altitude")], "altitude (kft)", "Altitude (Fig. 2.13)", t_loc)
    panel(axs[0, 1], t, [(c["vehicle.mach"], "Mach")], "Mach (-)", "Mach number (Fig. 2.14)", t_loc)
    panel(axs[1, 0], t, [(c["vehicle.qbar"], "Q")], "dynamic pressure (psf)", "Dynamic pressure", t_loc)
    panel(axs[1, 1], t, [(c["vehicle.v_rel"], "V_rel")], "relative speed (ft/s)", "Relative velocity (Fig. 2.12)",
          t_loc)
    save(fig, "envelope")

    # alpha and beta in flight only (dynamic pressure >= IN_FLIGHT_QBAR_PSF): on the pad the air speed is
    # the wind's and the angles mean nothing (the summary counts the same points)
    from .outcomes import in_flight
    flying = in_flight(res)
    fig, axs = plt.subplots(1, 2, figsize=(11, 4))
    panel(axs[0], t, [(np.where(flying, c["vehicle.alpha"] * DEG, np.nan), "alpha"),
                      (np.where(flying, c["vehicle.beta"] * DEG, np.nan), "beta")], "angle (deg)",
          "Angle of attack and sideslip, in flight (Fig. 2.16)", t_loc)
    qa = c["vehicle.qbar"] * np.hypot(c["vehicle.alpha"], c["vehicle.beta"]) * DEG
    panel(axs[1], t, [(qa, "Q alpha_total")], "Q alpha (psf deg)", "Bending load (Fig. 2.17)", t_loc)
    save(fig, "aero_angles")

    fig, axs = plt.subplots(1, 2, figsize=(11, 4))
    series = [(c["vehicle.delta_y"] * DEG, "delta_y (pitch)", "-", "tab:blue"),
              (c["vehicle.delta_z"] * DEG, "delta_z (yaw)", "-", "tab:orange")]
    if "controller.delta_y_cmd" in c:
        series += [(c["controller.delta_y_cmd"] * DEG, "delta_y command", "--", "tab:blue"),
                   (c["controller.delta_z_cmd"] * DEG, "delta_z command", "--", "tab:orange")]
    panel(axs[0], t, series, "gimbal angle (deg)", "Gimbal angles (Fig. 2.23)", t_loc)
    series = [(c["vehicle.T_rcs"] / 1e3, "net roll torque (RCS + disturbance)", "-", "tab:blue")]
    if "rcs.T_disturbance" in c:  # the RCS's own torque and the disturbance, drawn apart
        series += [((c["vehicle.T_rcs"] - c["rcs.T_disturbance"]) / 1e3, "RCS torque", "-", "tab:green"),
                   (c["rcs.T_disturbance"] / 1e3, "disturbance", ":", "tab:red")]
    # the command can be orders of magnitude above what the RCS delivers (it saturates at T_max): the
    # axis is sized to the torques on the vehicle, and the command's label says when it leaves it
    on_vehicle = max(float(np.max(np.abs(y))) for y, *_ in series) * 1.3 or 1.0
    if "controller.T_rcs_cmd" in c:
        cmd = c["controller.T_rcs_cmd"] / 1e3
        off = float(np.max(np.abs(cmd))) > on_vehicle
        series.append((cmd, "RCS command" + (" (leaves the axis)" if off else ""), "--", "tab:blue"))
    panel(axs[1], t, series, "roll torque (1000 ft lbf)", "RCS torque (Fig. 2.18)", t_loc)
    if "controller.T_rcs_cmd" in c and off:
        axs[1].set_ylim(-on_vehicle, on_vehicle)
    save(fig, "controls")

    fig, axs = plt.subplots(1, 2, figsize=(11, 4))
    panel(axs[0], t, [(c[f"vehicle.{n}"] * DEG, n) for n in ("p", "q", "r")], "body rate (deg/s)",
          "Angular velocity (Fig. 2.19)", t_loc)
    q = np.column_stack([c[f"vehicle.q{k}"] for k in (1, 2, 3, 4)])
    eul = euler_unwrapped_deg(q)
    panel(axs[1], t, [(eul[:, k], f"theta{k + 1}") for k in range(3)], "Euler angle, unwrapped (deg)",
          "Euler angles C1<-C2<-C3 (Fig. 2.20)", t_loc)
    save(fig, "rates_euler")

    fig, axs = plt.subplots(1, 2, figsize=(11, 4))
    colors = ("tab:blue", "tab:orange", "tab:green", "tab:red")
    panel(axs[0], t, [(c[f"vehicle.q{k}"], f"q{k}", "-", colors[k - 1]) for k in (1, 2, 3, 4)]
          + [(c[f"guidance.q{k}c"], f"q{k}c (command)", "--", colors[k - 1]) for k in (1, 2, 3, 4)],
          "quaternion (-)", "Attitude quaternion and command (Fig. 2.21)", t_loc)
    panel(axs[1], t, [(c[f"controller.q{k}e"], f"q{k}e") for k in (1, 2, 3)], "error quaternion (-)",
          "Attitude-error quaternion (Fig. 2.22)", t_loc)
    save(fig, "quaternions")

    fig, axs = plt.subplots(1, 3, figsize=(14, 4))
    panel(axs[0], t, [(c["vehicle.cg_x"], "cg station"), (c["vehicle.cg_x"] - c["vehicle.x_cp"], "cp station")],
          "station aft of top (ft)", "Centre of pressure and gravity (Fig. 2.10)", t_loc)
    panel(axs[1], t, [(c["vehicle.thrust"] / 1e6, "thrust")], "thrust (Mlbf)", "Thrust (Fig. B.11)", t_loc)
    panel(axs[2], t, [(c["vehicle.mass"] / 1e3, "mass")], "mass (1000 slug)", "Mass (Fig. B.10)", t_loc)
    save(fig, "mass_thrust")
    return paths
