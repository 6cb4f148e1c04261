"""`aresi report DIR`: one self-contained HTML page of a run, a Monte Carlo campaign or a validation.

The page needs nothing but itself: the figures are embedded as data URIs, the style is inline, and
nothing is fetched from a network, so it can be mailed, archived or opened on an air-gapped machine.
"""

from __future__ import annotations

import base64
import html
import json
import math
import os
import stat
from pathlib import Path

from ..cosim.errors import InvalidInput, MissingFile, UserError
from ..cosim.outdir import adopt, owned_files
from ..cosim.results import atomic_write
from .runs.results import OUTCOMES, SUMMARY_LABELS

STYLE = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1100px; color: #222; }
h1 { font-size: 1.5em; } h2 { font-size: 1.2em; margin-top: 1.6em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: 0.6em 0; } td, th { padding: 0.2em 0.8em; border-bottom: 1px solid #eee; }
th { text-align: left; background: #f4f4f4; } td.num { text-align: right; font-variant-numeric: tabular-nums; }
.pass { color: #17702a; font-weight: 600; } .fail { color: #b00020; font-weight: 600; }
.not_reproduced { color: #8a5300; font-weight: 600; }
table.compact td, table.compact th { padding: 0.2em 0.45em; }
.reported, .not_implemented { color: #666; } img { max-width: 100%; border: 1px solid #ddd; margin: 0.5em 0; }
.meta { color: #555; font-size: 0.9em; } code { background: #f4f4f4; padding: 0 0.2em; word-break: break-all; }
.scroll { overflow-x: auto; max-width: 100%; } .verdict { font-size: 1.1em; padding: 0.5em 0.8em; background: #f4f4f4;
border-left: 4px solid #888; } .verdict.bad { border-color: #b00020; } .verdict.good { border-color: #17702a; }
.verdict.mixed { border-color: #8a5300; }
.warn { color: #8a5300; }
"""


def _e(x) -> str:
    return html.escape(str(x))


def _short(x) -> str:
    """A statistic to four significant digits ("-" where there is none)."""
    if isinstance(x, float) and math.isfinite(x) and not isinstance(x, bool):
        return f"{x:,.4g}" if abs(x) < 1e6 else f"{x:,.0f}"
    return _num(x)


def _num(x) -> str:
    if x is None:
        return "-"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, float):
        if not math.isfinite(x):
            return "-"
        return f"{x:,.6g}" if abs(x) < 1e6 else f"{x:,.0f}"
    return _e(x)


def _count(x) -> str:
    """A count read from a file, as text: a whole number >= 0, or ValueError (a damaged file)."""
    if isinstance(x, bool) or not isinstance(x, int) or x < 0:
        raise ValueError(f"{str(x)[:40]!r} where a count belongs")
    return str(x)


def _fraction(x) -> float:
    """A rate or bound read from a file: a number or null (taken as 0), or ValueError."""
    if x is None:
        return 0.0
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        raise ValueError(f"{str(x)[:40]!r} where a number belongs")
    return float(x)


def _table(head, rows, num_cols=(), compact: bool = False) -> str:
    # a wide table scrolls inside the page rather than run off its right-hand side; a compact one has
    # narrower cells, for a table of many numbers
    kind = ' class="compact"' if compact else ""
    out = [f"<div class=\"scroll\"><table{kind}><tr>" + "".join(f"<th>{_e(h)}</th>" for h in head) + "</tr>"]
    for r in rows:
        cells = []
        for k, c in enumerate(r):
            cls = ' class="num"' if k in num_cols else ""
            cells.append(f"<td{cls}>{c}</td>")
        out.append("<tr>" + "".join(cells) + "</tr>")
    return "\n".join(out) + "</table></div>"


MAX_READ = 64 * 2 ** 20  # the largest file the report reads (a figure or a JSON file)


def _readable(folder: Path, path: Path) -> str | None:
    """Why the report will not read `path`, or None: it reads only regular files that lie inside the
    folder (a link is followed only to a file inside it), of at most MAX_READ bytes, so a FIFO, a
    device or a link to a file elsewhere is never read, let alone embedded."""
    try:
        real = path.resolve(strict=True)
        inside = real.is_relative_to(Path(folder).resolve(strict=True))
        st = os.stat(real)
    except (OSError, RuntimeError):
        return "cannot be read"
    if not inside:
        return "is a link to a file outside the folder"
    if not stat.S_ISREG(st.st_mode):
        return "is not a regular file"
    if st.st_size > MAX_READ:
        return f"is larger than {MAX_READ // 2 ** 20} MB"
    return None


def _read_bytes(folder: Path, path: Path) -> bytes:
    why = _readable(folder, path)
    if why:
        raise InvalidInput(f"{path}: {why}; the report reads only regular files inside {folder}")
    with open(path, "rb") as f:
        return f.read(MAX_READ + 1)


# what each figure shows, by file stem: a caption a reader can use, not the file's name
_CAPTIONS = {
    "histograms": "The outcomes' distributions over the campaign's runs",
    "scatter": "Each outcome against each dispersed input, one point per run",
    "rolldrift_onset": "Roll drift: |q4e| along the roll-drift run against the 4.11 bound, and when each is crossed",
    "fig432_trajectories": "Figure 4.32: the ascent trajectories with and without roll control, and their distance",
    "mu": "Figure 3.21: the upper and lower bounds of mixed mu against frequency",
}


def _caption(path: Path) -> str:
    from .runs.plots import CAPTIONS
    return {**CAPTIONS, **_CAPTIONS}.get(path.stem, path.stem.replace("_", " "))


def _image(path: Path, alt: str) -> str:
    mime = {".png": "image/png", ".svg": "image/svg+xml"}.get(path.suffix.lower())
    if mime is None:
        return ""
    why = _readable(path.parent, path)
    if why:
        return f"<p class=\"meta\">{_e(path.name)} not shown: it {_e(why)}.</p>"
    data = base64.b64encode(_read_bytes(path.parent, path)).decode()
    return f'<figure><img alt="{_e(alt)}" src="data:{mime};base64,{data}"><figcaption>{_e(alt)}</figcaption></figure>'


def provenance() -> str:
    """What wrote the page: the package's version, the commit when it runs from a git checkout, the date,
    Python and the platform."""
    import datetime
    import platform
    import subprocess
    try:
        from importlib.metadata import version
        ver = version("aresi-cosim")
    except Exception:  # noqa: BLE001 -- run from a checkout that was never installed
        ver = "not installed"
    commit = ""
    try:
        here = Path(__file__).resolve().parent
        done = subprocess.run(["git", "-C", str(here), "rev-parse", "--short=12", "HEAD"], capture_output=True,
                              text=True, timeout=5)
        if done.returncode == 0 and done.stdout.strip():
            dirty = subprocess.run(["git", "-C", str(here), "status", "--porcelain", "--untracked-files=no"],
                                   capture_output=True, text=True, timeout=5).stdout.strip()
            commit = f", commit {done.stdout.strip()}" + (" with local changes" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        pass
    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    return (f"Written by aresi-cosim {ver}{commit} (aresi report) on {now}; Python {platform.python_version()}, "
            f"{platform.system()} {platform.machine()}.")


def _page(title: str, body: list[str], verdict: tuple | None = None) -> str:
    """verdict: (text, good) for the line at the top of the page; good may be "mixed" (no fault, but
    something the reader must see: claims of the reference not reproduced)."""
    top = ""
    if verdict:
        kind = "mixed" if verdict[1] == "mixed" else ("good" if verdict[1] else "bad")
        top = f"<p class=\"verdict {kind}\">{_e(verdict[0])}</p>\n"
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
            f"<title>{_e(title)}</title><style>{STYLE}</style></head><body>\n<h1>{_e(title)}</h1>\n" + top
            + "\n".join(body) + f"\n<p class=\"meta\">{_e(provenance())}</p></body></html>\n")


def _read_json(path: Path):
    try:
        return json.loads(_read_bytes(path.parent, path).decode("utf-8"))
    except (OSError, ValueError) as exc:
        raise InvalidInput(f"{path}: cannot be read as JSON ({exc})") from None


def _run_page(folder: Path) -> str:
    from ..cosim.formats import check_summary
    s = _read_json(folder / "summary.json")
    check_summary(s, folder / "summary.json")
    name = s.get("scenario") or s.get("system") or folder.name
    system = "scenario" not in s and "system" in s  # a run of an SSP system: no roles, no loss of control
    part = "component" if system else "role"
    status = "complete" if s.get("complete") else f"incomplete: {s.get('error')}"
    body = [f"<p class=\"meta\">{_e(folder)} &middot; {_e(s.get('backend', ''))} &middot; {_e(status)} &middot; "
            f"{_num(s.get('stop_time_s'))} s simulated at {_num(s.get('step_size_s'))} s steps in "
            f"{(s.get('wall_time_s') or 0):.1f} s &middot; run {_e(s.get('run_id', '-'))}</p>"]
    rows = []
    for key, label, unit, fmt in OUTCOMES:  # the terminal's labels and precision
        if key not in s:
            continue
        v = s[key]
        if key == "t_loss_of_control_s" and v is None:
            rows.append(("loss of control", "none", ""))
        else:
            rows.append((_e(label.strip()), "-" if v is None else _e(fmt.format(v)), _e(unit)))
    if rows:
        body += ["<h2>Outcomes</h2>", _table(["outcome", "value", "unit"], rows, num_cols=(1,))]
    for key in ("outcomes_note", "stopped"):
        if isinstance(s.get(key), str) and s[key]:
            body.append(f"<p>{_e(s[key][0].upper() + s[key][1:])}.</p>")
    if isinstance(s.get("outcomes"), str):
        body.append(f"<p>Outcomes {_e(s['outcomes'])}.</p>")
    if s.get("final_values"):
        units = s.get("units", {})
        body += ["<h2>Final values</h2>", _table(["signal", "value", "unit"],
                 [(_e(k), _num(v), _e(units.get(k, ""))) for k, v in s["final_values"].items()], num_cols=(1,))]
    v = s.get("variant") or {}
    body.append("<h2>What ran</h2>")
    comps = s.get("components") or {}
    if comps:
        body.append(_table([part, "FMU or model", "file", "sha256"],
                           [(_e(r), _e(c.get("fmu") or c.get("model", "")), _e(c.get("file") or "in process"),
                             f"<code>{_e(c.get('sha256') or '-')}</code>") for r, c in comps.items()]))
    held = s.get("held_inputs") or {}
    if held:
        body.append(_table(["held input", "value"], [(_e(k), _num(x)) for k, x in held.items()], num_cols=(1,)))
    swaps = v.get("swaps") or {}
    if not system:
        body.append(_table([part, "swapped FMU", "sha256"], [(_e(r), _e(w.get("file")), f"<code>{_e(w.get('sha256'))}</code>")
                                                             for r, w in swaps.items()]) if swaps else
                    "<p>No part swapped on the command line: the FMUs above are the scenario's own.</p>")
        over = [(_e(f"{i}.{k}"), _num(x)) for i, xs in (v.get("overrides") or {}).items() for k, x in xs.items()]
        body.append(_table(["parameter", "value"], over, num_cols=(1,)) if over else "<p>No parameter overridden.</p>")
    ended = s.get("terminated_by")
    if isinstance(ended, dict) and ended.get("message"):
        body.append(f"<p>The run ends at t = {_num(ended.get('time_s'))} s: {_e(ended['message'])}.</p>")
    if s.get("events"):
        body.append(_table(["time (s)", "set", "value"], [(_num(e["time_s"]), _e(e["target"]), _num(e["value"]))
                                                           for e in s["events"]], num_cols=(0, 2)))
    if s.get("fmu_sha256") and not comps:  # a summary of before the components table
        body.append(_table(["instance", "FMU sha256"], [(_e(i), f"<code>{_e(h)}</code>")
                                                       for i, h in s["fmu_sha256"].items()]))
    if s.get("fmu_log"):
        body += ["<h2>FMU messages</h2>", _table(["instance", "time (s)", "status", "message"],
                 [(_e(e["instance"]), _num(e.get("time_s")), _e(e["status"]), _e(e["message"]))
                  for e in s["fmu_log"][:50]])]
    figs = [p for p in sorted(folder.iterdir()) if p.suffix.lower() in (".png", ".svg")]
    if figs:
        body.append("<h2>Figures</h2>")
        body += [_image(p, _caption(p)) for p in figs]
    if not s.get("complete"):
        verdict = (f"Incomplete: {s.get('error')}", False)
    elif system:
        asked = f", ended at {ended.get('instance')}'s request" if isinstance(ended, dict) else ""
        verdict = (f"Complete: {_num(s.get('stop_time_s'))} s simulated{asked}.", True)
    elif s.get("t_loss_of_control_s") is not None:
        verdict = (f"Loss of control at {s['t_loss_of_control_s']:g} s; the outcomes below are those up to it.", False)
    elif isinstance(s.get("outcomes"), str):
        verdict = (f"Complete; outcomes {s['outcomes']}.", True)
    else:
        verdict = (f"Complete: {_num(s.get('stop_time_s'))} s flown with no loss of control.", True)
    return _page(f"Run: {name}", body, verdict)


def _montecarlo_page(folder: Path) -> str:
    meta = _read_json(folder / "campaign.json")
    st = _read_json(folder / "statistics.json") if (folder / "statistics.json").is_file() else None
    if st is None:
        raise MissingFile(f"{folder}: no statistics.json (the campaign has not finished: run it again to finish it)")
    loc = st["loss_of_control"]
    ci = loc.get("ci95") or [None, None]
    # every value of a file goes into the page as text made here or escaped: counts as checked whole
    # numbers, rates as numbers
    runs, ok, failed, lost = (_count(x) for x in (st["runs"], st["ok"], st["failed"], loc["count"]))
    rate, lo, hi = (100 * _fraction(x) for x in (loc["rate"], ci[0], ci[1]))
    body = [f"<p class=\"meta\">{_e(folder)} &middot; spec {_e(meta.get('spec_file'))} &middot; seed "
            f"{_e(meta.get('seed'))} &middot; {runs} runs, {ok} ok, {failed} failed</p>",
            "<h2>Loss of control</h2>",
            f"<p>{lost} of {ok} runs ({_short(rate)} %, 95 % Wilson interval {_short(lo)} to {_short(hi)} %).</p>",
            "<h2>Statistics</h2>",
            # the outcome table's names and units, four digits: the table fits a laptop's screen
            f"<p>Over the {ok} runs that finished (an outcome some runs lack says over how many); the 1st and "
            "99th percentiles, and each outcome's name in the files, are in statistics.json.</p>",
            _table(["outcome", "unit", "mean", "std", "p5", "p50", "p95", "min", "max"],
                   [(f"<span title=\"{_e(k)}\">{_e(SUMMARY_LABELS.get(k, k))}</span>"
                     + ("" if str(o["n"]) == ok else f" ({_num(o['n'])} runs)"), _e(o["unit"] or "-"),
                     *(_short(o[q]) for q in ("mean", "std", "p5", "p50", "p95", "min", "max")))
                    for k, o in st["outputs"].items()], num_cols=tuple(range(2, 9)), compact=True)]
    if st.get("sensitivity"):
        body += ["<h2>The inputs that matter most</h2>",
                 "<p>Spearman rank correlation of each dispersed input with each output, largest first.</p>",
                 _table(["input", "output", "rank correlation"],
                        [(_e(r["input"]), _e(r["output"]), _num(r["rho"])) for r in st["sensitivity"][:15]],
                        num_cols=(2,))]
    if st.get("failed_runs"):
        body += ["<h2>Failed runs</h2>", _table(["run", "error"], [(_num(r["index"]), _e(r["error"]))
                                                                   for r in st["failed_runs"][:50]])]
    figs = [p for p in (folder / "histograms.png", folder / "scatter.png") if p.is_file()]
    if figs:
        body.append("<h2>Figures</h2>")
        body += [_image(p, _caption(p)) for p in figs]
    if int(ok) < 30:
        body.insert(1, f"<p class=\"warn\">Only {ok} runs: the percentiles and rank correlations of so few runs "
                       "are rough, and the loss-of-control interval is wide; 30 or more runs give usable ones.</p>")
    verdict = (f"{runs} runs: {lost} lost control ({_num(rate)} %), {failed} failed to run.",
               lost == "0" and failed == "0")
    return _page(f"Monte Carlo campaign: {folder.name}", body, verdict)


def _validation_page(folder: Path) -> str:
    from .studies.validation import ordered, tally, tally_line
    from .studies.validation.common import short
    checks = _read_json(folder / "validation.json")
    count = tally(checks)
    body = [f"<p class=\"meta\">{_e(folder)} &middot; {_e(tally_line(checks))}</p>"]
    missed = [c for c in checks if c["status"] == "not_reproduced"]
    if missed:
        body.append("<p>Not reproduced (claims of the reference the model does not meet; the notes in "
                    "validation.md say why): " + ", ".join(f"<b>{_e(c['id'])}</b>" for c in missed) + "</p>")
    body += [_table(["kind", "status", "check", "source", "reference", "value", "tolerance", "unit"],
                   [(_e(c.get("kind", "")), f"<span class=\"{_e(c['status'])}\">{_e(c['status'].replace('_', ' '))}</span>",
                     f"<b>{_e(c['id'])}</b><br>{_e(c.get('description', ''))}", _e(c.get("source", "")),
                     _e(short(c.get("reference"))), _e(short(c.get("value"))), _e(c.get("tolerance") or ""),
                     _e(c.get("unit", ""))) for c in ordered(checks)])]
    figs = [p for p in sorted(folder.iterdir()) if p.suffix.lower() in (".png", ".svg")]
    if figs:
        body.append("<h2>Figures</h2>")
        body += [_image(p, _caption(p)) for p in figs]
    verdict = (f"{count['fail']} of {len(checks)} checks fail; {count['pass']} pass, {count['not_reproduced']} "
               f"claims of the reference not reproduced, {count['reported']} reported with both numbers.",
               False if count["fail"] else ("mixed" if count["not_reproduced"] else True))
    return _page("Validation against the dissertation", body, verdict)


def write_report(folder: Path) -> Path:
    """DIR/report.html for a run, Monte Carlo or validation folder; InvalidInput for another folder."""
    folder = Path(folder)
    if not folder.is_dir():
        raise MissingFile(f"{folder}: no such folder")
    kinds = (("campaign.json", _montecarlo_page), ("validation.json", _validation_page), ("summary.json", _run_page))
    found = next(((name, make) for name, make in kinds if os.path.lexists(folder / name)), None)
    if found is None:
        raise InvalidInput(f"{folder}: not a results folder (no summary.json, campaign.json or validation.json)")
    name, make = found
    try:
        page = make(folder)
    except UserError:
        raise
    except (KeyError, TypeError, AttributeError, IndexError, ValueError) as exc:
        # the page reads the folder's JSON files as this project writes them: anything else in them
        # is a damaged file, never a reason to fail without saying which
        what = f"lacks {exc}" if isinstance(exc, KeyError) else f"holds a value of the wrong kind ({exc})"
        raise InvalidInput(f"{folder}: a file the report reads is damaged or not of this project: it {what}") \
            from None
    path = folder / "report.html"
    if os.path.lexists(path) and "report.html" not in owned_files(folder):
        raise InvalidInput(f"{path}: there already, and not written by aresi (or changed since); move it away")
    atomic_write(path, page)
    adopt(folder, "report.html")
    return path
