"""Which figure is drawn by what: makers register themselves with @figure; NOT_MADE says why the
others are not drawn.

A made figure is `reproduced` when it draws what the dissertation's figure shows, the same quantity
from the same kind of run or analysis, so that the two can be laid side by side; it is a `stand-in`
when it draws our counterpart of it instead (our reference data where the dissertation's own curve
is not in its text), and says why. Either way it `agrees` with the dissertation unless what it draws
contradicts what the text or the dissertation's figure says; then it says why (`disagrees`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable


@dataclass(frozen=True)
class Maker:
    id: str
    draw: Callable  # draw(ctx, fig): fills a matplotlib Figure
    made_by: str  # what the figure is drawn from, for the manifest
    size: tuple  # inches
    stand_in: str = ""  # why this is a stand-in for the dissertation's figure; "" when it reproduces it
    disagrees: str = ""  # how the drawing contradicts the dissertation's text or figure; "" when it agrees

    @property
    def kind(self) -> str:
        return "stand-in" if self.stand_in else "reproduced"


MAKERS: dict[str, Maker] = {}


def figure(fig_id: str, made_by: str, size=(8.0, 4.8), stand_in: str = "", disagrees: str = ""):
    def register(draw):
        if fig_id in MAKERS:
            raise ValueError(f"figure {fig_id} registered twice")
        MAKERS[fig_id] = Maker(fig_id, draw, made_by, size, stand_in, disagrees)
        return draw
    return register


def file_name(fig_id: str, fmt: str = "png") -> str:
    return f"fig_{fig_id.replace('.', '_')}.{fmt}"


_DIAGRAM = "a block diagram: no data to draw"
_FRAMES = "an illustration of reference frames: no data to draw"
NOT_MADE = {
    "1.1": "a picture comparing launch vehicles",
    "1.2": "a drawing of the vehicle's configuration",
    "1.3": "a drawing of the mode shapes along the vehicle; the model has the mode slopes and deflections at "
           "the sensor and gimbal stations only (Tables 3.2-3.3), not the shapes",
    "1.4": "a drawing of the mission profile",
    "1.5": "a diagram of the control-structure interaction",
    "2.1": _DIAGRAM,
    "2.2": _FRAMES,
    "2.3": "a photograph of Launch Complex 39B",
    "2.4": _FRAMES,
    "2.5": _FRAMES,
    "3.2": "a drawing of the simplified pitch-plane model",
    "3.5": _DIAGRAM,
    "3.6": "a drawing of the flexible structure",
    "3.7": _DIAGRAM,
    "3.13": _DIAGRAM,
    "3.14": _DIAGRAM,
    "3.15": _DIAGRAM,
    "3.18": _DIAGRAM,
    "3.20": _DIAGRAM,
    "4.4": _DIAGRAM,
    "4.26": _DIAGRAM,
}
