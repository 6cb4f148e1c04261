"""PNG plots of a run, like the dissertation's Figures 2.6-2.23. Every axis carries its unit."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from components.common.quaternion import euler123_from_quat  # noqa: E402

DEG = 180.0 / math.pi
# the figures plot_run writes (a new run into a folder replaces all of them)
PLOT_NAMES = ("trajectory.png", "envelope.png", "aero_angles.png", "controls.png", "rates_euler.png",
              "quaternions.png", "mass_thrust.png")


def save_figure(fig, path: Path) -> Path:
    """Lay out, write at 110 dpi and close a figure; the path written."""
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _panel(ax, t, series, ylabel, title):
    for y, lab in series:
        ax.plot(t, y, label=lab)
    ax.set_xlabel("time (s)")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    if len(series) > 1:
        ax.legend(fontsize=8)


def plot_run(res, out_dir: Path) -> list[Path]:
    """Write the standard set of figures for a run; return their paths."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    t = res.time
    c = res.columns
    paths = []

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
    paths.append(save_figure(fig, out_dir / "trajectory.png"))

    fig, axs = plt.subplots(2, 2, figsize=(11, 7))
    _panel(axs[0, 0], t, [(c["vehicle.altitude"] / 1e3, "altitude")], "altitude (kft)", "Altitude (Fig. 2.13)")
    _panel(axs[0, 1], t, [(c["vehicle.mach"], "Mach")], "Mach (-)", "Mach number (Fig. 2.14)")
    _panel(axs[1, 0], t, [(c["vehicle.qbar"], "Q")], "dynamic pressure (psf)", "Dynamic pressure")
    _panel(axs[1, 1], t, [(c["vehicle.v_rel"], "V_rel")], "relative speed (ft/s)", "Relative velocity (Fig. 2.12)")
    paths.append(save_figure(fig, out_dir / "envelope.png"))

    fig, axs = plt.subplots(1, 2, figsize=(11, 4))
    _panel(axs[0], t, [(c["vehicle.alpha"] * DEG, "alpha"), (c["vehicle.beta"] * DEG, "beta")], "angle (deg)",
           "Angle of attack and sideslip (Fig. 2.16)")
    qa = c["vehicle.qbar"] * np.hypot(c["vehicle.alpha"], c["vehicle.beta"]) * DEG
    _panel(axs[1], t, [(qa, "Q alpha_total")], "Q alpha (psf deg)", "Bending load (Fig. 2.17)")
    paths.append(save_figure(fig, out_dir / "aero_angles.png"))

    fig, axs = plt.subplots(1, 2, figsize=(11, 4))
    _panel(axs[0], t, [(c["vehicle.delta_y"] * DEG, "delta_y (pitch)"), (c["vehicle.delta_z"] * DEG, "delta_z (yaw)")],
           "gimbal angle (deg)", "Gimbal angles (Fig. 2.23)")
    _panel(axs[1], t, [(c["vehicle.T_rcs"] / 1e3, "T_rcs")], "roll torque (1000 ft lbf)", "RCS torque (Fig. 2.18)")
    paths.append(save_figure(fig, out_dir / "controls.png"))

    fig, axs = plt.subplots(1, 2, figsize=(11, 4))
    _panel(axs[0], t, [(c[f"vehicle.{n}"] * DEG, n) for n in ("p", "q", "r")], "body rate (deg/s)",
           "Angular velocity (Fig. 2.19)")
    q = np.column_stack([c[f"vehicle.q{k}"] for k in (1, 2, 3, 4)])
    eul = np.array([euler123_from_quat(x) for x in q]) * DEG
    _panel(axs[1], t, [(eul[:, k], f"theta{k + 1}") for k in range(3)], "Euler angle (deg)",
           "Euler angles C1<-C2<-C3 (Fig. 2.20)")
    paths.append(save_figure(fig, out_dir / "rates_euler.png"))

    fig, axs = plt.subplots(1, 2, figsize=(11, 4))
    _panel(axs[0], t, [(c[f"vehicle.q{k}"], f"q{k}") for k in (1, 2, 3, 4)]
           + [(c[f"guidance.q{k}c"], f"q{k}c") for k in (1, 2, 3, 4)], "quaternion (-)",
           "Attitude quaternion and command (Fig. 2.21)")
    _panel(axs[1], t, [(c[f"controller.q{k}e"], f"q{k}e") for k in (1, 2, 3)], "error quaternion (-)",
           "Attitude-error quaternion (Fig. 2.22)")
    paths.append(save_figure(fig, out_dir / "quaternions.png"))

    fig, axs = plt.subplots(1, 2, figsize=(11, 4))
    _panel(axs[0], t, [(c["vehicle.cg_x"], "cg station"), (c["vehicle.cg_x"] - c["vehicle.x_cp"], "cp station")],
           "station aft of top (ft)", "Centre of pressure and gravity (Fig. 2.10)")
    _panel(axs[1], t, [(c["vehicle.thrust"] / 1e6, "thrust"), (c["vehicle.mass"] / 1e4, "mass (10^4 slug)")],
           "thrust (Mlbf), mass (10^4 slug)", "Thrust and mass (Figs. B.10-B.11)")
    paths.append(save_figure(fig, out_dir / "mass_thrust.png"))
    return paths
