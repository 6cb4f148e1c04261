"""Root loci (Figures 3.4, 3.9, 3.10), Bode data and margins of the pitch loop at t = 60 s.

The locus is the closed-loop poles of k * L(s) for a loop gain factor k from 0.01 to 10 about the
Table 4.1 gains (k = 1), found as the roots of den + k num: no plotting library's gain choice
decides what is shown.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from . import pitch_plane as pp

CASES = {
    "rigid": ("Figure 3.4", "rigid vehicle, PD", lambda: pp.loop_tf(pp.rigid_pitch_tf(), filters=False)),
    "flex_no_filters": ("Figure 3.9", "flexible vehicle, PD without NMP filters",
                        lambda: pp.loop_tf(pp.rigid_pitch_tf() + pp.flex_tf(pp.TABLE_3_1.Tc), filters=False)),
    "flex_nmp_filters": ("Figure 3.10", "flexible vehicle, PD with the NMP filters 3.42-3.43",
                         lambda: pp.loop_tf(pp.rigid_pitch_tf() + pp.flex_tf(pp.TABLE_3_1.Tc), filters=True)),
    # the loop every flight runs: the same filters and PD gains plus the pitch integral of 2.47b
    "flex_nmp_filters_flown": ("Figure 3.10, eq 2.47b", "flexible vehicle, the loop as flown (PD, NMP filters and "
                               "the pitch integral)",
                               lambda: pp.loop_tf(pp.rigid_pitch_tf() + pp.flex_tf(pp.TABLE_3_1.Tc), filters=True,
                                                  ki=pp.flown_pitch_integral_gain())),
}


def locus(loop, gains) -> np.ndarray:
    num = np.asarray(loop.num[0][0], dtype=float)
    den = np.asarray(loop.den[0][0], dtype=float)
    n = np.zeros(len(den))
    n[len(den) - len(num):] = num
    return np.array([np.sort_complex(np.roots(den + k * n)) for k in gains])


def analyze(out_dir: Path, op) -> list[Path]:
    """`aresi analyze loci`; op: the rigid vehicle's operating point at 60 s (linearize.OperatingPoint)."""
    import control as ct
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    gains = np.logspace(-2, 1, 400)
    summary, paths = {}, []
    for name, (fig_no, title, make) in CASES.items():
        loop = make()
        poles = locus(loop, gains)
        nominal = pp.closed_loop_poles(loop)
        ol = np.roots(np.asarray(loop.den[0][0], dtype=float))
        zeros = np.roots(np.trim_zeros(np.asarray(loop.num[0][0], dtype=float), "f"))
        paths.append(_locus_figure(plt, out_dir / f"rootlocus_{name}.png", poles, nominal, "k = 1 (Table 4.1 gains)",
                                   f"Root locus at t = 60 s: {title} ({fig_no})", (-8, 4), (-32, 32),
                                   open_loop=ol, zeros=zeros))
        w = np.logspace(-2, 2, 800)
        mag, phase, _ = ct.frequency_response(loop, w)
        fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
        a1.semilogx(w, 20 * np.log10(np.abs(mag)))
        a2.semilogx(w, np.degrees(np.unwrap(phase)))
        a1.set_ylabel("|L| (dB)")
        a2.set_ylabel("phase of L (deg)")
        a2.set_xlabel("frequency (rad/s)")
        a1.set_title(f"Open loop L(s) at t = 60 s: {title}", fontsize=10)
        for a in (a1, a2):
            a.grid(True, which="both", alpha=0.3)
        fig.tight_layout()
        p = out_dir / f"bode_{name}.png"
        fig.savefig(p, dpi=110)
        plt.close(fig)
        paths.append(p)
        unstable = nominal[nominal.real > 0]
        summary[name] = {"source": fig_no, "description": title,
                         "closed_loop_poles_k1": [[float(z.real), float(z.imag)] for z in nominal],
                         "unstable_poles_k1": [[float(z.real), float(z.imag)] for z in unstable],
                         "margins": pp.all_margins(loop),
                         "units": {"poles": "1/s (real, imaginary rad/s)", "gain_margins_db": "dB",
                                   "phase_margins_deg": "deg", "crossovers": "rad/s"}}
    summary.update(_table43(out_dir, plt, paths, op))
    p = out_dir / "loci.json"
    p.write_text(json.dumps(summary, indent=2) + "\n")
    paths.append(p)
    return paths


