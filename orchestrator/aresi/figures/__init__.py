"""`aresi figures`: every result figure of the dissertation's chapters 2-5 and appendix B that the model
can make, as fig_<chapter>_<number>.png with the dissertation's caption, and figures.json: for each
figure its id, file, caption, what made it, its kind (reproduced, or a stand-in and why) and whether it
agrees with the dissertation (and why not), or, for one not made, why."""

from __future__ import annotations

import json
import textwrap
from pathlib import Path

from . import ascent, axisym, data, linear, rolldrift  # noqa: F401  (each registers its figures)
from ...cosim.errors import UserError
from .captions import CAPTIONS
from .context import Context
from .registry import MAKERS, NOT_MADE, file_name

MANIFEST = "figures.json"


class FigureSelectionError(UserError):
    """--only named a figure the dissertation does not have, or one not made."""


def _order(fig_id: str):
    chapter, number = fig_id.split(".")
    return (chapter.isalpha(), chapter, int(number))


def select(only: list[str] | None) -> list[str]:
    """The ids to draw: all made figures, or those of `only` (ids like 2.12 or B.7, or a chapter like 4)."""
    made = sorted(MAKERS, key=_order)
    if not only:
        return made
    out = []
    for item in only:
        if item in MAKERS:
            out.append(item)
        elif item in NOT_MADE:
            raise FigureSelectionError(f"--only {item}: Figure {item} is not made ({NOT_MADE[item]})")
        elif [i for i in made if i.split(".")[0] == item]:
            out += [i for i in made if i.split(".")[0] == item]
        else:
            raise FigureSelectionError(f"--only {item}: the dissertation has no Figure {item} (ids look like 2.12, "
                                       "B.7, or a chapter: 2, 3, 4, 5, B)")
    return sorted(set(out), key=_order)


def write_figures(out_dir: Path, only: list[str] | None = None, progress=lambda m: None,
                  ctx: Context | None = None) -> list[dict]:
    """Draw the selected figures into out_dir and write the manifest (every figure of the dissertation,
    made here or not, and whether its file is in out_dir); returns the manifest's entries. ctx: the runs
    to draw from, if the caller has them already."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ids = select(only)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    ctx = ctx or Context(progress)
    entries = []
    for fig_id in sorted(CAPTIONS, key=_order):
        caption = CAPTIONS[fig_id]
        if fig_id not in MAKERS:
            entries.append({"id": fig_id, "caption": caption, "made": False, "kind": "not made",
                            "why": NOT_MADE[fig_id], "agrees": None})
            continue
        maker = MAKERS[fig_id]
        entry = {"id": fig_id, "file": file_name(fig_id), "caption": caption, "made_by": maker.made_by,
                 "kind": maker.kind}
        if maker.stand_in:
            entry["stand_in_because"] = maker.stand_in
        entry["agrees"] = not maker.disagrees
        if maker.disagrees:
            entry["disagrees_because"] = maker.disagrees
        if fig_id in ids:
            fig = plt.figure(figsize=maker.size)
            try:
                maker.draw(ctx, fig)
                fig.suptitle(textwrap.fill(f"Figure {fig_id}. {caption}", 100), fontsize=10)
                # about 20 characters of 6-point text to the inch: the footer stays inside a narrow figure,
                # and the axes keep clear of its lines (a 6-point line is about 0.09 in)
                footer = textwrap.fill(f"aresi-cosim: {maker.made_by}", int(19 * maker.size[0]))
                fig.text(0.01, 0.005, footer, fontsize=6, color="0.4", va="bottom")
                fig.tight_layout(rect=(0, 0.01 + 0.09 * (footer.count("\n") + 1) / maker.size[1], 1, 1))
                tmp = out_dir / f".{entry['file']}.part"
                fig.savefig(tmp, dpi=110, format="png")
                tmp.replace(out_dir / entry["file"])
            finally:
                plt.close(fig)
            progress(f"wrote {entry['file']}")
        entry["made"] = (out_dir / entry["file"]).is_file()
        entries.append(entry)
    tmp = out_dir / f".{MANIFEST}.part"
    tmp.write_text(json.dumps(entries, indent=2) + "\n")
    tmp.replace(out_dir / MANIFEST)
    return entries
