"""Figures of the linear analyses. Every axis carries its unit."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .pitch_plane import TABLE_3_1, flex_tf, impulse_responses, rigid_pitch_tf  # noqa: E402


def plot_impulse_responses(out_dir: Path) -> list[Path]:
    """Figures 3.11-3.12: closed-loop impulse responses of pitch attitude and gimbal angle (deg) of
    the flexible vehicle at t = 60 s, with and without the NMP filters."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    plant = rigid_pitch_tf() + flex_tf(TABLE_3_1.Tc, "pitch")
    t, resp = impulse_responses(plant, t_end=10.0)
    paths = []
    for k, (name, label, fig_no) in enumerate((("impulse_theta.png", "pitch attitude theta (deg)", "3.11"),
                                               ("impulse_delta.png", "pitch gimbal angle delta (deg)", "3.12"))):
        fig, ax = plt.subplots(figsize=(8, 4))
        for key, style in (("without_filters", "--"), ("with_filters", "-")):
            # a 1 deg s impulse at the gimbal input: the per-rad response, read in degrees
            y = resp[key][k]
            lim = 5 * np.max(np.abs(resp["with_filters"][k]))
            ax.plot(t, np.clip(y, -lim, lim), style, label=key.replace("_", " "))
        ax.set_xlabel("time (s)")
        ax.set_ylabel(label)
        ax.set_title(f"Response to a 1 deg s gimbal impulse, flexible Ares-I at t = 60 s (Fig. {fig_no})\n"
                     "the unfiltered loop is unstable; its curve is clipped", fontsize=10)
        ax.grid(True, alpha=0.3)
        ax.legend()
        fig.tight_layout()
        p = out_dir / name
        fig.savefig(p, dpi=110)
        plt.close(fig)
        paths.append(p)
    return paths