def _locus_figure(plt, path: Path, poles, nominal, nominal_label: str, title: str, xlim, ylim, open_loop=None,
                  zeros=None) -> Path:
    """One root-locus figure written to path (see draw_locus)."""
    fig, ax = plt.subplots(figsize=(7, 6))
    draw_locus(ax, poles, nominal, nominal_label, xlim, ylim, open_loop, zeros)
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def draw_locus(ax, poles, nominal, nominal_label: str, xlim, ylim, open_loop=None, zeros=None, locus_label=None):
    """A root locus on an axis: the locus over k = 0.01 to 10, the k = 1 poles, and the open-loop
    poles and zeros when given."""
    ax.plot(poles.real.ravel(), poles.imag.ravel(), ".", ms=1.5, color="tab:blue",
            label=locus_label or "locus, k = 0.01 to 10")
    ax.plot(nominal.real, nominal.imag, "s", mfc="none", color="tab:red", label=nominal_label)
    if open_loop is not None:
        ax.plot(open_loop.real, open_loop.imag, "x", color="k", label="open-loop poles")
    if zeros is not None:
        ax.plot(zeros.real, zeros.imag, "o", mfc="none", color="k", label="zeros")
    ax.axvline(0.0, color="0.5", lw=0.6)
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    ax.set_xlabel("real part (1/s)")
    ax.set_ylabel("imaginary part (rad/s)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="lower left")


def _table43(out_dir: Path, plt, paths: list, op) -> dict:
    """Figures 4.6-4.8 and 4.33: the roll-drift loci of Table 4.3 on E.7 (4.6 without aerodynamics),
    with the coefficients of our own rigid trajectory at 60 s."""
    from . import rolldrift as rd
    par = rd.table43_params_from(op)
    out = {}
    for gamma, figs in ((1.0, {1: "Figure 4.6", 2: "Figure 4.7", 3: "Figure 4.8"}), (4.0, {3: "Figure 4.33"})):
        res = rd.table43_loci(par, gamma=gamma)
        for case, fig_no in figs.items():
            r = res[case]
            aero = "with" if r["aero"] else "without"
            title = (f"Roll drift, Table 4.3 case {case}: theta1e = {r['theta1e_deg']:g} deg, {aero} aerodynamics"
                     f"{'' if gamma == 1 else f', gamma = {gamma:g}'} ({fig_no})")
            paths.append(_locus_figure(plt, out_dir / f"rootlocus_table43_case{case}{'' if gamma == 1 else '_gamma4'}.png",
                                       r["poles"], r["poles_k1"], "k = 1", title, (-2.0, 0.5), (-1.5, 1.5)))
            out[f"table43_case{case}{'' if gamma == 1 else '_gamma4'}"] = {
                "source": fig_no, "q1e": r["q1e"], "q4e": r["q4e"], "aerodynamics": r["aero"], "gamma": gamma,
                "closed_loop_poles_k1": [[float(z.real), float(z.imag)] for z in r["poles_k1"]],
                "max_real_part_k1": r["max_real_k1"], "stable_loop_gain_range": r["stable_gain_range"]}
    out["table43_coefficients"] = par
    out["table43_smallest_stabilising_gamma"] = {"case2_no_aero": rd.smallest_stabilising_gamma(par, 2),
                                                 "case3_aero": rd.smallest_stabilising_gamma(par, 3)}
    return out
