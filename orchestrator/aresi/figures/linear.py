"""Chapter 3: poles and zeros, root loci, impulse responses, the uncertainty models and mu, all at the
Table 3.1 point (t = 60 s) with the Table 4.1 gains."""

from __future__ import annotations

import control as ct
import numpy as np

from aresi_cosim.analysis import loci
from aresi_cosim.analysis import pitch_plane as pp
from aresi_cosim.analysis import robust as rb

from .registry import figure

GAINS = np.logspace(-2, 1, 400)
T31 = "Table 3.1 plant, Table 4.1 gains"


def _locus(fig, loop, xlim, ylim):
    ol = np.roots(np.asarray(loop.den[0][0], dtype=float))
    zeros = np.roots(np.trim_zeros(np.asarray(loop.num[0][0], dtype=float), "f"))
    loci.draw_locus(fig.add_subplot(1, 1, 1), loci.locus(loop, GAINS), pp.closed_loop_poles(loop),
                    "k = 1 (Table 4.1 gains)", xlim, ylim, ol, zeros)


def _plane(ax, xlim, ylim):
    ax.axvline(0.0, color="0.5", lw=0.6)
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    ax.set_xlabel("real part (1/s)")
    ax.set_ylabel("imaginary part (rad/s)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="lower left")


def _flex_plant():
    return pp.rigid_pitch_tf() + pp.flex_tf(pp.TABLE_3_1.Tc, "pitch")


@figure("3.8", "the poles and zeros of the flexible pitch transfer function 3.41 at 60 s (Table 3.1 plant, Tables "
                "3.2-3.3 modes; analysis.pitch_plane), beside those eq 3.41 prints", (8, 6))
def _f3_8(ctx, fig):
    g = _flex_plant()
    zeros, poles = ct.zeros(g), ct.poles(g)
    wide, near = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1, 1]})
    for a, (xl, yl) in ((wide, ((-22, 22), (-32, 32))), (near, ((-0.8, 0.8), (-0.4, 0.4)))):
        a.plot(np.real(poles), np.imag(poles), "x", color="tab:red", ms=9, mew=2, label="poles (ours)")
        a.plot(np.real(zeros), np.imag(zeros), "o", color="tab:blue", mfc="none", ms=9, mew=2, label="zeros (ours)")
        a.plot(np.real(pp.EQ_3_41_POLES), np.imag(pp.EQ_3_41_POLES), "+", color="k", ms=13, label="poles of eq 3.41")
        a.plot(np.real(pp.EQ_3_41_ZEROS), np.imag(pp.EQ_3_41_ZEROS), "s", color="k", mfc="none", ms=4,
               label="zeros of eq 3.41")
        _plane(a, xl, yl)
    wide.get_legend().remove()  # one legend serves both panels
    wide.set_title("all: the bending poles near 6, 14 and 27 rad/s, the NMP zero pairs", fontsize=9)
    near.set_title("near the origin: the rigid roots", fontsize=9)


@figure("3.3", "the rigid pitch transfer function 3.35 from Table 3.1 (analysis.pitch_plane.rigid_pitch_tf)", (7, 5))
def _f3_3(ctx, fig):
    g = pp.rigid_pitch_tf()
    p = np.roots(np.asarray(g.den[0][0], dtype=float))
    z = np.roots(np.trim_zeros(np.asarray(g.num[0][0], dtype=float), "f"))
    ax = fig.add_subplot(1, 1, 1)
    ax.plot(p.real, p.imag, "x", ms=9, color="k", label="poles " + ", ".join(f"{v.real:.4f}" for v in np.sort(p.real)))
    ax.plot(z.real, z.imag, "o", ms=9, mfc="none", color="k", label="zero " + ", ".join(f"{v.real:.4f}" for v in z))
    _plane(ax, (-1.0, 1.0), (-0.5, 0.5))


@figure("3.4", f"the rigid PD loop over the loop gain factor k ({T31}; analysis.loci)", (7, 6))
def _f3_4(ctx, fig):
    _locus(fig, loci.CASES["rigid"][2](), (-3, 1.5), (-3, 3))


