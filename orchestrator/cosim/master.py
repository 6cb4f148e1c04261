"""The fixed-step master algorithm, independent of how a component is run.

A component is any object that keeps the contract of component.py (Component: names, units, set,
get, enter_initialization, exit_initialization, evaluate, step; optionally PreparedAccess's reader
and writer for the hot loop), in the call order written there. Communication points are t0 + n*h
(never a running sum). A component with rate m steps every m base steps, with step m*h, and its
inputs are set only at its own points.

What happens at one point is the algorithm's (algorithms.py): Jacobi resolves direct feedthrough in
dependency order, then steps every component with the inputs of that point; Gauss-Seidel steps
components in dependency order, each with the outputs its sources have after their own step.

Connections convert units from the FMUs' own unit definitions (units.py) and then apply
the connection's linear transformation: dst = factor * convert(src) + offset.
Events set a held (unconnected) input or a tunable parameter at the first communication
point at or after their time, before that point's outputs are resolved.
"""

from __future__ import annotations

import math
import operator
import signal
import threading
from dataclasses import dataclass, field, replace

from . import interrupts
from .algorithms import Algorithm, algorithm_of
from .component import Component
from .units import conversion
from .wiring import Wiring, WiringError, check_wiring, step_order
from .errors import InvalidInput, RunFailed, TerminateRequest, did_you_mean
from .values import check_value


class StepTimeout(RunFailed):
    """A component's step did not return within the configured wall-clock time."""


@dataclass(frozen=True)
class Event:
    time: float
    instance: str
    variable: str
    value: float
    where: str = field(default="", compare=False)  # the origin as the user wrote it, e.g. "run.toml: events[2]"

    def __str__(self):
        value = f"{self.value:g}" if isinstance(self.value, (int, float)) and not isinstance(self.value, bool) \
            else repr(self.value)
        return f"t = {self.time:g} s: {self.instance}.{self.variable} = {value}"


