"""U.S. Standard Atmosphere 1976 (density, pressure, speed of sound), from a table.

The table is generated from the `ussa1976` package by
tools/make_atmosphere_table.py (every 100 ft to 300,000 ft, geometric
altitude); tests hold it to the package and to published 1976 values.
Pressure and density are interpolated in their logarithm.
"""

from __future__ import annotations

from pathlib import Path

from ..common.tables import UniformTable, read_csv_columns

TABLE_PATH = Path(__file__).parent / "data" / "us1976_atmosphere.csv"


class StandardAtmosphere:
    """rho (slug/ft^3), p (psf) and a (ft/s) at geometric altitude h (ft).

    Below 0 ft the sea-level values are returned; above 300,000 ft the top row.
    """

    def __init__(self, path: Path = TABLE_PATH):
        cols = read_csv_columns(path)
        h = cols["altitude_ft"]
        dx = h[1] - h[0]
        self.top_ft = float(h[-1])
        self._t = UniformTable(
            h[0], dx,
            {"rho": cols["density_slug_ft3"], "p": cols["pressure_psf"], "a": cols["speed_of_sound_ft_s"],
             "T": cols["temperature_K"]},
            log_cols=("rho", "p"),
        )

    def __call__(self, h_ft: float) -> tuple[float, float, float]:
        """(density slug/ft^3, pressure psf, speed of sound ft/s)."""
        t = self._t
        i, w = t.index(h_ft)
        return t.value("rho", i, w), t.value("p", i, w), t.value("a", i, w)

    def temperature_K(self, h_ft: float) -> float:
        i, w = self._t.index(h_ft)
        return self._t.value("T", i, w)
