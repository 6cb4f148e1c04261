"""After a run: figures of chosen signals, and the comparison of two or more results folders.

Both work on any results folder (formats.load_results), whatever system wrote it.
"""

from __future__ import annotations

import json
import os
from fnmatch import fnmatchcase
from pathlib import Path

import numpy as np

from .errors import InvalidInput, did_you_mean
from .fmi_types import TEXT_KINDS
from .formats import load_results
from .outdir import adopt, owned_files
from .results import atomic_write, json_safe
from .tolerances import Tolerance, band, tolerance_for, verdict
from .values import shown

FIGURE_FORMATS = (".png", ".svg", ".pdf")


def chosen(res, patterns, origin: str = "VAR") -> list[str]:
    """The signals of a run that match glob patterns, in the run's order; InvalidInput for a pattern
    that matches nothing."""
    names = list(res.columns)
    out = []
    for pat in patterns:
        hits = [n for n in names if fnmatchcase(n, pat)]
        if not hits:
            raise InvalidInput(f"{origin} {pat}: no such signal in the results{did_you_mean(pat, names)} "
                               "(signals are INSTANCE.VARIABLE; globs such as 'vehicle.q?' work)")
        out += [n for n in hits if n not in out]
    return out


def _figure_path(path: Path) -> Path:
    path = Path(path)
    if path.suffix.lower() not in FIGURE_FORMATS:
        raise InvalidInput(f"--out {path}: the figure's format comes from its suffix: {', '.join(FIGURE_FORMATS)}")
    if path.is_dir():
        raise InvalidInput(f"--out {path}: is a folder; name the figure file")
    return path


def variant_label(name: str, variant: dict | None) -> str:
    """What a run was, for titles: its scenario (or system) and the variant a summary records
    ({"swaps": {role: {"file", ...}}, "overrides": {instance: {variable: value}}})."""
    v = variant or {}
    parts = [str(name)]
    parts += [f"{r}={w.get('file', '?')}" for r, w in (v.get("swaps") or {}).items()]
    def short(x):
        return f"{x:g}" if isinstance(x, float) else f"{x}"
    parts += [f"{i}.{k}={shown(x, short)}" for i, xs in (v.get("overrides") or {}).items() for k, x in xs.items()]
    if isinstance(v.get("stop_time_s"), (int, float)):
        parts.append(f"to {v['stop_time_s']:g} s")
    if isinstance(v.get("step_s"), (int, float)):
        parts.append(f"step {v['step_s']:g} s")
    if isinstance(v.get("algorithm"), str):
        parts.append(v["algorithm"])
    return ", ".join(parts)


def run_label(folder: Path) -> str:
    """What a results folder holds, for titles (variant_label of its summary)."""
    try:
        s = json.loads((Path(folder) / "summary.json").read_text())
    except (OSError, ValueError):
        return Path(folder).name
    return variant_label(s.get("scenario") or s.get("system") or Path(folder).name, s.get("variant"))


# What a unit measures, for an axis label that names the quantity as well as the unit.
QUANTITY = {"deg": "angle", "rad": "angle", "deg/s": "angular rate", "rad/s": "angular rate", "ft": "length",
            "m": "length", "ft/s": "speed", "m/s": "speed", "ft/s^2": "acceleration", "psf": "pressure",
            "Pa": "pressure", "lbf": "force", "N": "force", "ft*lbf": "torque", "N*m": "torque", "slug": "mass",
            "kg": "mass", "s": "time", "1": "dimensionless", "-": "value"}


def _display_units(res, names, radians: bool):
    """{unit shown: [(name, values)]}: angles in degrees unless radians, every signal as recorded. An
    angle is not unwrapped: an angle of attack after a loss of control stays within +-180 deg, as the
    FMU computes it, rather than winding up to 720."""
    groups: dict = {}
    for n in names:
        unit = res.units.get(n, "") or "-"
        y = np.asarray(res[n], dtype=float)
        if not radians and unit in ("rad", "rad/s"):
            y = np.degrees(y)
            unit = "deg" if unit == "rad" else "deg/s"
        groups.setdefault(unit, []).append((n, y))
    return groups


