"""The Ares-I reference vehicle data set: loads data/ares_i_reference.toml.

Every table there carries its provenance (dissertation eq/table, public-facts.md,
or a fit to a published outcome, with how well it is met). The fitted tables
are written by tools/fit_reference_data.py; see docs/reference_data.md.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

from .aerodynamics import COEFFICIENTS, AeroTables
from .mass_properties import MassProperties
from .propulsion import SolidRocketMotor

DATA_PATH = Path(__file__).parent / "data" / "ares_i_reference.toml"


@dataclass(frozen=True)
class Geometry:
    reference_area_ft2: float
    reference_length_ft: float
    aero_reference_station_ft: float  # X_a, aft of the top
    gimbal_station_ft: float  # X_g
    nozzle_exit_area_ft2: float


@dataclass(frozen=True)
class InitialState:
    position_eci_ft: tuple[float, float, float]
    euler_123_rad: tuple[float, float, float]
    pad_longitude_rad: float  # geographic, for the Earth-fixed frame's Greenwich angle


def load_toml(path: Path = DATA_PATH) -> dict:
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except FileNotFoundError:
        raise FileNotFoundError(f"{path}: reference data file not found") from None
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{path}: malformed TOML ({exc})") from None


class ReferenceData:
    """The parsed data set, as model objects."""

    def __init__(self, path: Path = DATA_PATH):
        d = load_toml(path)
        self.raw = d
        self.path = path
        try:
            g = d["geometry"]
            self.geometry = Geometry(
                g["reference_area_ft2"], g["reference_length_ft"], g["aero_reference_station_ft"],
                g["gimbal_station_ft"], g["nozzle_exit_area_ft2"])
            i = d["initial_state"]
            self.initial = InitialState(
                tuple(i["position_eci_ft"]), tuple(math.radians(v) for v in i["euler_123_deg"]),
                math.radians(i["pad_longitude_deg"]))
            self._prop = d["propulsion"]
            self._mass = d["mass_properties"]
            self._aero = d["aerodynamics"]
            self._base = d["base_force"]
        except KeyError as exc:
            raise ValueError(f"{path}: missing entry {exc}") from None

    def motor(self, thrust_scale: float = 1.0) -> SolidRocketMotor:
        p = self._prop
        return SolidRocketMotor(p["time_s"], p["vacuum_thrust_lbf"], p["mass_flow_slug_s"],
                                self.geometry.nozzle_exit_area_ft2, thrust_scale)

    def mass_properties(self, inertia_scale: float = 1.0, cg_shift_ft: float = 0.0) -> MassProperties:
        m = self._mass
        return MassProperties(
            m["liftoff_mass_slug"], m["propellant_consumed_slug"], m["cg_x_ft"], m["cg_y_ft"], m["cg_z_ft"],
            m["Ixx"], m["Iyy"], m["Izz"], m["Ixy"], m["Ixz"], m["Iyz"], inertia_scale, cg_shift_ft)

    def aero(self, cn_alpha_scale: float = 1.0) -> AeroTables:
        a = self._aero
        cols = {c: a[c] for c in COEFFICIENTS}
        return AeroTables(a["mach"], cols, self._base["altitude_ft"], self._base["force_lbf"], cn_alpha_scale)

    def table(self, section: str) -> dict:
        return self.raw[section]

    def provenance(self) -> dict[str, str]:
        return {k: v.get("provenance", "") for k, v in self.raw.items() if isinstance(v, dict)}
