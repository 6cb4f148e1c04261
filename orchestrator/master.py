"""The fixed-step master algorithm, independent of how a component is run.

A component is any object with the slave protocol of `backends`:
  inputs, outputs, feedthrough_inputs      (variable names)
  set(names, values), get(names) -> list
  initialize(t0), evaluate(), step(t, h)
Communication points are t0 + n*h (never a running sum).

Jacobi: at each point, resolve direct feedthrough in dependency order, then step
every component with the inputs of that point. Gauss-Seidel: step components in
dependency order, each with the outputs its sources have after their own step.
"""

from __future__ import annotations

import math


from .wiring import Wiring, check_wiring, step_order


class Master:
    def __init__(self, slaves: dict, wiring: Wiring, algorithm: str = "jacobi"):
        if algorithm not in ("jacobi", "gauss-seidel"):
            raise ValueError(f"unknown algorithm {algorithm!r}: use 'jacobi' or 'gauss-seidel'")
        check_wiring(wiring, slaves)
        self.slaves = slaves
        self.wiring = wiring
        self.algorithm = algorithm
        self.order = step_order(wiring, slaves)
        # Per destination, the connected inputs grouped by source, prepared once.
        self.routes: dict[str, list] = {n: [] for n in slaves}
        by_pair: dict[tuple[str, str], list] = {}
        for c in wiring.connections:
            by_pair.setdefault((c.dst, c.src), []).append(c)
        for (dst, src), cs in by_pair.items():
            self.routes[dst].append((
                slaves[src], [c.src_var for c in cs], [c.dst_var for c in cs],
                [float(c.factor) for c in cs], [float(c.offset) for c in cs],
            ))
        # Components fed by a component later in the order (e.g. the vehicle, fed by the controller):
        # their inputs are pulled again once every output of the point is final.
        pos = {n: k for k, n in enumerate(self.order)}
        self.late = [n for n in self.order if any(pos[c.src] > pos[n] for c in wiring.connections if c.dst == n)]

    def _pull_inputs(self, name: str) -> None:
        dst = self.slaves[name]
        for src, src_vars, dst_vars, k, b in self.routes[name]:
            vals = src.get(src_vars)
            dst.set(dst_vars, [v if (kk == 1.0 and bb == 0.0) else v * kk + bb for v, kk, bb in zip(vals, k, b)])

    def initialize(self, t0: float) -> None:
        for (inst, var), value in self.wiring.held_inputs.items():
            self.slaves[inst].set([var], [value])
        for name in self.order:
            self._pull_inputs(name)
            self.slaves[name].initialize(t0)
        for name in self.order:  # a second pass settles outputs that depend on later initialisations
            self._pull_inputs(name)
            self.slaves[name].evaluate()
        for name in self.late:
            self._pull_inputs(name)

    def run(self, t0: float, t_stop: float, h: float, observer=None) -> int:
        """Step from t0 to t_stop; observer(t, master) at every communication point.

        Returns the number of steps taken. The observer may raise StopIteration to end the run.
        """
        if not h > 0 or not math.isfinite(h):
            raise ValueError(f"step size must be a positive finite number of seconds, got {h}")
        if not t_stop > t0:
            raise ValueError(f"stop time {t_stop} s must be after the start time {t0} s")
        n_steps = int(round((t_stop - t0) / h))
        if abs(t0 + n_steps * h - t_stop) > 1e-9 * max(1.0, abs(t_stop)):
            raise ValueError(f"stop time {t_stop} s is not a whole number of {h} s steps after {t0} s")
        self.initialize(t0)
        order = [self.slaves[n] for n in self.order]
        for n in range(n_steps):
            t = t0 + n * h
            if self.algorithm == "jacobi":
                self._resolve_outputs(order)
                if not self._observe(observer, t):
                    return n
                for s in order:
                    s.step(t, h)
            else:
                if not self._observe(observer, t):
                    return n
                for name, s in zip(self.order, order):
                    self._pull_inputs(name)
                    s.evaluate()
                    s.step(t, h)
        self._resolve_outputs(order)
        self._observe(observer, t0 + n_steps * h)
        return n_steps

    def _resolve_outputs(self, order) -> None:
        """Every output of the present point: feedthrough in dependency order, then the late pulls."""
        for name, s in zip(self.order, order):
            self._pull_inputs(name)
            s.evaluate()
        for name in self.late:
            self._pull_inputs(name)

    def _observe(self, observer, t: float) -> bool:
        """Call the observer; False when it asks to stop."""
        if observer is None:
            return True
        try:
            observer(t, self)
        except StopIteration:
            return False
        return True