@figure("3.9", f"the flexible loop 3.41 without the NMP filters ({T31}; analysis.loci)", (7, 6))
def _f3_9(ctx, fig):
    _locus(fig, loci.CASES["flex_no_filters"][2](), (-8, 4), (-32, 32))


@figure("3.10", f"the flexible loop with the NMP filters 3.42-3.43 ({T31}; analysis.loci)", (7, 6))
def _f3_10(ctx, fig):
    _locus(fig, loci.CASES["flex_nmp_filters"][2](), (-8, 4), (-32, 32))


def _impulse(fig, k, ylabel):
    """Above, both responses on the filtered one's scale, the unfiltered drawn until it leaves that
    scale (never clipped into a square wave); below, the unfiltered response's growth over the whole
    time, on a symmetric log scale."""
    t, resp = pp.impulse_responses(_flex_plant(), t_end=10.0)
    top, low = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [3, 2]})
    good, bad = resp["with_filters"][k], resp["without_filters"][k]
    lim = 5 * np.max(np.abs(good))
    out = np.flatnonzero(np.abs(bad) > lim)
    shown = bad.copy()
    if len(out):
        shown[out[0] + 1:] = np.nan
        top.plot(t[out[0]], bad[out[0]], "x", color="tab:blue")
        top.annotate(f"leaves the scale at t = {t[out[0]]:.2f} s", (t[out[0]], bad[out[0]]), fontsize=7,
                     xytext=(6, 0), textcoords="offset points", va="center")
    top.plot(t, shown, "--", color="tab:blue", label="without the filters (unstable)")
    top.plot(t, good, color="tab:orange", label="with the NMP filters")
    top.set_ylim(-1.1 * lim, 1.1 * lim)
    top.set_ylabel(ylabel)
    top.grid(True, alpha=0.3)
    top.legend(fontsize=8)
    low.semilogy(t, np.abs(bad), "--", color="tab:blue", lw=0.9, label="without the filters: its size, growing")
    low.axhline(lim, color="0.5", ls=":", lw=0.8, label="the scale above")
    low.set_ylim(max(1e-3 * lim, float(np.min(np.abs(bad[1:])) + 1e-300)), 2 * float(np.max(np.abs(bad))))
    low.set_ylabel("|" + ylabel.split(" (")[0].split()[-1] + "| (deg)")
    low.set_xlabel("time (s)")
    low.grid(True, alpha=0.3)
    low.legend(fontsize=8)


@figure("3.11", f"closed-loop response to a 1 deg s gimbal impulse, flexible plant 3.41 ({T31})")
def _f3_11(ctx, fig):
    _impulse(fig, 0, "pitch attitude theta (deg)")


@figure("3.12", f"closed-loop response to a 1 deg s gimbal impulse, flexible plant 3.41 ({T31})")
def _f3_12(ctx, fig):
    _impulse(fig, 1, "pitch gimbal angle delta (deg)")


@figure("3.16", "the rigid plant 3.12-3.15 at Table 3.1 and 50 samples of the Table 3.4 dispersions "
                "(analysis.robust.samples, seed 0)", (8, 6))
def _f3_16(ctx, fig):
    w = np.geomspace(1e-3, 100.0, 500)
    a1, a2 = fig.subplots(2, 1, sharex=True)
    for f in rb.samples():
        g = rb.rigid_response(rb.dispersed(pp.TABLE_3_1, f), 1j * w)
        a1.semilogx(w, 20 * np.log10(np.abs(g)), color="0.75", lw=0.5)
        a2.semilogx(w, np.degrees(np.unwrap(np.angle(g))), color="0.75", lw=0.5)
    g = rb.rigid_response(pp.TABLE_3_1, 1j * w)
    a1.semilogx(w, 20 * np.log10(np.abs(g)), color="k", label="nominal (Table 3.1)")
    a2.semilogx(w, np.degrees(np.unwrap(np.angle(g))), color="k")
    a1.set_ylabel("|theta / delta| (dB)")
    a2.set_ylabel("phase (deg)")
    a2.set_xlabel("frequency (rad/s)")
    a1.legend(fontsize=8)
    for a in (a1, a2):
        a.grid(True, which="both", lw=0.3)


