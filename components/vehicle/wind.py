"""Winds: zero by default; a parameterised design wind profile with an optional 1-cosine gust.

The profile follows the shape of the synthetic design winds used for launch
vehicles (NASA-HDBK-1001 2.2.5.5.1; public-facts.md, Winds): a scalar speed
that builds up through a shear layer to a peak in the jet-stream region, then
decays above it, plus an embedded discrete 1-cosine gust. Numbers are
parameters, not data: the handbook profile was not available here.

The wind is horizontal, in the Earth-fixed frame, and blows *from* the given
azimuth (meteorological convention): a wind from 270 deg (west) pushes east.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class WindProfile:
    """Speed vs altitude. All speeds ft/s, altitudes ft, azimuth rad from north."""

    peak_speed: float = 0.0
    peak_altitude: float = 40_000.0
    shear_thickness: float = 20_000.0  # the speed rises from `surface_speed` to the peak over this layer
    decay_thickness: float = 30_000.0  # and falls back to zero over this layer above the peak
    surface_speed: float = 0.0
    from_azimuth: float = 3 * math.pi / 2
    gust_speed: float = 0.0
    gust_center_altitude: float = 40_000.0
    gust_thickness: float = 2_000.0  # full width of the 1-cosine gust

    def speed(self, h: float) -> float:
        """Scalar wind speed (ft/s) at geodetic altitude h (ft)."""
        if self.peak_speed == 0.0 and self.surface_speed == 0.0 and self.gust_speed == 0.0:
            return 0.0
        base_start = self.peak_altitude - self.shear_thickness
        if h <= 0.0:
            v = self.surface_speed
        elif h < base_start:
            v = self.surface_speed + (self.peak_speed - self.surface_speed) * 0.5 * (h / base_start) if base_start > 0 else self.peak_speed
        elif h <= self.peak_altitude:
            v0 = self.surface_speed + 0.5 * (self.peak_speed - self.surface_speed)
            v = v0 + (self.peak_speed - v0) * (h - base_start) / self.shear_thickness
        elif h <= self.peak_altitude + self.decay_thickness:
            v = self.peak_speed * (1.0 - (h - self.peak_altitude) / self.decay_thickness)
        else:
            v = 0.0
        half = 0.5 * self.gust_thickness
        dh = h - (self.gust_center_altitude - half)
        if self.gust_speed != 0.0 and 0.0 <= dh <= self.gust_thickness:
            v += 0.5 * self.gust_speed * (1.0 - math.cos(2.0 * math.pi * dh / self.gust_thickness))
        return v

    def east_north(self, h: float) -> tuple[float, float]:
        """(east, north) components (ft/s) of the wind velocity at altitude h."""
        v = self.speed(h)
        if v == 0.0:
            return 0.0, 0.0
        # Blowing from azimuth A means moving toward A + 180 deg.
        return -v * math.sin(self.from_azimuth), -v * math.cos(self.from_azimuth)
