"""How the master moves its components over one communication point: one class per algorithm, behind
one interface, so that another (an adaptive step with state rollback, say) is a class, not a branch.

The master (master.py) owns the loop over the points t0 + n*h and what is the same for every
algorithm: events due at a point are applied first, then the algorithm's `point` runs, then the
next point. `point` must, in some order:

- bring every component's inputs up to date and have the observer (the recorder) see the
  outputs of the point: `master._observe(observer, t)`, whose False ends the run there;
- step each component that is due at this point (`due[k]`, or all when `due` is None) by
  `h * rates[k]` through `step(component, t, h)`, and tell the master it changed
  (`master._changed(name)`), so that its outputs are read again.

Components between their own points (multirate) keep the inputs of their last point.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from .errors import InvalidInput


class Algorithm:
    """One communication point of a fixed-step co-simulation (see the module's text)."""

    name = ""

    def point(self, master, t: float, h: float, due: Sequence[bool] | None, observer, step: Callable,
              names: Sequence[str], order: Sequence, rates: Sequence[int]) -> bool:
        """Advance every due component from t to its next point; False when the observer asked to stop
        at t (nothing stepped then)."""
        raise NotImplementedError


class Jacobi(Algorithm):
    """Every output of the point is resolved first (direct feedthrough in dependency order), the
    observer sees them, then every due component steps with the inputs of that point."""

    name = "jacobi"

    def point(self, master, t, h, due, observer, step, names, order, rates) -> bool:
        master._resolve_outputs(order, due)
        if not master._observe(observer, t):
            return False
        for k, s in enumerate(order):
            if due is None:
                step(s, t, h)
            elif due[k]:
                step(s, t, h * rates[k])
            else:
                continue
            master._changed(names[k])
        return True


class GaussSeidel(Algorithm):
    """The observer sees the point, then components step in dependency order, each with the outputs
    its sources have after their own step at this point."""

    name = "gauss-seidel"

    def point(self, master, t, h, due, observer, step, names, order, rates) -> bool:
        if not master._observe(observer, t):
            return False
        for k, (name, s) in enumerate(zip(names, order)):
            if due is not None and not due[k]:
                continue
            master._pull_inputs(name)
            s.evaluate()
            step(s, t, h * rates[k])
            master._changed(name)
        return True


ALGORITHMS: dict[str, type[Algorithm]] = {a.name: a for a in (Jacobi, GaussSeidel)}


def algorithm_of(choice: str | Algorithm) -> Algorithm:
    """The algorithm a name ('jacobi', 'gauss-seidel') or an instance stands for."""
    if isinstance(choice, Algorithm):
        return choice
    if choice not in ALGORITHMS:
        raise InvalidInput(f"unknown algorithm {choice!r}: use " + " or ".join(repr(n) for n in ALGORITHMS))
    return ALGORITHMS[choice]()