def plot_signals(folder, patterns, out=None, radians: bool = False, show: bool = False, notes=None) -> Path:
    """One figure of the chosen signals against time: one axis per unit (never two quantities on one
    axis), each labelled with its quantity and unit, the run named in the title. Angles are drawn in
    degrees as recorded (never unwrapped), unless radians. out: the figure
    file (default DIR/plot_<first signal>.png); show: open it in a window as well. A String signal has
    no axis to be drawn on: it is left out, said in `notes` (a list) and under the figure."""
    import matplotlib
    if not show:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder = Path(folder)
    res = load_results(folder)
    names = chosen(res, patterns)
    text = [n for n in names if res.types.get(n) in TEXT_KINDS]
    if text and len(text) == len(names):
        raise InvalidInput(f"{', '.join(text)}: {'a text signal' if len(text) == 1 else 'text signals'} (String "
                           "or Binary), with no axis to draw against time; the values are in results.csv")
    names = [n for n in names if n not in text]
    if text and notes is not None:
        notes.append(f"not drawn, being text: {', '.join(text)}")
    out = _figure_path(out if out is not None else folder / f"plot_{names[0].replace('.', '_')}.png")
    groups = _display_units(res, names, radians)
    fig, axes = plt.subplots(len(groups), 1, figsize=(9, 2.6 * len(groups) + 0.8), sharex=True, squeeze=False)
    for ax, (unit, series) in zip(axes[:, 0], groups.items()):
        for n, y in series:
            ax.plot(res.time, y, label=n)
        # one signal: its own name says what it is; several of one unit: the quantity they share
        quantity = series[0][0].split(".", 1)[-1] if len(series) == 1 else QUANTITY.get(unit, "value")
        ax.set_ylabel(f"{quantity} ({'-' if unit == '1' else unit})")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    axes[-1, 0].set_xlabel("time (s)")
    fig.suptitle(run_label(folder), fontsize=10)
    if text:
        fig.text(0.01, 0.005, f"not drawn, being text: {', '.join(text)}", fontsize=7, color="0.4")
    fig.tight_layout()
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(out, dpi=110)
        if show:
            plt.show()
    except OSError as exc:
        raise InvalidInput(f"--out {out}: cannot write the figure there ({exc.strerror or exc})") from None
    finally:
        plt.close(fig)
    return out


def differences(a, b, tolerances=None) -> dict:
    """Per signal both runs hold: the largest absolute difference and when, the largest difference
    relative to the signal's largest magnitude in either run, and the verdict against its tolerance
    (tolerances.py: `tolerances` are [(glob, Tolerance)], a signal none names keeps the default of its
    own scale). The second run is interpolated onto the first's time points where they overlap
    (identical grids compare point by point). A point where one run has NaN and the other a number
    differs without bound (inf); NaN in both is equal. InvalidInput if the runs share no time."""
    lo, hi = max(a.time[0], b.time[0]), min(a.time[-1], b.time[-1])
    if hi < lo - 1e-9:
        raise InvalidInput(f"the runs share no time: one covers {a.time[0]:g} to {a.time[-1]:g} s, the other "
                           f"{b.time[0]:g} to {b.time[-1]:g} s")
    keep = (a.time >= lo - 1e-9) & (a.time <= hi + 1e-9)
    t = a.time[keep]
    same_grid = len(a.time) == len(b.time) and np.allclose(a.time, b.time, rtol=0, atol=1e-9)
    out = {}
    for name in a.columns:
        if name not in b.columns:
            continue
        if a.types.get(name) in TEXT_KINDS or b.types.get(name) in TEXT_KINDS:
            out[name] = _text_differences(a, b, name, keep)
            continue
        ya = np.asarray(a[name], dtype=float)[keep]
        if same_grid:
            yb = np.asarray(b[name], dtype=float)
        elif (a.types.get(name) or b.types.get(name)) in ("Integer", "Enumeration", "Boolean"):
            # a discrete signal holds its value between points: never a value between two of its levels
            yb = np.asarray(b[name], dtype=float)[np.clip(np.searchsorted(b.time, t + 1e-9, side="right") - 1, 0,
                                                          len(b.time) - 1)]
        else:
            yb = np.interp(t, b.time, b[name])
        if same_grid:
            yb = yb[keep]
        na, nb = np.isnan(ya), np.isnan(yb)
        with np.errstate(invalid="ignore"):
            d = np.where(na & nb, 0.0, np.abs(ya - yb))
        whole = a[name].dtype == object or b[name].dtype == object
        if whole:  # 64-bit integers beyond 2^53: their floats may agree where the integers do not
            d, ia, ib = _integer_differences(a, b, name, keep, same_grid, t)
        d[na ^ nb] = np.inf
        d[np.isnan(d)] = np.inf  # inf - inf: the runs disagree at that point
        k = int(np.argmax(d))
        both = np.concatenate([ya[np.isfinite(ya)], yb[np.isfinite(yb)]])
        scale = float(np.max(np.abs(both))) if len(both) else 0.0  # the signal's largest magnitude
        span = float(np.ptp(both)) if len(both) else 0.0  # and its range, over both runs
        if whole:  # the range of the integers: their floats may all be one
            ints = [int(v) for v in (*ia, *ib) if v == v]
            span = float(max(ints) - min(ints)) if ints else 0.0
        rel, of_range = (float(d[k] / x) if x > 0 else (0.0 if d[k] == 0 else float("inf")) for x in (scale, span))
        out[name] = {"unit": a.units.get(name, ""), "max_abs_diff": float(d[k]), "t_max_abs_diff_s": float(t[k]),
                     "max_rel_diff": rel, "max_diff_of_range": of_range,
                     "a_at_max": _at(ia[k]) if whole else float(ya[k]), "b_at_max": _at(ib[k]) if whole else float(yb[k]),
                     "points_nan_in_one_run": int(np.count_nonzero(na ^ nb)),
                     **verdict(t, ya, yb, tolerance_for(name, ya, tolerances))}
    return out


