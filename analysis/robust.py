"""Robust stability of the pitch loop with the NMP filters (section 3.6, 3.44-3.53).

The uncertain plant is
    G_p(s) = G_rigid(s) (1 + W_I(s) Delta_I) + sum_i G_i(s) / (1 + G_i(s) W_i(s) Delta_i),
Delta_I complex (|Delta_I| <= 1), Delta_1..3 real in [-1, 1] (the +-10 % bending frequencies, 3.46-3.50),
with the loop closed by u = -K y, K(s) = (Kp + Kd s) F1(s) F3(s) (Table 4.1 gains, 3.42-3.43).

The M-Delta interconnection (Figure 3.14), w = Delta z, written out:
    y   = G_rigid (u + w_I) + sum_i y_i,   y_i = G_i (u - w_i),   u = -K y
    z_I = W_I u,                           z_i = W_i y_i
With S = 1 / (1 + K G) and G = G_rigid + sum G_i, eliminating u and y gives, at each frequency,
    z_I = -W_I K S (G_rigid w_I - sum_j G_j w_j)
    z_i =  W_i G_i (-K S (G_rigid w_I - sum_j G_j w_j) - w_i)
which is M(jw) (4 x 4). mu_Delta(M) is bounded above by SLICOT AB13MD (through slycot; the
Fan-Tits-Doyle bound for mixed real/complex blocks) and below by a destabilising Delta found by
search (`mu_lower`): any admissible Delta with det(I - k M Delta) = 0 proves mu >= 1/k.

W_I is fitted here from 50 samples of the Table 3.4 dispersions (`fit_w_i`), as the reference fitted
3.45 with the Robust Control Toolbox; the mu analysis can run with either. W_i follows 3.49 with
the squared nominal frequency in its constant term (DESIGN.md: only then are 3.51a-c reproduced).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .pitch_plane import TABLE_3_1, TABLE_4_1_GAINS, PitchParameters, bending_modes

R_OMEGA = 0.10  # +-10 % bending frequency (3.46, section 3.6.2)
TABLE_3_4 = {"Iy": 0.05, "Tc": 0.05, "CNa": 0.06, "xcg": 0.10, "xcp": 0.10}  # relative, uniform
# 3.45 as printed: gain, zeros, poles (the quadratic factors as coefficient pairs)
W_I_PRINTED = (0.11745, [9.741, 0.5113, 0.01471], (2.52, 3.645), [9.463, 0.2936, 0.04434], (2.837, 3.447))
MU_REFERENCE = 0.8858


def rigid_response(p: PitchParameters, s: np.ndarray) -> np.ndarray:
    """theta/delta of 3.12-3.15 at complex frequencies s."""
    a = p.N_alpha / (p.m * p.V)
    num = p.M_delta * (s + a) + p.M_alpha * p.Tc / (p.m * p.V)
    den = s**3 + a * s**2 - p.M_alpha * s + p.M_alpha * p.F_minus_D_over_m / p.V
    return num / den


def dispersed(p: PitchParameters, f: dict) -> PitchParameters:
    """Table 3.1 with the Table 3.4 parameters scaled by the factors f (1 = nominal): M_alpha = x_cp
    N_alpha / Iy (3.7), M_delta = x_cg Tc / Iy (3.8), N_alpha in proportion to C_N_alpha (3.9); the
    whole thrust is gimballed, so F - D moves with Tc."""
    return replace(p, Tc=p.Tc * f["Tc"], N_alpha=p.N_alpha * f["CNa"],
                   M_alpha=p.M_alpha * f["xcp"] * f["CNa"] / f["Iy"],
                   M_delta=p.M_delta * f["xcg"] * f["Tc"] / f["Iy"],
                   F_minus_D_over_m=p.F_minus_D_over_m + p.Tc * (f["Tc"] - 1.0) / p.m)


def samples(n: int = 50, seed: int = 0) -> list[dict]:
    rng = np.random.default_rng(seed)
    return [{k: 1.0 + r * rng.uniform(-1.0, 1.0) for k, r in TABLE_3_4.items()} for _ in range(n)]


def relative_errors(w: np.ndarray, n: int = 50, seed: int = 0, p: PitchParameters = TABLE_3_1) -> np.ndarray:
    """|G_k(jw) / G(jw) - 1| for each of n dispersed plants (n x len(w))."""
    s = 1j * w
    g0 = rigid_response(p, s)
    return np.array([np.abs(rigid_response(dispersed(p, f), s) / g0 - 1.0) for f in samples(n, seed)])


def w_i_printed(s):
    k, z, (qz1, qz0), poles, (qp1, qp0) = W_I_PRINTED
    num = k * np.prod([s + zi for zi in z], axis=0) * (s**2 + qz1 * s + qz0)
    den = np.prod([s + pi for pi in poles], axis=0) * (s**2 + qp1 * s + qp0)
    return num / den


@dataclass(frozen=True)
class WeightFit:
    gain: float
    zeros: tuple  # real, negative of each: W = gain prod (s + z) / prod (s + p)
    poles: tuple

    def __call__(self, s):
        s = np.asarray(s)
        return self.gain * np.prod([s + z for z in self.zeros], axis=0) / np.prod([s + p for p in self.poles], axis=0)


def fit_w_i(w: np.ndarray, envelope: np.ndarray, order: int = 3) -> WeightFit:
    """A stable, minimum-phase W_I of the given order whose magnitude covers the envelope at every
    grid frequency and follows it as closely as least squares on the log magnitude allows."""
    from scipy.optimize import least_squares

    target = np.log(envelope)
    lw = np.log(w)
    # start: poles and zeros spread over the grid, zeros a little above the poles
    x0 = np.concatenate([np.linspace(lw[0] + 1, lw[-1] - 1, order) + 0.3, np.linspace(lw[0] + 1, lw[-1] - 1, order),
                         [target.mean()]])

    def model(x):
        z, p, lg = np.exp(x[:order]), np.exp(x[order:2 * order]), x[-1]
        s = 1j * w
        return lg + np.sum([np.log(np.abs(s + zi)) for zi in z], axis=0) - \
            np.sum([np.log(np.abs(s + pi)) for pi in p], axis=0)

    sol = least_squares(lambda x: model(x) - target, x0, method="lm")
    z, p = np.exp(sol.x[:order]), np.exp(sol.x[order:2 * order])
    lift = float(np.max(target - model(sol.x)))  # raise the gain until it covers every point
    return WeightFit(float(math.exp(sol.x[-1] + max(lift, 0.0))), tuple(sorted(z)), tuple(sorted(p)))


def bending_weights(thrust: float = TABLE_3_1.Tc, r: float = R_OMEGA):
    """(G_i response function, W_i coefficients (s, 1)) of the three pitch modes, 3.47-3.49."""
    freq, phi, psi, zeta = bending_modes("pitch")
    out = []
    for wi, ph, ps in zip(freq, phi, psi):
        gain = ps * ph * thrust
        w1 = 2 * zeta * wi * r / gain
        w0 = wi**2 * (2 * r + r * r) / gain
        out.append((gain, float(wi), float(zeta), (float(w1), float(w0))))
    return out


def interconnection(w: np.ndarray, w_i=w_i_printed, gains=TABLE_4_1_GAINS, loop_scale: float = 1.0,
                    p: PitchParameters = TABLE_3_1, ki: float = 0.0) -> np.ndarray:
    """M(jw) for every frequency (len(w) x 4 x 4), block order (Delta_I, Delta_1, Delta_2, Delta_3).
    ki: the pitch integral gain (0: the dissertation's PD law; the flights run 0.1 /s)."""
    from .pitch_plane import NMP_FILTERS
    s = 1j * np.asarray(w, dtype=float)
    kp, kd = gains
    k = loop_scale * (kp + kd * s + ki / s)
    for sec in NMP_FILTERS:
        k = k * sec.k * (s**2 + sec.b1 * s + sec.b0) / (s**2 + sec.a1 * s + sec.a0)
    gr = rigid_response(p, s)
    modes = bending_weights(p.Tc)
    gi = [g / (s**2 + 2 * z * wi * s + wi**2) for g, wi, z, _ in modes]
    wi_ = [c1 * s + c0 for *_, (c1, c0) in modes]
    sens = 1.0 / (1.0 + k * (gr + sum(gi)))
    wI = w_i(s)
    n = len(s)
    m = np.zeros((n, 4, 4), dtype=complex)
    # column j: the response to w_j; "drive" is G_rigid w_I - sum G_j w_j for a unit w_j
    drives = [gr] + [-g for g in gi]
    for j, drive in enumerate(drives):
        u = -k * sens * drive
        m[:, 0, j] = wI * u
        for i in range(3):
            m[:, i + 1, j] = wi_[i] * gi[i] * (u - (1.0 if j == i + 1 else 0.0))
    return m


def mu_upper(m: np.ndarray) -> np.ndarray:
    """AB13MD upper bound of mixed mu at each frequency (Delta_I complex, Delta_1..3 real)."""
    from slycot import ab13md
    nblock, itype = np.array([1, 1, 1, 1]), np.array([2, 1, 1, 1])
    # No warm start from the neighbouring frequency: slycot 0.7.1's AB13MD with a previous x ran for
    # minutes at a frequency a cold call takes 5 ms over.
    out = np.empty(len(m))
    for k, mk in enumerate(m):
        out[k] = ab13md(mk, nblock, itype)[0]
    return out


def _first_roots(kk: np.ndarray, g, gk: np.ndarray) -> np.ndarray:
    """For each row of gk (g sampled on the grid kk): the smallest k where g goes from negative to
    non-negative, bisected to the upper end of a 1e-10 bracket (so 1/k stays a lower bound); NaN where
    it never does. g(k, rows) evaluates g at k (one value per row) for the given rows; every row is
    bisected alongside the others, each with its own bracket."""
    up = (gk[:, :-1] < 0) & (gk[:, 1:] >= 0)
    found = up.any(axis=1)
    idx = np.argmax(up, axis=1)
    lo, hi = kk[idx].astype(float), kk[np.minimum(idx + 1, len(kk) - 1)].astype(float)
    hi[~found] = np.nan
    active = found & (hi - lo > 1e-10 * hi)
    while active.any():
        rows = np.flatnonzero(active)
        mid = 0.5 * (lo[rows] + hi[rows])
        neg = g(mid, rows) < 0
        lo[rows[neg]] = mid[neg]
        hi[rows[~neg]] = mid[~neg]
        active[rows] = hi[rows] - lo[rows] > 1e-10 * hi[rows]
    return hi


def _grid_signs(md: np.ndarray, b: np.ndarray, kk: np.ndarray, guard: float = 1e-6) -> np.ndarray:
    """k |h(k)| - 1 on the grid kk for each matrix of md (n x 4 x 4), h(k) = e1' (I - k md)^-1 b, good
    for its sign, which is all `_first_roots` reads of it.

    With md = V diag(lam) V^-1, h(k) = sum_i c_i / (1 - k lam_i), c = (e1' V) * (V^-1 b): four terms a
    grid point instead of a 4 x 4 solve (the solves at 600 points were most of a mu analysis). Its
    rounding differs from the solve's, so every point where the value is within `guard` of zero
    relative to the size of its terms, or whose V is ill-conditioned, is solved exactly as before: the
    signs, and so the bounds, are the solve's at every point.
    """
    lam, v = np.linalg.eig(md)
    c = v[:, 0, :] * np.linalg.solve(v, b[..., None])[..., 0]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        terms = c[:, None, :] / (1.0 - kk[None, :, None] * lam[:, None, :])
        g = kk * np.abs(terms.sum(axis=-1)) - 1.0
        scale = 1.0 + kk * np.abs(terms).sum(axis=-1)
        sure = np.isfinite(g) & np.isfinite(scale) & (np.abs(g) > guard * scale)
    sure &= (np.linalg.cond(v) < 1e6)[:, None]
    rows, cols = np.nonzero(~sure)
    if rows.size:
        a = np.eye(4) - kk[cols][:, None, None] * md[rows]
        g[rows, cols] = kk[cols] * np.abs(np.linalg.solve(a, b[rows][..., None])[:, 0, 0]) - 1.0
    return g


# The lower bound searches every frequency at once: per vertex, one eigen-decomposition for the gain
# grid's signs (_grid_signs) and one batched solve per bisection step, instead of a loop over
# frequencies (12 ms a frequency, most of a mu analysis). numpy's batched solve and eigvals call
# LAPACK on each matrix as a single call does, so the bounds are the same to the last bit.
def mu_lower_many(m: np.ndarray, reals=(-1.0, 1.0), k_grid: np.ndarray | None = None, return_delta: bool = False,
                  chunk: int = 64):
    """A lower bound of mixed mu for each matrix of m (n x 4 x 4): the largest 1/k over the searched Delta.

    For real deltas d (each in `reals`) and |Delta_I| = 1 with a free phase, det(I - k M Delta) = 0
    either at a real eigenvalue of M D_r (k = 1/lambda), or, since the complex block is rank one,
    where k |h(k)| = 1 with h(k) = e1' (I - k M D_r)^-1 M e1: then Delta_I = 1 / (k h(k)) makes the
    determinant vanish. Every Delta found has largest singular value 1, so mu >= 1/k.
    With return_delta, also the Deltas (n x 4 x 4) that attain the bounds (a zero matrix where none
    was found).
    """
    if k_grid is None:
        # fine enough not to step over the first root where k|h(k)| touches 1 in a narrow dip
        # (200 points lost 0.7 % of the peak); the root is then bisected
        k_grid = np.geomspace(0.05, 50.0, 600)
    m = np.asarray(m)
    best, deltas = np.zeros(len(m)), np.zeros((len(m), 4, 4), dtype=complex)
    for c0 in range(0, len(m), chunk):
        mc = m[c0:c0 + chunk]
        b = mc[:, :, 0]
        bc, dc = best[c0:c0 + chunk], deltas[c0:c0 + chunk]
        for d1 in reals:
            for d2 in reals:
                for d3 in reals:
                    md = mc @ np.diag([0.0, d1, d2, d3])
                    lam = np.linalg.eigvals(md)
                    real_pos = (np.abs(lam.imag) < 1e-9 * np.maximum(1.0, np.abs(lam))) & (lam.real > 0)
                    top = np.where(real_pos, lam.real, -np.inf).max(axis=1)
                    better = real_pos.any(axis=1) & (top > bc)
                    bc[better] = top[better]
                    dc[better] = np.diag([0j, d1, d2, d3])  # the complex block plays no part here

                    def g(k, rows, md=md):
                        return k * np.abs(np.linalg.solve(np.eye(4) - k[:, None, None] * md[rows],
                                                          b[rows][..., None])[:, 0, 0]) - 1.0
                    kroot = _first_roots(k_grid, g, _grid_signs(md, b, k_grid))
                    with np.errstate(invalid="ignore"):
                        better = np.isfinite(kroot) & (1.0 / kroot > bc)
                    for i in np.flatnonzero(better):
                        bc[i] = 1.0 / kroot[i]
                        hk = np.linalg.solve(np.eye(4) - kroot[i] * md[i], b[i])[0]
                        di = 1.0 / (kroot[i] * hk)
                        dc[i] = np.diag([di / abs(di), d1, d2, d3])
    return (best, deltas) if return_delta else best


def mu_lower(mk: np.ndarray, reals=(-1.0, 1.0), k_grid: np.ndarray | None = None, return_delta: bool = False):
    """mu_lower_many for one matrix; with return_delta, the Delta that attains the bound (None if none
    was found)."""
    best, deltas = mu_lower_many(np.asarray(mk)[None], reals, k_grid, return_delta=True)
    if return_delta:
        return float(best[0]), (deltas[0] if best[0] > 0 else None)
    return float(best[0])


def mu_analysis(w: np.ndarray | None = None, w_i=w_i_printed, loop_scale: float = 1.0, refine: int = 30,
                peaks: int = 4, ki: float = 0.0) -> dict:
    """Upper and lower bounds over a log grid (0.01-100 rad/s), refined with finer linear grids around
    the `peaks` highest local maxima of the upper bound; the lower bound is searched at the vertices
    everywhere and at interior real values at the `refine` highest points."""
    if w is None:
        w = np.geomspace(0.01, 100.0, 3000)
    m = interconnection(w, w_i, loop_scale=loop_scale, ki=ki)
    up = mu_upper(m)
    # The mixed bound is peaky (a real-parameter peak can be 0.01 rad/s wide): refine around each of
    # the highest local maxima of the grid, not only the highest point, so that a coarse grid that
    # samples the flank of the true peak still finds it.
    inner = np.arange(1, len(w) - 1)
    local = inner[(up[1:-1] >= up[:-2]) & (up[1:-1] >= up[2:])]
    tops = local[np.argsort(up[local])[-peaks:]] if len(local) else [int(np.argmax(up))]
    extra_w, extra_up = [], []
    for k in tops:
        wf = np.linspace(w[max(k - 3, 0)], w[min(k + 3, len(w) - 1)], 400 // len(tops) + 50)
        extra_w.append(wf)
        extra_up.append(mu_upper(interconnection(wf, w_i, loop_scale=loop_scale, ki=ki)))
    w_all = np.concatenate([w, *extra_w])
    up_all = np.concatenate([up, *extra_up])
    order = np.argsort(w_all)
    w_all, up_all = w_all[order], up_all[order]
    # then 400 points between the neighbours of the highest point found
    k = int(np.argmax(up_all))
    wf = np.linspace(w_all[max(k - 2, 0)], w_all[min(k + 2, len(w_all) - 1)], 400)
    w_all = np.concatenate([w_all, wf])
    up_all = np.concatenate([up_all, mu_upper(interconnection(wf, w_i, loop_scale=loop_scale, ki=ki))])
    order = np.argsort(w_all)
    w_all, up_all = w_all[order], up_all[order]
    m_all = interconnection(w_all, w_i, loop_scale=loop_scale, ki=ki)
    low = mu_lower_many(m_all)
    near = np.argsort(up_all)[-refine:]
    low[near] = np.maximum(low[near], mu_lower_many(m_all[near], reals=np.linspace(-1.0, 1.0, 5)))
    kp = int(np.argmax(up_all))
    kl = int(np.argmax(low))
    return {"w": w_all, "upper": up_all, "lower": low, "peak_upper": float(up_all[kp]), "w_peak_upper": float(w_all[kp]),
            "peak_lower": float(low[kl]), "w_peak_lower": float(w_all[kl])}


def weight_coverage(w: np.ndarray | None = None, n: int = 50, seed: int = 0, w_i=w_i_printed) -> dict:
    """Whether |W_I(jw)| covers the relative errors of n dispersed rigid plants (Table 3.4), as a
    multiplicative weight must: the share of grid frequencies where it lies below their envelope, the
    smallest ratio of the two and where, and both near DC."""
    w = np.geomspace(0.01, 100.0, 400) if w is None else np.asarray(w, float)
    env = relative_errors(w, n, seed).max(axis=0)
    mag = np.abs(w_i(1j * w))
    ratio = mag / env
    k = int(np.argmin(ratio))
    dc_w = np.array([1e-4])
    return {"fraction_below": float(np.mean(mag < env)), "worst_ratio": float(ratio[k]), "w_worst_rad_s": float(w[k]),
            "w_i_dc": float(np.abs(w_i(1j * dc_w))[0]), "envelope_dc": float(relative_errors(dc_w, n, seed).max()),
            "samples": n, "seed": seed}


def coarse_grid_peaks(sizes=(50, 100, 150, 200), w_lo: float = 0.01, w_hi: float = 100.0, ki: float = 0.0) -> dict:
    """{points: (peak, frequency in rad/s)} of the upper bound read off plain log grids over
    w_lo-w_hi, with no refinement: what a study on such a grid would have reported as the peak."""
    out = {}
    for n in sizes:
        w = np.geomspace(w_lo, w_hi, int(n))
        up = mu_upper(interconnection(w, ki=ki))
        k = int(np.argmax(up))
        out[int(n)] = (float(up[k]), float(w[k]))
    return out


def band_above(w: np.ndarray, values: np.ndarray, level: float) -> float:
    """The total width (rad/s) of the frequencies where a sampled curve lies above `level`, the
    crossings placed by linear interpolation between samples."""
    order = np.argsort(w)
    w, v = np.asarray(w, float)[order], np.asarray(values, float)[order]
    width = 0.0
    for k in range(len(w) - 1):
        a, b = v[k] - level, v[k + 1] - level
        dw = w[k + 1] - w[k]
        if a > 0 and b > 0:
            width += dw
        elif a > 0 or b > 0:  # one crossing inside: the part above
            width += dw * (max(a, b) / (abs(a) + abs(b)))
    return float(width)


def plot_mu(res: dict, path, fitted: dict | None = None):
    """Figure 3.21: the upper and lower bounds over frequency, with 1 and the reference's peak."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.semilogx(res["w"], res["upper"], color="tab:blue", label="upper bound (AB13MD), W_I of 3.45")
    ax.semilogx(res["w"], res["lower"], "--", color="tab:orange", label="lower bound (destabilising Delta)")
    if fitted is not None:
        ax.semilogx(fitted["w"], fitted["upper"], ":", color="tab:green", label="upper bound, W_I fitted here")
    ax.axhline(1.0, color="k", lw=0.7)
    ax.axhline(MU_REFERENCE, color="tab:red", lw=0.7, ls="-.", label=f"reference peak {MU_REFERENCE}")
    ax.set_xlabel("frequency (rad/s)")
    ax.set_ylabel("mu (-)")
    ax.set_title(f"Robust stability mu at t = 60 s (Figure 3.21): peak {res['peak_upper']:.4f} at "
                 f"{res['w_peak_upper']:.2f} rad/s", fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(True, which="both", lw=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def analyze(out_dir, progress=print, points: int = 3000) -> list:
    """`aresi analyze mu`: mu.json, mu.png (Figure 3.21) and weights.png (Figures 3.16-3.17, 3.19).
    points: the log grid from 0.01 to 100 rad/s (refined around the peak in every case)."""
    import json
    from pathlib import Path

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    wf = np.geomspace(0.001, 100.0, 400)
    env = relative_errors(wf).max(axis=0)
    fit = fit_w_i(wf, env)
    grid = np.geomspace(0.01, 100.0, points)
    progress("mu with the printed W_I (3.45) ...")
    printed = mu_analysis(grid)
    progress("mu with the W_I fitted here from 50 samples ...")
    fitted = mu_analysis(grid, w_i=fit)
    progress("mu with 10 % less loop gain ...")
    scaled = mu_analysis(grid, loop_scale=0.9, refine=10)
    k = int(np.argmax(printed["upper"]))
    bound, delta = mu_lower(interconnection(printed["w"][k:k + 1])[0], reals=np.linspace(-1, 1, 5), return_delta=True)

    def peaks(r):
        return {k: r[k] for k in ("peak_upper", "w_peak_upper", "peak_lower", "w_peak_lower")}
    summary = {
        "reference_peak": MU_REFERENCE,
        "printed_w_i": peaks(printed),
        "fitted_w_i": {**peaks(fitted), "gain": fit.gain, "zeros": list(map(float, fit.zeros)),
                       "poles": list(map(float, fit.poles))},
        "loop_gain_0.9_printed_w_i": peaks(scaled),
        "destabilising_delta_at_peak": {"scale": 1.0 / bound, "delta_I": [float(delta[0, 0].real), float(delta[0, 0].imag)],
                                        "delta_1_3": [float(delta[i, i].real) for i in (1, 2, 3)]},
        "bending_weights_3_51": [{"s": c1, "1": c0} for *_, (c1, c0) in bending_weights()],
        "w_i_envelope_max_over_printed": float(np.max(env / np.abs(w_i_printed(1j * wf)))),
        "grid": f"{points} log-spaced points 0.01-100 rad/s, plus 400 linear points around the upper-bound peak",
    }
    (out_dir / "mu.json").write_text(json.dumps(summary, indent=2) + "\n")

    p1 = plot_mu(printed, out_dir / "mu.png", fitted)

    fig, ax = plt.subplots(figsize=(8, 4.5))
    errs = relative_errors(wf)
    ax.loglog(wf, errs.T, color="0.75", lw=0.5)
    ax.loglog(wf, env, color="k", lw=1.0, label="envelope of 50 Table 3.4 samples |G_k/G - 1|")
    ax.loglog(wf, np.abs(w_i_printed(1j * wf)), color="tab:red", label="|W_I| of 3.45")
    ax.loglog(wf, np.abs(fit(1j * wf)), "--", color="tab:blue", label="|W_I| fitted here (3rd order)")
    ax.set_xlabel("frequency (rad/s)")
    ax.set_ylabel("relative plant error (-)")
    ax.set_title("Multiplicative uncertainty weight of the rigid plant (3.44-3.45, Figures 3.16-3.17)", fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(True, which="both", lw=0.3)
    fig.tight_layout()
    p2 = out_dir / "weights.png"
    fig.savefig(p2, dpi=120)
    plt.close(fig)
    return [out_dir / "mu.json", p1, p2]


def _poly_loop_poles(p: PitchParameters, freq_factor, damp_factor, gains=TABLE_4_1_GAINS, ki: float = 0.0):
    """Closed-loop poles of u = -(Kp + Ki/s + Kd s) F1 F3 y on G_rigid + sum G_i, each mode's
    denominator s^2 + 2 zeta w_i d_i s + (w_i f_i)^2, in numpy polynomials (a grid of a thousand
    loops in well under a second; python-control's transfer-function algebra takes minutes)."""
    from .pitch_plane import NMP_FILTERS
    P = np.polynomial.polynomial
    a = p.N_alpha / (p.m * p.V)
    rn = [p.M_delta * a + p.M_alpha * p.Tc / (p.m * p.V), p.M_delta]            # ascending powers
    rd = [p.M_alpha * p.F_minus_D_over_m / p.V, -p.M_alpha, a, 1.0]
    num, den = np.array(rn), np.array(rd)
    for (gain, wi, zeta, _), f, d in zip(bending_weights(p.Tc), freq_factor, damp_factor):
        md = np.array([(wi * f) ** 2, 2 * zeta * wi * d, 1.0])
        num, den = P.polyadd(P.polymul(num, md), P.polymul([gain], den)), P.polymul(den, md)
    kp, kd = gains
    cn, cd = np.array([ki, kp, kd]) if ki else np.array([kp, kd]), np.array([0.0, 1.0]) if ki else np.array([1.0])
    for sec in NMP_FILTERS:
        cn = P.polymul(cn, sec.k * np.array([sec.b0, sec.b1, 1.0]))
        cd = P.polymul(cd, np.array([sec.a0, sec.a1, 1.0]))
    char = P.polyadd(P.polymul(cd, den), P.polymul(cn, num))
    return P.polyroots(char)


def exact_frequency_shifts(n: int = 11, r: float = R_OMEGA, ki: float = 0.0, rigid_samples: int = 50) -> dict:
    """The loop's worst closed-loop real part when the bending frequencies really move by up to
    +-r: omega_i (1 + r d_i), d_i on an n^3 grid over [-1, 1] (its 8 vertices included), beside the
    shifts of 3.48 as written, whose W_i (3.49) make the squared frequency omega_i^2 (1 + (2r + r^2) d_i):
    at d = -1 the frequency drops by 1 - sqrt(1 - 2r - r^2), 11.1 % for r = 0.1, not 10 %. With the
    rigid uncertainty: the vertices again on `rigid_samples` Table 3.4 dispersions of the rigid plant."""
    import itertools
    grid = np.linspace(-1.0, 1.0, n)
    worst = {"real": -np.inf}
    for d in itertools.product(grid, repeat=3):
        poles = _poly_loop_poles(TABLE_3_1, [1 + r * x for x in d], [1 + r * x for x in d], ki=ki)
        k = int(np.argmax(poles.real))
        if poles[k].real > worst["real"]:
            worst = {"real": float(poles[k].real), "at": [float(x) for x in d], "rad_s": float(abs(poles[k].imag))}
    vertices = list(itertools.product((-1.0, 1.0), repeat=3))
    as_written = []
    for d in vertices:
        poles = _poly_loop_poles(TABLE_3_1, [math.sqrt(1 + (2 * r + r * r) * x) for x in d], [1 + r * x for x in d],
                                 ki=ki)
        k = int(np.argmax(poles.real))
        as_written.append({"at": list(d), "real": float(poles[k].real), "rad_s": float(abs(poles[k].imag))})
    worst_written = max(as_written, key=lambda v: v["real"])
    with_rigid = -np.inf
    for f in samples(rigid_samples):
        p = dispersed(TABLE_3_1, f)
        for d in vertices:
            poles = _poly_loop_poles(p, [1 + r * x for x in d], [1 + r * x for x in d], ki=ki)
            with_rigid = max(with_rigid, float(max(poles.real)))
    return {"grid_points": n ** 3, "exact_worst_real_part_1_s": worst["real"], "exact_worst_at": worst["at"],
            "exact_worst_rad_s": worst["rad_s"], "as_written_worst_real_part_1_s": worst_written["real"],
            "as_written_worst_at": worst_written["at"], "as_written_worst_rad_s": worst_written["rad_s"],
            "as_written_frequency_drop_at_minus_1": 1 - math.sqrt(1 - 2 * r - r * r),
            "exact_with_rigid_samples_worst_real_part_1_s": with_rigid, "rigid_samples": rigid_samples}