class Master:
    def __init__(self, slaves: dict[str, Component], wiring: Wiring, algorithm: str | Algorithm = "jacobi", rates: dict | None = None,
                 events: list | None = None, step_timeout: float | None = None, reads: dict | None = None):
        """reads: {instance: [variables]} an observer will ask for through read() (a recorder), read with
        the connections' outputs in one call."""
        self.algorithm = algorithm_of(algorithm)
        self.slaves = slaves
        self.wiring = wiring
        self._check_held({(c.dst, c.dst_var) for c in wiring.connections})
        check_wiring(wiring, slaves)
        self.warnings: list[str] = []
        self.order = step_order(wiring, slaves, self.warnings)
        self.rates = {n: 1 for n in slaves}
        for n, m in (rates or {}).items():
            if n not in slaves:
                raise WiringError(f"rate for unknown instance {n!r}")
            if int(m) != m or m < 1:
                raise WiringError(f"{n}: rate must be a whole number of base steps >= 1, got {m}")
            self.rates[n] = int(m)
        # One reader per source of every output any connection takes from it, and one writer per
        # destination of all its connected inputs, prepared once. A source's values are read once and
        # kept until it changes (its inputs are set, it is evaluated or steps, an event sets it): a
        # point costs one get per source and one set per pull, not one of each per connection pair,
        # and every value is the one a fresh read would give.
        src_vars: dict[str, list] = {}
        wanted = [(c.src, c.src_var) for c in wiring.connections]
        wanted += [(inst, v) for inst, names in (reads or {}).items() for v in names]
        for inst, var in wanted:
            if var not in src_vars.setdefault(inst, []):
                src_vars[inst].append(var)
        self._read_pos = {inst: {v: k for k, v in enumerate(names)} for inst, names in src_vars.items()}
        self._readers = {src: _reader(slaves[src], names) for src, names in src_vars.items()}
        self._values: dict[str, list] = {}
        self.routes: dict[str, tuple | None] = {n: None for n in slaves}
        by_pair: dict[tuple[str, str], list] = {}
        for c in wiring.connections:
            by_pair.setdefault((c.dst, c.src), []).append(c)
        parts: dict[str, list] = {}
        for (dst, src), cs in by_pair.items():
            ks, bs = [], []
            for c in cs:
                k, b = conversion(_unit_def(slaves[src], c.src_var), _unit_def(slaves[dst], c.dst_var),
                                  f"connection {c}", _relative(slaves[src], slaves[dst], c)) \
                    if c.convert_units else (1.0, 0.0)
                ks.append(float(c.factor) * k)
                bs.append(float(c.factor) * b + float(c.offset))
            identity = all(k == 1.0 and b == 0.0 for k, b in zip(ks, bs))
            parts.setdefault(dst, []).append((src, [src_vars[src].index(c.src_var) for c in cs],
                                              None if identity else (ks, bs), [c.dst_var for c in cs]))
        for dst, ps in parts.items():
            self.routes[dst] = (_writer(slaves[dst], [v for *_, names in ps for v in names]),
                                [(src, picker(idx), lin) for src, idx, lin, _ in ps])
        # Components fed by a component later in the order (e.g. the vehicle, fed by the controller):
        # their inputs are pulled again once every output of the point is final.
        pos = {n: k for k, n in enumerate(self.order)}
        self.late = [n for n in self.order if any(pos[c.src] > pos[n] for c in wiring.connections if c.dst == n)]
        self._late_pos = [pos[n] for n in self.late]
        self.events = sorted(events or [], key=lambda e: e.time)
        connected = {(c.dst, c.dst_var) for c in wiring.connections}
        self.events = [self._check_event(e, connected) for e in self.events]
        self.applied_events: list[tuple[float, Event]] = []
        if step_timeout is not None and not (math.isfinite(step_timeout) and step_timeout > 0):
            raise InvalidInput(f"step timeout must be a positive number of seconds, got {step_timeout}")
        self.step_timeout = step_timeout
        # {"instance", "time_s", "message", "last_successful_time_s"} when a component asked to end
        self.terminated: dict | None = None

    def _check_event(self, e: Event, connected) -> Event:
        """The event with its value checked for the route 'event' (values.check_value)."""
        where = e.where or f"event ({e})"
        if e.instance not in self.slaves:
            raise WiringError(f"{where}: unknown instance {e.instance!r}{did_you_mean(e.instance, self.slaves)}")
        if not math.isfinite(e.time):
            raise WiringError(f"{where}: the time must be a finite number of seconds, got {e.time}")
        value = check_value(self.slaves[e.instance], e.variable, e.value, "event", where,
                            connected=(e.instance, e.variable) in connected, instance=e.instance)
        return replace(e, value=value)

    def _check_held(self, connected) -> None:
        """Each held input's value checked for the route 'held' (values.check_value)."""
        for (inst, var), value in list(self.wiring.held_inputs.items()):
            where = self.wiring.origins.get((inst, var)) or f"held input {inst}.{var}"
            if inst not in self.slaves:
                raise WiringError(f"{where}: unknown instance {inst!r}{did_you_mean(inst, self.slaves)}")
            self.wiring.held_inputs[(inst, var)] = check_value(self.slaves[inst], var, value, "held", where,
                                                               connected=(inst, var) in connected, instance=inst)

    def _pull_inputs(self, name: str) -> None:
        """Set a component's connected inputs from its sources' present outputs, in one call."""
        route = self.routes[name]
        if route is None:
            return
        write, parts = route
        known = self._values
        values = []
        for src, pick, lin in parts:
            got = known.get(src)  # read(src), inlined: this runs for every component at every point
            if got is None:
                got = known[src] = list(self._readers[src]())
            if lin is None:
                values += pick(got)
            else:
                values += [v * k + b for v, k, b in zip(pick(got), *lin)]
        write(values)
        known.pop(name, None)  # its feedthrough outputs follow its new inputs

    def read(self, name: str) -> list:
        """The present values of a component's outputs that connections or `reads` take, in the order of
        positions(); read once per change of the component."""
        got = self._values.get(name)
        if got is None:
            got = self._values[name] = list(self._readers[name]())
        return got

    def positions(self, name: str, variables) -> list[int] | None:
        """Where each variable is in read(name), or None if one was not asked for at construction."""
        pos = self._read_pos.get(name, {})
        return [pos[v] for v in variables] if all(v in pos for v in variables) else None

    def _changed(self, name: str) -> None:
        """A component stepped, was evaluated or had a value set: its outputs must be read again."""
        self._values.pop(name, None)

    def initialize(self, t0: float) -> None:
        self._values.clear()
        for (inst, var), value in self.wiring.held_inputs.items():
            self.slaves[inst].set([var], [value])
        # Every FMU enters initialization mode before any output is read: FMI 2.0 allows fmi2GetReal
        # from initialization mode on, and an FMU later in the order is read by an earlier one.
        for name in self.order:
            self.slaves[name].enter_initialization(t0)
        for name in self.order:
            self._pull_inputs(name)
            self.slaves[name].exit_initialization()
            self._changed(name)
        for name in self.order:  # a second pass settles outputs that depend on later initialisations
            self._pull_inputs(name)
            self.slaves[name].evaluate()
            self._changed(name)
        for name in self.late:
            self._pull_inputs(name)

    def run(self, t0: float, t_stop: float, h: float, observer=None) -> int:
        """Step from t0 to t_stop; observer(t, master) at every communication point.

        Returns the number of steps taken. The observer may raise StopIteration to end the run.
        """
        if not h > 0 or not math.isfinite(h):
            raise InvalidInput(f"step size must be a positive finite number of seconds, got {h}")
        if not math.isfinite(t_stop) or not t_stop > t0:
            raise InvalidInput(f"stop time {t_stop} s must be after the start time {t0} s")
        n_steps = int(round((t_stop - t0) / h))
        if abs(t0 + n_steps * h - t_stop) > 1e-9 * max(1.0, abs(t_stop)):
            raise InvalidInput(f"stop time {t_stop} s is not a whole number of {h} s steps after {t0} s")
        for name, m in self.rates.items():
            if n_steps % m:
                raise InvalidInput(f"{name}: rate {m} does not divide the {n_steps} steps to the stop time")
        if self.step_timeout is None:
            return self._run(t0, t_stop, h, n_steps, observer)
        # The timeout interrupts the main thread with SIGALRM. It reaches FMUs that run Python
        # (pythonfmu) or return to the host; a compiled FMU stuck in C is beyond a signal's reach.
        if threading.current_thread() is not threading.main_thread():
            raise InvalidInput("a step timeout needs the main thread (it uses SIGALRM); run without it here")
        self._names = {id(s): n for n, s in self.slaves.items()}
        self._fired = False

        def on_alarm(signum, frame):
            self._fired = True
            raise StepTimeout("step timeout")
        old = signal.signal(signal.SIGALRM, on_alarm)
        try:
            return self._run(t0, t_stop, h, n_steps, observer)
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, old)

    def _step(self, s, t: float, h: float) -> None:
        """One component's step under the wall-clock timeout (used only when one is set)."""
        self._fired = False
        signal.setitimer(signal.ITIMER_REAL, self.step_timeout or 0.0)
        try:
            s.step(t, h)
        except BaseException:
            # The alarm's exception may come back wrapped: raised inside a pythonfmu FMU it
            # becomes fmi2Fatal, which the backend reports as an FMU error.
            if self._fired:
                raise StepTimeout(f"{self._names.get(id(s), '?')}: fmi2DoStep at t = {t:g} s did not return "
                                  f"within the step timeout of {self.step_timeout:g} s") from None
            raise
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)

    def _run(self, t0, t_stop, h, n_steps, observer) -> int:
        interrupts.raised_during()
        interrupts.enter()
        try:
            return self._steps(t0, t_stop, h, n_steps, observer)
        except RunFailed as exc:
            # an interrupt raised inside an FMU's call comes back as that FMU's failure
            signal_exc = interrupts.raised_during()
            if signal_exc is not None:
                raise type(signal_exc)(f"{signal_exc} (inside a component's call: {exc})") from None
            raise
        finally:
            interrupts.end_run()

    def _steps(self, t0, t_stop, h, n_steps, observer) -> int:
        pending = list(self.events)
        self._event_tol = 1e-9 * h  # an event due at t0 + n*h is applied at that point, not the next
        timed = self._step if self.step_timeout is not None else None
        self._request: TerminateRequest | None = None

        def step(s, t, h):
            try:
                if timed is None:
                    s.step(t, h)
                else:
                    timed(s, t, h)
            except TerminateRequest as req:
                if not req.completed:
                    raise
                # the step completed: the others make theirs too, and the point after it ends the run
                if self._request is None:
                    self._request = req

        self.initialize(t0)
        names = list(self.order)
        order = [self.slaves[n] for n in names]
        rates = [self.rates[n] for n in names]
        multirate = any(m != 1 for m in rates)
        try:
            return self._loop(t0, h, n_steps, observer, pending, step, names, order, rates, multirate)
        except TerminateRequest as req:
            # the point the run ends at was recorded before the step that asked
            self._ended_by(req)
            return int(round((req.time_s - t0) / h))

    def _ended_by(self, req: TerminateRequest) -> None:
        self.terminated = {"instance": req.instance, "time_s": req.time_s, "message": req.message,
                           "last_successful_time_s": req.last_successful_time_s}

    def _loop(self, t0, h, n_steps, observer, pending, step, names, order, rates, multirate) -> int:
        check = interrupts.check
        point = self.algorithm.point
        for n in range(n_steps):
            t = t0 + n * h
            if n:
                check(t)  # an interrupt ends the run here, once the previous point is recorded
            if pending and pending[0].time <= t + self._event_tol:
                pending = self._apply_events(pending, t)
            due = [n % m == 0 for m in rates] if multirate else None
            if not point(self, t, h, due, observer, step, names, order, rates):
                return n
            req = self._request
            if req is not None:
                self._ended_by(req)
                if abs(req.time_s - (t + h)) > self._event_tol:  # a slower component's step: its end is no point
                    self.terminated = {**(self.terminated or {}), "time_s": t}
                    return n
                self._resolve_outputs(order, None)
                self._observe(observer, t + h)
                return n + 1
        self._resolve_outputs(order, None)
        self._observe(observer, t0 + n_steps * h)
        return n_steps

    def _apply_events(self, pending: list, t: float) -> list:
        k = 0
        while k < len(pending) and pending[k].time <= t + self._event_tol:
            e = pending[k]
            self.slaves[e.instance].set([e.variable], [e.value])
            self._changed(e.instance)
            self.applied_events.append((t, e))
            k += 1
        return pending[k:]

    def _resolve_outputs(self, order, due) -> None:
        """Every output of the present point: feedthrough in dependency order, then the late pulls.
        A component between its own communication points keeps the inputs of its last point."""
        for k, (name, s) in enumerate(zip(self.order, order)):
            if due is None or due[k]:
                self._pull_inputs(name)
                s.evaluate()
                self._changed(name)
        for name, k in zip(self.late, self._late_pos):
            if due is None or due[k]:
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


