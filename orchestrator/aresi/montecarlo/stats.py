"""Campaign statistics and plots, computed from the persisted per-run records only."""

from __future__ import annotations

import csv
import json
import math
import os
from pathlib import Path

import numpy as np

from ..runs.results import SUMMARY_UNITS

PERCENTILES = (1, 5, 50, 95, 99)
HISTOGRAMS = [("max_q_alpha_psf_deg", "max Q-alpha (psf*deg)"), ("max_abs_gimbal_deg", "max |gimbal| (deg)"),
              ("mach_final", "final Mach (-)"), ("altitude_final_ft", "final altitude (ft)")]

MAX_SCATTER_INPUTS = 6  # the scatter figure shows the inputs with the largest rank correlations


def wilson(k: int, n: int) -> tuple[float, float]:
    """95 % Wilson score interval of a proportion k/n (sound at k = 0 and small n), by scipy."""
    if n == 0:
        return (math.nan, math.nan)
    from scipy.stats import binomtest
    ci = binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
    return (float(ci.low), float(ci.high))


def sensitivity(records: list, spec, outputs: list) -> list:
    """Spearman rank correlation of each dispersed input with each output over the runs that
    completed, largest magnitude first: which inputs matter."""
    from scipy.stats import spearmanr
    ok = [r for r in records if r["status"] == "ok"]
    out = []
    if len(ok) < 3:
        return out
    for d in spec.dispersions:
        x = np.array([r["parameters"][d.instance][d.variable] for r in ok], dtype=float)
        for name in outputs:
            y = np.array([np.nan if r["summary"].get(name) is None else r["summary"][name] for r in ok], dtype=float)
            good = np.isfinite(x) & np.isfinite(y)
            if good.sum() < 3 or np.ptp(x[good]) == 0 or np.ptp(y[good]) == 0:
                continue
            rho = float(spearmanr(x[good], y[good]).statistic)
            if math.isfinite(rho):
                out.append({"input": d.target, "output": name, "rho": rho})
    return sorted(out, key=lambda r: -abs(r["rho"]))


def outputs_of(records, spec) -> list[str]:
    ok = [r for r in records if r["status"] == "ok"]
    names = spec.keep or sorted({k for r in ok for k, v in r["summary"].items()
                                 if isinstance(v, (int, float)) and not isinstance(v, bool)
                                 and k not in ("wall_time_s", "step_size_s")})
    return names


def statistics(records: list, spec) -> dict:
    ok = [r for r in records if r["status"] == "ok"]
    n = len(records)
    loc = sum(1 for r in ok if r["summary"]["loss_of_control"])
    lo, hi = wilson(loc, len(ok))
    out = {"runs": n, "ok": len(ok), "failed": n - len(ok),
           "failed_runs": [{"index": r["index"], "error": r["error"]} for r in records if r["status"] != "ok"],
           "loss_of_control": {"count": loc, "rate": loc / len(ok) if ok else math.nan, "ci95": [lo, hi]},
           "outputs": {}}
    for name in outputs_of(records, spec):
        vals = np.array([r["summary"][name] for r in ok if r["summary"].get(name) is not None], dtype=float)
        if vals.size == 0:
            continue
        out["outputs"][name] = {"unit": SUMMARY_UNITS.get(name, ""), "n": int(vals.size), "mean": float(vals.mean()),
                                "std": float(vals.std(ddof=1)) if vals.size > 1 else 0.0,
                                "min": float(vals.min()), "max": float(vals.max()),
                                **{f"p{q}": float(np.percentile(vals, q)) for q in PERCENTILES}}
    out["sensitivity"] = sensitivity(records, spec, [k for k, _ in HISTOGRAMS])
    return out


def write_outputs(out: Path, records: list, stats: dict, spec, plots: bool = True) -> None:
    from ...cosim.results import json_safe
    runs_csv(records, out / "runs.csv")
    tmp = out / "statistics.json.part"
    tmp.write_text(json.dumps(json_safe(stats), indent=2) + "\n")
    os.replace(tmp, out / "statistics.json")
    if plots:
        plot(out, records, spec)