@figure("3.17", "the relative errors |G_k/G - 1| of the 50 dispersed rigid plants, their envelope and |W_I| of 3.45, "
                "shaded where it lies below the envelope (analysis.robust)",
        disagrees="the dissertation draws |W_I| above every sample; with Table 3.4's ranges the printed weight 3.45 "
                  "lies below the envelope over much of the band (aresi validate: weight_covers_samples_3_17)")
def _f3_17(ctx, fig):
    w = np.geomspace(1e-3, 100.0, 400)
    errs = rb.relative_errors(w)
    ax = fig.add_subplot(1, 1, 1)
    ax.loglog(w, errs.T, color="0.75", lw=0.5)
    ax.loglog(w, errs.max(axis=0), color="k", label="envelope of the 50 samples")
    wi = np.abs(rb.w_i_printed(1j * w))
    env = errs.max(axis=0)
    ax.loglog(w, wi, color="tab:red", label="|W_I| of 3.45")
    # where the printed weight does not cover the samples (aresi validate: weight_covers_samples_3_17)
    ax.fill_between(w, wi, env, where=wi < env, color="tab:red", alpha=0.15, label="|W_I| below the envelope")
    ax.set_xlabel("frequency (rad/s)")
    ax.set_ylabel("relative plant error (-)")
    ax.grid(True, which="both", lw=0.3)
    ax.legend(fontsize=8)


@figure("3.19", "G_flex of 3.39 (three pitch modes, Table 3.1 thrust) with each bending frequency drawn uniformly "
                "within +-10 % (40 samples, seed 0), and the models with all three at -10 % and +10 %", (8, 6))
def _f3_19(ctx, fig):
    w = np.geomspace(1.0, 100.0, 800)
    rng = np.random.default_rng(0)
    a1, a2 = fig.subplots(2, 1, sharex=True)

    def draw(scale, **kw):
        g = np.asarray(ct.frequency_response(pp.flex_tf(pp.TABLE_3_1.Tc, "pitch", omega_scale=scale), w).complex)
        a1.semilogx(w, 20 * np.log10(np.abs(g)), **kw)
        a2.semilogx(w, np.degrees(np.unwrap(np.angle(g))), **kw)
    for _ in range(40):
        draw(tuple(1.0 + 0.1 * rng.uniform(-1, 1, 3)), color="0.75", lw=0.5)
    draw((1.0, 1.0, 1.0), color="k", label="nominal frequencies")
    draw((0.9, 0.9, 0.9), color="tab:blue", ls="--", label="all -10 %")
    draw((1.1, 1.1, 1.1), color="tab:red", ls="--", label="all +10 %")
    a1.set_ylabel("|G_flex| (dB)")
    a2.set_ylabel("phase (deg)")
    a2.set_xlabel("frequency (rad/s)")
    a1.legend(fontsize=8)
    for a in (a1, a2):
        a.grid(True, which="both", lw=0.3)


@figure("3.21", "mixed mu of the PD loop with the NMP filters (W_I of 3.45 complex, bending frequencies +-10 % "
                "real, 3.44-3.53): upper bound by SLICOT AB13MD, lower bound by a destabilising Delta (analysis.robust)",
        disagrees="the dissertation's peak is 0.8858, below 1 (robustly stable); both bounds drawn here peak above 1 "
                  "at the bending peak near 21.9 rad/s (aresi validate: mu_peak)")
def _f3_21(ctx, fig):
    m = ctx.mu
    ax = fig.add_subplot(1, 1, 1)
    ax.semilogx(m["w"], m["upper"], color="tab:blue", label=f"upper bound, peak {m['peak_upper']:.4f} at "
                                                            f"{m['w_peak_upper']:.2f} rad/s")
    ax.semilogx(m["w"], m["lower"], "--", color="tab:orange", label="lower bound")
    ax.axhline(1.0, color="k", lw=0.7)
    ax.axhline(rb.MU_REFERENCE, color="tab:red", lw=0.7, ls="-.", label=f"the reference's peak {rb.MU_REFERENCE}")
    ax.set_xlabel("frequency (rad/s)")
    ax.set_ylabel("mu (-)")
    ax.grid(True, which="both", lw=0.3)
    ax.legend(fontsize=8)
