"""Bending modes (eq 2.56), integrated exactly over a step with the force held (zero-order hold).

eta_i'' + 2 zeta w_i eta_i' + w_i^2 eta_i = sum_k Phi[k, i] F_k,  F = F_rkt (body axes, lbf)

Each mode's (eta, eta_dot) update is x+ = Ad x + Bd u with Ad = e^{A h} and Bd = int_0^h e^{A s} ds B,
computed from the matrix exponential of the augmented 3x3 system and cached per step size, so the
result does not depend on the communication step.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.linalg import expm

DATA_PATH = Path(__file__).parent / "data" / "bending_modes.toml"
N_MODES = 6


@dataclass(frozen=True)
class ModeData:
    frequency: np.ndarray  # rad/s, per mode
    zeta: float
    phi: np.ndarray  # 3 x 6
    psi: np.ndarray  # 3 x 6, rad per unit modal displacement
    plane: tuple[str, ...]


def load_modes(path: Path = DATA_PATH) -> ModeData:
    with open(path, "rb") as f:
        d = tomllib.load(f)
    phi = np.array(d["phi"], dtype=float)
    psi = np.array(d["psi"], dtype=float) * d.get("psi_scale", 1.0)
    w = np.array(d["frequency_rad_s"], dtype=float)
    if phi.shape != (3, N_MODES) or psi.shape != (3, N_MODES) or w.shape != (N_MODES,):
        raise ValueError(f"{path}: phi and psi must be 3 x {N_MODES}, frequency_rad_s {N_MODES} long")
    return ModeData(w, float(d["damping_ratio"]), phi, psi, tuple(d["mode_plane"]))


def zoh_mode(w: float, zeta: float, h: float) -> tuple[np.ndarray, np.ndarray]:
    """(Ad 2x2, Bd 2) of one mode over a step h with the modal force held."""
    m = np.zeros((3, 3))
    m[0, 1] = 1.0
    m[1, 0] = -w * w
    m[1, 1] = -2.0 * zeta * w
    m[1, 2] = 1.0
    e = expm(m * h)
    return e[:2, :2], e[:2, 2]


class ModalDynamics:
    """The six modes' states and their exact discrete update."""

    def __init__(self, frequency: np.ndarray, zeta: float, phi: np.ndarray):
        self.w = np.asarray(frequency, dtype=float)
        self.zeta = zeta
        self.phi = np.asarray(phi, dtype=float)
        self.eta = np.zeros(N_MODES)
        self.eta_dot = np.zeros(N_MODES)
        self._cache: dict = {}
        self._last = (None, None)

    def _discrete(self, h: float):
        """The entries of the six modes' (Ad, Bd) for step h as contiguous rows: (a00, a01, a10, a11,
        b0, b1)."""
        if h == self._last[0]:  # a fixed-step master asks for one h throughout
            return self._last[1]
        key = round(h, 15)
        d = self._cache.get(key)
        if d is None:
            mats = [zoh_mode(w, self.zeta, h) for w in self.w]
            ad, bd = np.array([m[0] for m in mats]), np.array([m[1] for m in mats])
            d = tuple(np.ascontiguousarray(a) for a in
                      (ad[:, 0, 0], ad[:, 0, 1], ad[:, 1, 0], ad[:, 1, 1], bd[:, 0], bd[:, 1]))
            if len(self._cache) > 16:
                self._cache.clear()
            self._cache[key] = d
        self._last = (h, d)
        return d

    def modal_force(self, force_b) -> np.ndarray:
        return self.phi.T @ np.asarray(force_b, dtype=float)

    def step(self, force_b, h: float) -> None:
        a00, a01, a10, a11, b0, b1 = self._discrete(h)
        u = self.modal_force(force_b)
        e, ed = self.eta, self.eta_dot
        self.eta = a00 * e + a01 * ed + b0 * u
        self.eta_dot = a10 * e + a11 * ed + b1 * u
