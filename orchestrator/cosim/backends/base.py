"""What both backends share: value-reference lookup prepared once per name list, parameter setting."""

from __future__ import annotations

from ..values import check_value


class SlaveBase:
    """The part of the contract (component.py) both backends implement alike; each backend
    implements the calls themselves."""

    name: str
    vr: dict
    types: dict

    def set(self, names, values) -> None:
        raise NotImplementedError

    def get(self, names) -> list:
        raise NotImplementedError

    def enter_initialization(self, t0: float) -> None:
        raise NotImplementedError

    def exit_initialization(self) -> None:
        raise NotImplementedError

    def _refs(self, names):
        """(value references, types) of a list of names, cached: the master asks for the same lists
        at every step."""
        key = tuple(names)
        r = self._cache.get(key)
        if r is None:
            r = ([self.vr[n] for n in names], [self.types[n] for n in names])
            self._cache[key] = r
        return r

    def _groups(self, names):
        """[(type, positions, value references)] of a list of names, one entry per type, cached: a
        list of mixed types is read with one call per type, not one per variable."""
        key = ("groups", tuple(names))
        r = self._cache.get(key)
        if r is None:
            vrs, types = self._refs(names)
            r = [(t, [i for i, u in enumerate(types) if u == t], [vr for vr, u in zip(vrs, types) if u == t])
                 for t in dict.fromkeys(types)]
            self._cache[key] = r
        return r

    def reader(self, names):
        """A callable returning the present values of `names`, prepared once for the hot loop."""
        names = list(names)
        return lambda: self.get(names)

    def writer(self, names):
        """A callable setting `names` from a sequence of values, prepared once for the hot loop."""
        names = list(names)
        return lambda values: self.set(names, values)

    def initialize(self, t0: float) -> None:
        """Set up the experiment at t0, then enter and leave initialization mode (a master that wires
        several slaves calls the two halves itself, reading outputs in between)."""
        self.enter_initialization(t0)
        self.exit_initialization()

    def set_parameters(self, values: dict) -> None:
        """Set start values before initialisation, each checked (values.check_value) for the route
        'start'. A System also knows the connections (System.set_start_values)."""
        for n, v in values.items():
            self.set([n], [check_value(self, n, v, "start", f"{self.name}.{n}")])