def _at(v):
    """A value of an integer column as the report gives it: the int, or the float of a point one run lacks."""
    return int(v) if v == v else float(v)


def _integer_differences(a, b, name: str, keep, same_grid: bool, t) -> tuple:
    """|a - b| of an integer signal at the points t, from the integers themselves (b held between its
    points, as a discrete signal is), and the two runs' values there."""
    xa = list(np.asarray(a[name], dtype=object)[keep])
    col_b = np.asarray(b[name], dtype=object)
    if same_grid:
        xb = list(col_b[keep])
    else:
        at = np.clip(np.searchsorted(b.time, t + 1e-9, side="right") - 1, 0, len(b.time) - 1)
        xb = [col_b[k] for k in at]
    # a point missing in one run (NaN) is the caller's to mark
    return np.array([float(abs(int(x) - int(y))) if x == x and y == y else 0.0 for x, y in zip(xa, xb)]), xa, xb


def _text_differences(a, b, name: str, keep) -> dict:
    """A String signal of both runs compared at the time points they share: how many differ, and the
    first. Text has no size: a difference counts as infinite in the ranking."""
    at_b = {round(float(t), 9): k for k, t in enumerate(b.time)}
    pairs = [(float(t), a[name][k], b[name][at_b[round(float(t), 9)]]) for k, t in enumerate(a.time)
             if keep[k] and round(float(t), 9) in at_b]
    diff = [(t, x, y) for t, x, y in pairs if str(x) != str(y)]
    first = diff[0] if diff else (None, None, None)
    inf = float("inf") if diff else 0.0
    return {"unit": "", "type": a.types.get(name) or b.types.get(name), "points_compared": len(pairs), "points_different": len(diff),
            "t_first_difference_s": first[0], "a_at_first": first[1], "b_at_first": first[2],
            "max_abs_diff": inf, "max_diff_of_range": inf, "t_max_abs_diff_s": first[0] if diff else 0.0,
            "pass": not diff, "excess_of_tolerance": inf}


def _span(res) -> list:
    return [float(res.time[0]), float(res.time[-1])]


# summary fields that describe how a run was made, not what it gave
_NOT_OUTCOMES = {"wall_time_s", "step_size_s", "complete", "error", "backend", "run_id"}