def plot(out: Path, records: list, spec) -> list[Path]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = [r for r in records if r["status"] == "ok"]
    if not ok:
        return []
    paths = []
    from matplotlib.ticker import MaxNLocator
    fig, axes = plt.subplots(2, 2, figsize=(10, 7))
    for ax, (key, label) in zip(axes.flat, HISTOGRAMS):
        v = [r["summary"][key] for r in ok if r["summary"].get(key) is not None]
        ax.hist(v, bins=max(5, min(40, len(v) // 3)), color="tab:blue", alpha=0.8)
        ax.set_xlabel(label)
        ax.set_ylabel("runs (-)")
        ax.yaxis.set_major_locator(MaxNLocator(integer=True))  # a count of runs is a whole number
        ax.grid(True, alpha=0.3)
    fig.suptitle(f"{len(ok)} runs of {spec.scenario}, {len(records) - len(ok)} failed")
    fig.tight_layout()
    fig.savefig(out / "histograms.png", dpi=100)
    plt.close(fig)
    paths.append(out / "histograms.png")
    # the inputs that matter most (largest rank correlation with any plotted output), at a readable size
    rank = sensitivity(records, spec, [k for k, _ in HISTOGRAMS])
    order = list(dict.fromkeys(r["input"] for r in rank))
    by_target = {d.target: d for d in spec.dispersions}
    disp = [by_target[t] for t in order[:MAX_SCATTER_INPUTS]] or spec.dispersions[:MAX_SCATTER_INPUTS]
    rho = {(r["input"], r["output"]): r["rho"] for r in rank}
    # the ticks at 8 points and the figure at 110 dpi: readable at the report's width
    fig, axes = plt.subplots(len(HISTOGRAMS), len(disp), figsize=(3.4 * len(disp) + 1.4, 2.6 * len(HISTOGRAMS)),
                             squeeze=False)
    for j, d in enumerate(disp):
        x = [r["parameters"][d.instance][d.variable] for r in ok]
        for i, (key, label) in enumerate(HISTOGRAMS):
            y = [r["summary"].get(key) for r in ok]
            ax = axes[i, j]
            ax.scatter(x, [np.nan if v is None else v for v in y], s=8)
            if (d.target, key) in rho:
                ax.set_title(f"rho = {rho[(d.target, key)]:+.2f}", fontsize=9)
            if i == len(HISTOGRAMS) - 1:
                ax.set_xlabel(f"{d.target} ({_unit(d)})", fontsize=9)
            if j == 0:
                ax.set_ylabel(label, fontsize=9)
            ax.tick_params(labelsize=8)
            ax.grid(True, alpha=0.3)
    fig.suptitle(f"The {len(disp)} inputs with the largest rank correlation (Spearman rho), {len(ok)} runs of "
                 f"{spec.scenario}", fontsize=10)
    fig.tight_layout()
    fig.savefig(out / "scatter.png", dpi=110)
    plt.close(fig)
    paths.append(out / "scatter.png")
    return paths


def _unit(d) -> str:
    from ..system.catalogue import MODEL_CLASSES
    v = MODEL_CLASSES[d.instance].interface.by_name.get(d.variable)
    return ("-" if v.unit == "1" else v.unit) if v else "?"  # a number without a unit is written "-"


def runs_csv(records: list, path: Path) -> None:
    params = sorted({f"{i}.{v}" for r in records for i, vs in r["parameters"].items() for v in vs})
    # the summary's numbers only: its "error" and "complete" are the record's own columns already
    outs = sorted({k for r in records if r["summary"] for k, v in r["summary"].items()
                   if (v is None or isinstance(v, (int, float))) and k not in ("index", "status", "error", "complete")})
    tmp = path.with_name(path.name + ".part")
    with open(tmp, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["index", "status", "error", *params, *outs])
        for r in records:
            flat = {f"{i}.{v}": x for i, vs in r["parameters"].items() for v, x in vs.items()}
            s = r["summary"] or {}
            w.writerow([r["index"], r["status"], r["error"] or "", *[repr(flat.get(p, math.nan)) for p in params],
                        *["" if s.get(o) is None else s.get(o) for o in outs]])
    os.replace(tmp, path)