def picker(idx: list):
    """got -> the values at positions idx, as a sequence (one C call, where a comprehension is a loop)."""
    if len(idx) == 1:
        k = idx[0]
        return lambda got: (got[k],)
    return operator.itemgetter(*idx)


def _reader(slave, names):
    if hasattr(slave, "reader"):
        return slave.reader(names)
    return lambda: slave.get(names)


def _writer(slave, names):
    if hasattr(slave, "writer"):
        return slave.writer(names)
    return lambda values: slave.set(names, values)


def _relative(src, dst, c) -> bool:
    """Whether the connection carries a relative quantity (a difference); refused when only one end
    declares it so: a difference and an absolute value are different quantities."""
    a = c.src_var in (getattr(src, "relative", None) or ())
    b = c.dst_var in (getattr(dst, "relative", None) or ())
    if a != b:
        rel, absolute = (f"{c.src}.{c.src_var}", f"{c.dst}.{c.dst_var}") if a else (f"{c.dst}.{c.dst_var}",
                                                                                   f"{c.src}.{c.src_var}")
        raise WiringError(f"connection {c}: {rel} is a relative quantity (relativeQuantity=\"true\": a difference) "
                          f"and {absolute} is not")
    return a


def _unit_def(slave, var):
    defs = getattr(slave, "unit_defs", None)
    if not defs:
        return None
    u = slave.units.get(var)
    return defs.get(u) if u else None