def outcomes_side_by_side(ref: dict, other: dict, units: dict | None = None) -> list:
    """The numbers both summaries give at their top level (a run's outcomes), reference and this run
    beside each other with the difference and the unit (units: {name: unit}), in the summary's order."""
    rows = []
    for key in ref:
        a, b = ref.get(key), other.get(key)
        if key in _NOT_OUTCOMES or key not in other:
            continue
        if isinstance(a, bool) or isinstance(b, bool):
            if isinstance(a, bool) and isinstance(b, bool):
                rows.append({"name": key, "reference": a, "this": b, "difference": None, "differs": a != b})
            continue
        if isinstance(a, (int, float)) and isinstance(b, (int, float)) or a is None and isinstance(b, (int, float)) \
                or b is None and isinstance(a, (int, float)):
            diff = b - a if a is not None and b is not None else None
            rows.append({"name": key, "reference": a, "this": b, "difference": diff, "differs": a != b})
    for r in rows:
        r["unit"] = (units or {}).get(r["name"], "")
    order = list(units or {})  # the outcomes in the order `units` lists them, then the summary's others
    return sorted(rows, key=lambda r: order.index(r["name"]) if r["name"] in order else len(order))


def _summary(folder) -> dict:
    try:
        s = json.loads((Path(folder) / "summary.json").read_text())
    except (OSError, ValueError):
        return {}
    return s if isinstance(s, dict) else {}


def ranked_signals(diffs: dict, priority=None) -> list[str]:
    """The signals in the order an engineer reads them: those `priority` names (globs, in its order),
    then the rest out of tolerance, furthest first, then the rest within it, by their difference
    relative to their range."""
    first: list[str] = []
    for pat in priority or []:
        first += [n for n in diffs if fnmatchcase(n, pat) and n not in first]
    rest = [n for n in diffs if n not in first]
    rest.sort(key=lambda n: (diffs[n]["pass"], -diffs[n].get("excess_of_tolerance", 0.0) if not diffs[n]["pass"]
                             else -diffs[n]["max_diff_of_range"]))
    return first + rest


MAX_FIGURE_SIGNALS = 6


def _difference_figure(path: Path, ref, other, names, diffs, labels) -> None:
    """For each signal: both runs overlaid, and beside it the difference (this run less the reference)
    with the band of the tolerance its verdict used drawn about zero."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(names), 2, figsize=(12, 2.4 * len(names) + 0.9), squeeze=False)
    lo_t, hi_t = max(ref.time[0], other.time[0]), min(ref.time[-1], other.time[-1])
    keep = (ref.time >= lo_t - 1e-9) & (ref.time <= hi_t + 1e-9)
    t = ref.time[keep]
    for (left, right), n in zip(axes, names):
        unit = "-" if diffs[n]["unit"] in ("", "1") else diffs[n]["unit"]
        ya = np.asarray(ref[n], dtype=float)[keep]
        yb = np.interp(t, other.time, np.asarray(other[n], dtype=float))
        left.plot(ref.time, ref[n], label=labels[0])
        left.plot(other.time, other[n], "--", label=labels[1])
        left.set_ylabel(f"{n}\n({unit})", fontsize=8)
        tol = Tolerance.of(diffs[n]["tolerance"])
        lo, hi = band(t, ya, tol)
        right.fill_between(t, lo - ya, hi - ya, color="tab:green", alpha=0.2, label="tolerance")
        right.plot(t, yb - ya, color="tab:red" if not diffs[n]["pass"] else "tab:blue", lw=1,
                   label="difference" + ("" if diffs[n]["pass"] else " (out of tolerance)"))
        right.set_ylabel(f"difference ({unit})", fontsize=8)
        right.set_title(f"{n}: {'within' if diffs[n]['pass'] else 'OUT OF'} tolerance (abs {tol.abs:.3g}, rel "
                        f"{tol.rel:.3g}, time {tol.time:g} s{'' if tol.given else ', the default'})", fontsize=8)
        for ax in (left, right):
            ax.grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    axes[0, 1].legend(fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("time (s)")
    fig.suptitle(f"{labels[1]} against {labels[0]}", fontsize=9)
    fig.tight_layout()
    part = path.with_name(f".{path.name}.part")  # a comparison killed here leaves no half figure
    try:
        fig.savefig(part, dpi=100, format="png")
        os.replace(part, path)
    finally:
        plt.close(fig)
        part.unlink(missing_ok=True)


def compare(folders, out, signals=None, tolerances=None, priority=None, outcome_units=None) -> dict:
    """Compare results folders, the first the reference, as Simulink's Data Inspector does: each signal
    (all, or those matching the globs of `signals`) against its tolerance (`tolerances`: [(glob,
    Tolerance)] of tolerances.parse_tolerances; a signal none names keeps the default of its own scale),
    a verdict per signal and for each run (`pass`), over the time the runs share. DIR/comparison.json,
    and a figure per run compared of the signals that matter most (out of tolerance first), each
    overlaid and its difference drawn with the tolerance band. The summaries' outcomes come first,
    side by side with their units (outcome_units: {name: unit}); the signals follow in the order of
    `priority` (globs), then the rest. Returns what comparison.json holds."""
    if len(folders) < 2:
        raise InvalidInput("compare: give at least two results folders (the first is the reference)")
    runs = [load_results(f) for f in folders]
    ref = runs[0]
    for pattern, _ in tolerances or []:  # a misspelt glob would leave its signals at the strict default
        if not any(fnmatchcase(n, pattern) for n in ref.columns):
            raise InvalidInput(f"--tol {pattern}=...: matches no signal of the reference"
                               f"{did_you_mean(pattern, list(ref.columns))} (globs over INSTANCE.VARIABLE, "
                               "e.g. 'vehicle.*')")
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InvalidInput(f"--out {out}: is a file, not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InvalidInput(f"--out {out}: cannot create the folder ({exc.strerror or exc})") from None
    # the files a comparison writes replace only files an earlier one of ours wrote (the folder's marker)
    ours = owned_files(out)
    mine = [out / "comparison.json", *sorted(out.glob("differences_*.png"))]
    foreign = [p for p in mine if os.path.lexists(p) and p.name not in ours]
    if foreign:
        raise InvalidInput(f"{foreign[0]}: there already, and not written by aresi (or changed since); move it away "
                           "or compare into another --out folder")
    compared: list[dict] = []
    report: dict = {"reference": str(folders[0]), "reference_label": run_label(folders[0]), "compared": compared,
                    "tolerances": [{"signals": g, **t.as_dict()} for g, t in (tolerances or [])]}
    figures: list[str] = []
    for folder, other in zip(folders[1:], runs[1:]):
        try:
            diffs = differences(ref, other, tolerances)
        except InvalidInput as exc:
            raise InvalidInput(f"compare {folders[0]} {folder}: {exc}") from None
        if signals:
            keep = set(chosen(ref, signals, "--signals"))
            diffs = {k: v for k, v in diffs.items() if k in keep}
        common = len(diffs)
        if not common:
            raise InvalidInput(f"compare {folders[0]} {folder}: the runs have no signal in common"
                               + (" among --signals" if signals else ""))
        only_a = sorted(set(ref.columns) - set(other.columns))
        only_b = sorted(set(other.columns) - set(ref.columns))
        ranked = ranked_signals(diffs, priority)
        same_span = np.allclose(_span(ref), _span(other), rtol=0, atol=1e-9) and len(ref.time) == len(other.time)
        equal = all(d["max_abs_diff"] == 0.0 for d in diffs.values())
        failing = [n for n in ranked if not diffs[n]["pass"]]
        common_span = [max(ref.time[0], other.time[0]), min(ref.time[-1], other.time[-1])]
        entry = {"folder": str(folder), "label": run_label(folder), "common_signals": common,
                 "pass": not failing, "failing": failing, "common_time_s": [float(x) for x in common_span],
                 "only_in_reference": only_a, "only_in_this": only_b,
                 "reference_time_s": _span(ref), "this_time_s": _span(other), "same_time_points": bool(same_span),
                 "equal_where_compared": equal, "identical": bool(equal and same_span and not only_a and not only_b),
                 "outcomes": outcomes_side_by_side(_summary(folders[0]), _summary(folder), outcome_units),
                 "order": ranked, "most_different": ranked[:10], "signals": diffs}
        compared.append(entry)
        numeric = [n for n in ranked if diffs[n].get("type") not in TEXT_KINDS]
        drawn = ([n for n in numeric if not diffs[n]["pass"]]
                 or [n for n in numeric if diffs[n]["max_abs_diff"] > 0])[:MAX_FIGURE_SIGNALS]
        if drawn:
            path = out / f"differences_{len(figures) + 1}.png"
            _difference_figure(path, ref, other, drawn, diffs, (run_label(folders[0]), run_label(folder)))
            figures.append(path.name)
            entry["figure"] = path.name
    report["figures"] = figures
    report["pass"] = all(e["pass"] for e in compared)
    atomic_write(out / "comparison.json", json.dumps(json_safe(report), indent=2) + "\n")
    for name in ["comparison.json", *figures]:
        adopt(out, name)
    for stale in mine[1:]:  # an earlier comparison's figures this one did not draw again
        if stale.name not in figures:
            stale.unlink(missing_ok=True)
    return report


def _num(x) -> str:
    return "-" if x is None else (f"{x:.6g}" if isinstance(x, float) else str(x))


def _outcome_table(rows: list) -> list[str]:
    """The outcomes side by side as text: name, reference, this run, difference, unit."""
    if not rows:
        return []
    cells = [("outcome", "reference", "this run", "difference", "unit")]
    cells += [(r["name"], _num(r["reference"]), _num(r["this"]),
               "" if not isinstance(r["difference"], (int, float)) else f"{r['difference']:+.4g}",
               r.get("unit") or "") for r in rows]
    width = [max(len(c[k]) for c in cells) for k in range(5)]
    return ["  " + "  ".join(c[k].ljust(width[k]) if k in (0, 4) else c[k].rjust(width[k]) for k in range(5)).rstrip()
            for c in cells]


def summary_line(report: dict) -> list[str]:
    """What `aresi compare` prints: per run compared, its verdict, the outcomes as a table, and the
    signals out of tolerance in the order an engineer reads them."""
    lines = []
    for e in report["compared"]:
        caveats = []
        if not e["same_time_points"]:
            (a0, a1), (b0, b1) = e["reference_time_s"], e["this_time_s"]
            c0, c1 = e.get("common_time_s") or (max(a0, b0), min(a1, b1))
            caveats.append(f"compared over the time both runs cover, {c0:g} to {c1:g} s (the reference covers "
                           f"{a0:g} to {a1:g} s, this run {b0:g} to {b1:g} s)")
        if e["only_in_reference"] or e["only_in_this"]:
            caveats.append(f"{len(e['only_in_reference'])} signals only in the reference, {len(e['only_in_this'])} "
                           "only in this run")
        if e["identical"]:
            head = f"PASS {e['label']}: identical to {report['reference_label']} in all {e['common_signals']} " \
                   "signals, at every time point"
        elif e["pass"]:
            head = (f"PASS {e['label']} against {report['reference_label']}: all {e['common_signals']} signals within "
                    "tolerance" + (" (equal where compared)" if e["equal_where_compared"] else ""))
        else:
            head = (f"FAIL {e['label']} against {report['reference_label']}: {len(e['failing'])} of "
                    f"{e['common_signals']} signals out of tolerance")
        lines.append(head + (f"; {'; '.join(caveats)}" if caveats else ""))
        if any(o["differs"] for o in e.get("outcomes", [])):
            lines += _outcome_table(e.get("outcomes", []))
        for n in e["failing"][:10]:
            d = e["signals"][n]
            if d.get("type") in TEXT_KINDS:
                lines.append(f"  out of tolerance: {n}: the text differs at {d['points_different']} of "
                             f"{d['points_compared']} points, first at t = {d['t_first_difference_s']:g} s "
                             f"({d['a_at_first']!r} -> {d['b_at_first']!r})")
                continue
            unit = "" if d["unit"] in ("1", "", "-") else f" {d['unit']}"
            tol = d["tolerance"]
            lines.append(f"  out of tolerance: {n}: {d['max_excess']:.4g}{unit} outside the band at t = "
                         f"{d['t_max_excess_s']:g} s ({d['points_outside']} points; largest difference "
                         f"{d['max_abs_diff']:.4g}{unit}; tolerance abs {tol['abs']:.3g}, rel {tol['rel']:.3g}, "
                         f"time {tol['time_s']:g} s{'' if tol['given'] else ', the default of its scale'})")
        if len(e["failing"]) > 10:
            lines.append(f"  ... and {len(e['failing']) - 10} more out of tolerance (comparison.json lists them)")
    return lines


__all__ = ["chosen", "compare", "differences", "plot_signals", "run_label", "summary_line", "variant_label"]
