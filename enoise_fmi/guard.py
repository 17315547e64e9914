"""A pythonfmu 0.7 slave base class that fails safely and enforces the FMI 2.0 call sequence.

What pythonfmu 0.7 does with a slave's Python code (read from its C++ wrapper
``PySlaveInstance.cpp`` and ``cppfmu`` ``fmi_functions.cpp``, PythonFMU on GitHub):

- a Python exception in any call becomes ``cppfmu::FatalError`` -> **fmi2Fatal**; before it
  throws, ``handle_py_exception`` calls ``cleanPyObject()``, which drops the wrapper's
  references to the slave instance, its class and its log list *without forgetting the
  pointers*; ``fmi2FreeInstance`` drops them once more. The instance then lives on only
  through its own reference cycles (``register_variable``'s getter closures) until the cyclic
  garbage collector frees it, and the next fmi2 call on it reads freed memory. A master that
  goes on calling an instance after fmi2Fatal (Ecos does) crashes at a random later call;
- the return value of ``do_step`` is the only status a slave controls: ``False`` gives
  **fmi2Discard**; the return values of every other method are ignored (fmi2OK). So a
  pythonfmu 0.7 FMU cannot answer **fmi2Error** at all;
- ``get_real``/``get_string`` results are read item by item without a length check: a
  shorter list is a NULL dereference;
- every logged text is passed to the host's logger as its printf *format* (FMI 2.0 section
  2.1.5, ``fmi2CallbackLogger``): a ``%`` in it reads (``%s``) or writes (``%n``) arbitrary
  memory in the host.

:class:`GuardedSlave` therefore

- escapes ``%`` as ``%%`` in every message it logs;
- checks the FMI 2.0 call sequence (section 4.2.4, state machine of a co-simulation slave):
  a call out of sequence is refused with an error-level log message naming the call and the
  state (doStep answers fmi2Discard; calls whose status pythonfmu fixes at fmi2OK do nothing);
- refuses, naming the limits of :mod:`enoise_fmi.ranges`, parameters out of range at
  fmi2ExitInitializationMode (fmi2Fatal, see below) and inputs out of range at fmi2DoStep
  (fmi2Discard; the step is not taken, the instance stays usable);
- refuses a communication step that is not finite or not > 0, a current time that is not
  finite or does not continue the previous step, and a step longer than the class's
  ``max_step`` [s] (fmi2Discard: a master may retry with a shorter step);
- refuses setting outputs, fixed parameters after initialisation, unknown value references,
  and any set after terminate;
- turns an exception in ``do_step`` into fmi2Discard with the reason logged; the instance then
  stays failed (every later doStep is refused) because its state may be half advanced;
- lets an exception in ``exit_initialization_mode`` or ``terminate`` through once (fmi2Fatal,
  the only failure status pythonfmu gives there), after taking two extra references on the
  instance, its class and its log list so that pythonfmu's two over-releases cannot free them:
  every later call on the instance (get, set, doStep, terminate, free) is then safe;
- saves and restores the whole instance as FMU state (fmi2Get/SetFMUstate, and serialized
  with cloudpickle, which the models' module references and closures need), hidden model
  state included (pythonfmu's default saves registered
  variables only);
- with ``init_preview = True``, computes the outputs in initialisation mode when a master reads
  them (FMI 2.0 ``initial="calculated"``): the subclass's ``exit_initialization_mode`` is run on
  the current parameters and inputs with its messages held back, and a failure there (inputs a
  master has not set yet) keeps the previous values;
- takes its start values from its own ``modelDescription.xml`` (the ``start`` of every
  parameter and input, FMI 2.0 or 3.0 layout) right after the subclass's ``__init__``, so an
  FMU whose model description was rewritten with other start values (the FMUs inside an
  exported SSP carry the scenario's parameters and the inputs' initial values there) starts
  from them in any master, including one that applies no ParameterBinding and cannot set a
  String (fmpy's ``simulate_ssp``). An FMU built by ``orchestrator.build`` has the subclass's
  own defaults there, so for it this changes nothing;
- adds the fixed Boolean parameter :data:`ZERO_INPUTS_PARAMETER` (default false). When true,
  and at the *first* fmi2DoStep every input the master set after fmi2ExitInitializationMode
  is exactly zero (0.0, 0, false) while at least one of them was not zero at
  fmi2ExitInitializationMode, the FMU takes these inputs as not set (fmpy's ``simulate_ssp``
  0.3 feeds 0.0 into every connector before its first exchange) and steps with the values
  they had at fmi2ExitInitializationMode, logging a warning that names them. Any other input,
  and every later step, is checked and used as given: a physically impossible input (0 Pa) is
  still refused.

Subclasses write ``setup_experiment``, ``enter_initialization_mode``,
``exit_initialization_mode``, ``do_step`` and ``terminate`` as for pythonfmu; the class wraps
them (``__init_subclass__``).
"""

from __future__ import annotations

import math
import pickle
from collections import deque

from pythonfmu import Fmi2Slave
from pythonfmu.enums import Fmi2Causality, Fmi2Status, Fmi2Variability
from pythonfmu.variables import Boolean, Integer, Real, String

from enoise_fmi.ranges import choices_of, ranges_of

__all__ = ["GuardedSlave", "FmuFailure", "escape_log_text", "model_description_starts",
           "TIME_TOLERANCE", "ZERO_INPUTS_PARAMETER"]

#: Relative tolerance on the continuity of communication points (a master that accumulates
#: t += h drifts by ~1e-16 per step).
TIME_TOLERANCE = 1e-9

#: Name of the guard's own Boolean parameter (module docstring): zero inputs at the first step
#: are inputs a master did not set.
ZERO_INPUTS_PARAMETER = "zero_first_inputs_are_unset"
_ZERO_INPUTS_DESCRIPTION = ("true: inputs that are all exactly zero at the first fmi2DoStep are "
                            "taken as not set by the master and keep their values of "
                            "fmi2ExitInitializationMode (with a warning)")

_HOOKS = ("setup_experiment", "enter_initialization_mode", "exit_initialization_mode",
          "do_step", "terminate")
#: References pythonfmu 0.7 drops on a Python exception: one in handle_py_exception, one in
#: the destructor (fmi2FreeInstance).
_OVER_RELEASES = 2
_KEEP_ALIVE: list = []   # objects whose reference counts pythonfmu will over-release


def _copied(obj):
    """A deep copy of ``obj`` through cloudpickle, which also copies what ``copy.deepcopy``
    cannot: module references (kept by name) and closures (copied by value)."""
    import cloudpickle

    return pickle.loads(cloudpickle.dumps(obj, protocol=5))


def model_description_starts(text: bytes) -> dict[str, tuple[str, str]]:
    """name -> (type, start text) of every parameter and input with a start value in a
    model description (FMI 2.0 ``ScalarVariable/<Type start>`` or FMI 3.0
    ``<Float64 start>``; type is Real/Integer/Boolean/String, FMI 3.0 types mapped to these)."""
    from xml.etree import ElementTree as ET

    fmi3 = {"Float64": "Real", "Float32": "Real", "Int32": "Integer", "Int64": "Integer",
            "Boolean": "Boolean", "String": "String"}
    root = ET.fromstring(text)
    out = {}
    variables = root.find("ModelVariables")
    for el in (variables if variables is not None else []):
        if el.get("causality") not in ("parameter", "input"):
            continue
        if el.tag == "ScalarVariable":
            typed = next(iter(el), None)
            kind = None if typed is None else typed.tag
            start = None if typed is None else typed.get("start")
        else:
            kind = fmi3.get(el.tag)
            start = el.get("start")
            if el.tag == "String":
                child = el.find("Start")
                start = start if child is None else child.get("value")
        if kind in ("Real", "Integer", "Boolean", "String") and start is not None:
            out[el.get("name")] = (kind, start)
    return out


def _start_value(kind: str, text: str):
    if kind == "Real":
        return float(text)
    if kind == "Integer":
        return int(text)
    if kind == "Boolean":
        return text.strip() in ("true", "1")
    return text


def _is_zero(value) -> bool:
    return value == 0 or value is False


class FmuFailure(Exception):
    """Raised to pythonfmu (-> fmi2Fatal) after the reason was logged; its text is fixed so
    that nothing user-given reaches pythonfmu's own (printf-formatted) fatal message."""


def escape_log_text(text) -> str:
    """``text`` as a printf format that prints itself: every ``%`` doubled (FMI 2.0
    ``fmi2CallbackLogger`` takes the message as a format string)."""
    return str(text).replace("%", "%%")


class GuardedSlave(Fmi2Slave):
    """pythonfmu slave with FMI call-sequence checks and safe failure (module docstring)."""

    #: Longest communication step accepted [s]; longer steps are refused (fmi2Discard).
    max_step: float = math.inf
    #: Compute the outputs in initialisation mode when they are read (exit_initialization_mode
    #: run on the current values with its messages held back).
    init_preview: bool = False

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        units = cls.__dict__.get("units")
        if isinstance(units, dict) and ZERO_INPUTS_PARAMETER not in units:
            cls.units = {**units, ZERO_INPUTS_PARAMETER: ""}
        init = cls.__dict__.get("__init__")
        if init is not None and not getattr(init, "_fmi_guarded", False):
            cls.__init__ = GuardedSlave._wrapped_init(init)
        for name in _HOOKS:
            impl = cls.__dict__.get(name)
            if impl is not None and not getattr(impl, "_fmi_guarded", False):
                setattr(cls, f"_impl_{name}", impl)
                setattr(cls, name, getattr(GuardedSlave, f"_guarded_{name}"))

    def __init__(self, **kwargs):
        self._fmi_state = "instantiated"
        self._failure: str | None = None
        self._previewing = False
        self._preview_dirty = True
        self._t_next: float | None = None
        self._recent: deque[str] = deque(maxlen=8)
        self._inputs_at_init: dict[int, object] = {}
        self._inputs_set: set[int] = set()
        self._first_step = True
        super().__init__(**kwargs)

    @staticmethod
    def _wrapped_init(init):
        """The subclass's ``__init__`` followed, once the outermost one returns, by the
        registration of the guard's parameter (after every variable of the subclass, so
        their value references do not move) and the model description's start values."""

        def __init__(self, *args, **kwargs):
            depth = self.__dict__.get("_init_depth", 0)
            self.__dict__["_init_depth"] = depth + 1
            try:
                init(self, *args, **kwargs)
            finally:
                self.__dict__["_init_depth"] = depth
            if depth == 0:
                self._finish_init()

        __init__._fmi_guarded = True
        __init__.__doc__ = init.__doc__
        return __init__

    def _finish_init(self) -> None:
        if not hasattr(self, ZERO_INPUTS_PARAMETER):
            setattr(self, ZERO_INPUTS_PARAMETER, False)
            self.register_variable(Boolean(ZERO_INPUTS_PARAMETER, causality=Fmi2Causality.parameter,
                                           variability=Fmi2Variability.fixed,
                                           description=_ZERO_INPUTS_DESCRIPTION))
        self._apply_model_description_starts()

    def _apply_model_description_starts(self) -> None:
        """Set every parameter and input to the start value of the FMU's own model
        description (``<unzipped FMU>/modelDescription.xml`` next to ``resources/``); nothing
        when there is none (the build instantiates the class outside an FMU) or it describes
        another model."""
        from pathlib import Path

        resources = getattr(self, "resources", None)
        if not resources or Path(resources).name != "resources":
            return
        md = Path(resources).parent / "modelDescription.xml"
        try:
            text = md.read_bytes()
            from xml.etree import ElementTree as ET

            if ET.fromstring(text).get("modelName") != type(self).__name__:
                return
            starts = model_description_starts(text)
        except (OSError, ValueError, SyntaxError):
            return
        by_name = {v.name: v for v in self.vars.values()}
        for name, (kind, start) in starts.items():
            var = by_name.get(name)
            if var is None or var.setter is None or type(var).__name__ != kind:
                continue
            try:
                var.setter(_start_value(kind, start))
            except (TypeError, ValueError) as exc:
                self._log_error(f"{type(self).__name__}: start value {name} = {start!r} of "
                                f"modelDescription.xml not applied: {exc}")

    # ------------------------------------------------------------------ logging
    def log(self, msg, status: Fmi2Status = Fmi2Status.ok, category=None, debug=None):
        """Log ``msg`` with its ``%`` escaped (held back while previewing initial outputs)."""
        if getattr(self, "_previewing", False):
            return
        text = str(msg)
        recent = getattr(self, "_recent", None)
        if recent is not None:
            recent.append(text)
        super().log(escape_log_text(text), status, category)

    def _log_error(self, text: str) -> None:
        self.log(text, Fmi2Status.error)

    def _refused(self, call: str, allowed: str) -> None:
        self._log_error(f"{type(self).__name__} '{self.instance_name}': {call} refused in state "
                        f"'{self._fmi_state}' (allowed {allowed})")

    def _log_exception(self, where: str, exc: BaseException) -> str:
        text = f"{exc}" if str(exc) else type(exc).__name__
        if not any(text in m for m in self._recent):
            self._log_error(f"{type(self).__name__} '{self.instance_name}' {where}: "
                            f"{type(exc).__name__}: {text}")
        return text

    def _make_fatal_safe(self) -> None:
        """Take the references pythonfmu will over-release after the exception we raise."""
        for _ in range(_OVER_RELEASES):
            _KEEP_ALIVE.extend((self, type(self), self.log_queue))

    def _fatal(self, where: str, exc: BaseException):
        self._failure = f"{where}: {self._log_exception(where, exc)}"
        self._fmi_state = "failed"
        self._make_fatal_safe()
        raise FmuFailure(f"{type(self).__name__} failed; the reason is in the FMU log") from None

    # ------------------------------------------------------------------ FMI calls
    def _guarded_setup_experiment(self, start_time=0.0, *args):
        if self._fmi_state != "instantiated":
            return self._refused("fmi2SetupExperiment", "after fmi2Instantiate")
        try:
            start = float(start_time)
        except (TypeError, ValueError):
            start = math.nan
        if not math.isfinite(start):
            self._log_error(f"{type(self).__name__}: fmi2SetupExperiment start time {start_time!r} "
                            "is not finite; ignored (start time 0 s)")
            start = 0.0
        self._t_next = start
        impl = getattr(self, "_impl_setup_experiment", None)
        if impl is not None:
            try:
                impl(start_time, *args)
            except Exception as exc:  # noqa: BLE001 - pythonfmu would make it fmi2Fatal
                self._fatal("fmi2SetupExperiment", exc)

    def _guarded_enter_initialization_mode(self):
        if self._fmi_state != "instantiated":
            return self._refused("fmi2EnterInitializationMode", "once, after fmi2Instantiate")
        self._fmi_state = "initialization"
        self._preview_dirty = True
        impl = getattr(self, "_impl_enter_initialization_mode", None)
        if impl is not None:
            try:
                impl()
            except Exception as exc:  # noqa: BLE001
                self._fatal("fmi2EnterInitializationMode", exc)

    def _guarded_exit_initialization_mode(self):
        if self._fmi_state != "initialization":
            return self._refused("fmi2ExitInitializationMode", "once, after fmi2EnterInitializationMode")
        impl = getattr(self, "_impl_exit_initialization_mode", None)
        try:
            self._check_ranges(Fmi2Causality.parameter)
            if impl is not None:
                impl()
        except Exception as exc:  # noqa: BLE001
            self._fatal("fmi2ExitInitializationMode", exc)
        self._fmi_state = "stepping"
        self._inputs_at_init = {vr: var.getter() for vr, var in self.vars.items()
                                if var.causality == Fmi2Causality.input}
        self._inputs_set = set()

    def _guarded_do_step(self, current_time, step_size):
        if self._fmi_state == "failed":
            self._log_error(f"{type(self).__name__} '{self.instance_name}': fmi2DoStep refused: the "
                            f"instance failed earlier ({self._failure})")
            return False
        if self._fmi_state != "stepping":
            self._refused("fmi2DoStep", "after fmi2ExitInitializationMode and before fmi2Terminate")
            return False
        t, h = float(current_time), float(step_size)
        problem = None
        if not math.isfinite(t):
            problem = f"current time {t!r} s is not finite"
        elif not (math.isfinite(h) and h > 0.0):
            problem = f"communication step {h!r} s: must be finite and > 0"
        elif h > self.max_step:
            problem = (f"communication step {h!r} s is longer than this FMU's limit "
                       f"max_step = {self.max_step:g} s; use shorter steps")
        elif self._t_next is not None and abs(t - self._t_next) > TIME_TOLERANCE * max(1.0, abs(t), abs(self._t_next)):
            problem = (f"current time {t!r} s does not continue the previous step, which ended at "
                       f"{self._t_next!r} s (no gaps, no going back)")
        if problem is None and self._first_step:
            self._first_step = False
            self._restore_unset_inputs()
        if problem is None:
            try:
                self._check_ranges(Fmi2Causality.input)
            except ValueError as exc:
                problem = f"at t = {t!r} s: {exc}"
        if problem is not None:
            self._log_error(f"{type(self).__name__} '{self.instance_name}': fmi2DoStep refused: {problem}")
            return False
        try:
            ok = bool(self._impl_do_step(t, h))
        except Exception as exc:  # noqa: BLE001 - Discard instead of pythonfmu's fmi2Fatal
            self._failure = f"fmi2DoStep at t = {t!r} s: {self._log_exception(f'fmi2DoStep at t = {t!r} s', exc)}"
            self._fmi_state = "failed"
            return False
        if ok:
            self._t_next = t + h
        return ok

    def _restore_unset_inputs(self) -> None:
        """First step with ZERO_INPUTS_PARAMETER true: inputs set after initialisation that
        are all zero, not all zero before, are given back their fmi2ExitInitializationMode
        values (warning logged); see the module docstring."""
        if not getattr(self, ZERO_INPUTS_PARAMETER, False) or not self._inputs_set:
            return
        set_vars = [self.vars[vr] for vr in sorted(self._inputs_set)]
        if not all(_is_zero(v.getter()) for v in set_vars):
            return
        if all(_is_zero(self._inputs_at_init.get(v.value_reference, 0)) for v in set_vars):
            return
        for v in set_vars:
            v.setter(self._inputs_at_init[v.value_reference])
        names = ", ".join(v.name for v in set_vars)
        self.log(f"{type(self).__name__} '{self.instance_name}': the master set every input it "
                 f"set after initialisation to zero before the first step ({names}); with "
                 f"{ZERO_INPUTS_PARAMETER} = true these are taken as not set: the first step "
                 "uses their values of fmi2ExitInitializationMode", Fmi2Status.warning)

    def _guarded_terminate(self):
        if self._fmi_state not in ("stepping", "failed"):
            return self._refused("fmi2Terminate", "once, after fmi2ExitInitializationMode")
        failed = self._fmi_state == "failed"
        self._fmi_state = "terminated"
        impl = getattr(self, "_impl_terminate", None)
        if impl is not None and not failed:
            try:
                impl()
            except Exception as exc:  # noqa: BLE001
                self._fatal("fmi2Terminate", exc)

    # ------------------------------------------------------------------ get / set
    _PLACEHOLDER = {Real: math.nan, Integer: 0, Boolean: False, String: ""}

    def _get(self, vrs, kind, convert, what):
        vrs = list(vrs)
        if self._fmi_state == "initialization" and self.init_preview and self._preview_dirty:
            self._preview()
        # the getters of a list of value references, once all are known variables of this
        # kind (the master asks for the same lists every step); else, or when a getter
        # raises, _get_checked looks each one up and reports it
        key = (tuple(vrs), kind)
        getters = self.__dict__.setdefault("_getters", {}).get(key)
        if getters is None:
            known = all(isinstance(self.vars.get(vr) if isinstance(vr, int) else None, kind)
                        for vr in vrs)
            getters = self._getters[key] = ([self.vars[vr].getter for vr in vrs] if known
                                            else False)
        if not getters:
            return self._get_checked(vrs, kind, convert, what)
        try:
            return [convert(getter()) for getter in getters]
        except Exception:  # noqa: BLE001 - reported per variable by the checked path
            return self._get_checked(vrs, kind, convert, what)

    def _get_checked(self, vrs, kind, convert, what):
        """fmi2Get of each value reference on its own: an unknown reference or a failing
        getter is logged and gives the placeholder value."""
        out = []
        for vr in vrs:
            var = self.vars.get(vr) if isinstance(vr, int) else None
            if not isinstance(var, kind):
                self._log_error(f"{type(self).__name__}: fmi2Get{what}: value reference {vr!r} is "
                                f"not a {what} variable of this FMU")
                out.append(self._PLACEHOLDER[kind])
                continue
            try:
                out.append(convert(var.getter()))
            except Exception as exc:  # noqa: BLE001
                self._log_error(f"{type(self).__name__}: fmi2Get{what} {var.name}: {exc}")
                out.append(self._PLACEHOLDER[kind])
        return out

    def _set(self, vrs, values, kind, what):
        vrs, values = list(vrs), list(values)
        # the setters of a list of value references in this state, once each is a variable
        # of this kind that may be set now (the master sets the same inputs every step);
        # else, or when a setter raises, _set_checked checks and reports each one
        key = (tuple(vrs), kind, self._fmi_state)
        setters = self.__dict__.setdefault("_setters", {}).get(key)
        if setters is None:
            setters = self._setters[key] = self._setters_of(vrs, kind)
        if not setters or len(values) != len(vrs):
            return self._set_checked(vrs, values, kind, what)
        try:
            for setter, value in zip(setters[0], values):
                setter(value)
        except Exception:  # noqa: BLE001 - reported per variable by the checked path
            return self._set_checked(vrs, values, kind, what)
        if vrs:
            self._preview_dirty = True
        self._inputs_set.update(setters[1])

    def _set_checked(self, vrs, values, kind, what):
        """fmi2Set of each value reference on its own: an unknown, refused or failing one is
        logged and ignored, the others are set."""
        for vr, value in zip(vrs, values):
            var = self.vars.get(vr) if isinstance(vr, int) else None
            if not isinstance(var, kind):
                self._log_error(f"{type(self).__name__}: fmi2Set{what}: value reference {vr!r} is "
                                f"not a {what} variable of this FMU; ignored")
                continue
            why = self._set_refusal(var)
            if why is not None:
                self._log_error(f"{type(self).__name__}: fmi2Set{what} {var.name} = {value!r} refused: {why}")
                continue
            if var.setter is None:
                self._log_error(f"{type(self).__name__}: fmi2Set{what} {var.name}: not settable")
                continue
            try:
                var.setter(value)
            except Exception as exc:  # noqa: BLE001
                self._log_error(f"{type(self).__name__}: fmi2Set{what} {var.name} = {value!r}: {exc}")
                continue
            self._preview_dirty = True
            if self._fmi_state == "stepping" and var.causality == Fmi2Causality.input:
                self._inputs_set.add(vr)

    def _setters_of(self, vrs, kind):
        """(setters, the inputs among them while stepping) of ``vrs`` when every one is a
        settable variable of ``kind`` that may be set in the current state, else False."""
        setters, inputs = [], []
        for vr in vrs:
            var = self.vars.get(vr) if isinstance(vr, int) else None
            if not isinstance(var, kind) or var.setter is None or self._set_refusal(var):
                return False
            setters.append(var.setter)
            if self._fmi_state == "stepping" and var.causality == Fmi2Causality.input:
                inputs.append(vr)
        return setters, tuple(inputs)

    def _set_refusal(self, var) -> str | None:
        """Why ``var`` may not be set in the current state (FMI 2.0 section 4.2.4), or None."""
        state = self._fmi_state
        if state in ("terminated", "failed"):
            return f"the instance is {state}"
        if var.causality == Fmi2Causality.output:
            return "it is an output"
        if var.causality in (Fmi2Causality.calculatedParameter, Fmi2Causality.local) or \
                var.variability == Fmi2Variability.constant:
            return f"it is a {var.causality.name} / {var.variability.name} variable"
        if var.causality == Fmi2Causality.parameter and var.variability == Fmi2Variability.fixed \
                and state == "stepping":
            return "it is a fixed parameter; set it before fmi2ExitInitializationMode"
        return None

    def get_real(self, vrs):
        return self._get(vrs, Real, float, "Real")

    def get_integer(self, vrs):
        return self._get(vrs, Integer, int, "Integer")

    def get_boolean(self, vrs):
        return self._get(vrs, Boolean, bool, "Boolean")

    def get_string(self, vrs):
        return self._get(vrs, String, str, "String")

    def set_real(self, vrs, values):
        self._set(vrs, values, Real, "Real")

    def set_integer(self, vrs, values):
        self._set(vrs, values, Integer, "Integer")

    def set_boolean(self, vrs, values):
        self._set(vrs, values, Boolean, "Boolean")

    def set_string(self, vrs, values):
        self._set(vrs, values, String, "String")

    # ------------------------------------------------------------------ FMU state
    #: Attributes that are pythonfmu's bookkeeping or the identity of the instance, not state.
    _NOT_STATE = frozenset({"vars", "instance_name", "resources", "visible", "log_queue", "guid",
                            "author", "license", "version", "copyright", "modelName",
                            "description", "default_experiment", "_recent", "_previewing",
                            "_init_depth", "_range_checks",
                            # accessor caches of _get / _set: closures over this instance (a
                            # copy would read and set a copy of it)
                            "_getters", "_setters"})

    def _get_fmu_state(self):
        """fmi2GetFMUstate: a deep copy of every attribute of the instance (registered
        variables *and* hidden state: the models' integrator states, accumulators, warm
        starts), so that fmi2SetFMUstate rolls the instance back completely. pythonfmu's own
        version saves the registered variables only."""
        try:
            return {"enoise_state": _copied({k: v for k, v in self.__dict__.items()
                                             if k not in self._NOT_STATE})}
        except Exception as exc:  # noqa: BLE001
            self._log_error(f"{type(self).__name__}: fmi2GetFMUstate failed: {exc}")
            return {"enoise_state": None}

    def _set_fmu_state(self, state):
        """fmi2SetFMUstate: restore a state of :meth:`_get_fmu_state` (a copy of it, so the
        same state can be restored again)."""
        saved = state.get("enoise_state") if isinstance(state, dict) else None
        if saved is None:
            self._log_error(f"{type(self).__name__}: fmi2SetFMUstate: not a state of this FMU "
                            "(or its fmi2GetFMUstate failed); nothing restored")
            return
        self.__dict__.update(_copied(saved))

    @staticmethod
    def _fmu_state_to_bytes(state) -> bytes:
        """fmi2SerializeFMUstate: the state pickled with cloudpickle (protocol 5)."""
        import cloudpickle

        return cloudpickle.dumps(state, protocol=5)

    @staticmethod
    def _fmu_state_from_bytes(data: bytes):
        """fmi2DeSerializeFMUstate: the inverse of :meth:`_fmu_state_to_bytes`."""
        return pickle.loads(data)

    # ------------------------------------------------------------------ ranges
    def _check_ranges(self, causality) -> None:
        """Raise ValueError naming every parameter or input (``causality``) of this FMU outside
        its range of :mod:`enoise_fmi.ranges` (or, for Strings, not an allowed value)."""
        name = type(self).__name__
        checks = self.__dict__.setdefault("_range_checks", {})
        if causality not in checks:   # the variables and their ranges are fixed: listed once
            limits, choices = ranges_of(name), choices_of(name)
            checks[causality] = (
                [(var, *limits[var.name]) for var in self.vars.values()
                 if var.causality == causality and var.name in limits],
                [(var, choices[var.name]) for var in self.vars.values()
                 if var.causality == causality and var.name not in limits
                 and var.name in choices])
        ranged, chosen = checks[causality]
        problems = []
        for var, lo, hi in ranged:
            try:
                value = float(var.getter())
            except (TypeError, ValueError):
                value = math.nan
            if not math.isfinite(value):
                problems.append(f"{var.name} = {value!r} is not a finite number")
            elif not lo <= value <= hi:
                problems.append(f"{var.name} = {value!r} outside its range {lo:g}..{hi:g}")
        for var, allowed_values in chosen:
            value = var.getter()
            if value not in allowed_values:
                allowed = ", ".join(repr(c) for c in allowed_values)
                problems.append(f"{var.name} = {value!r}; allowed: {allowed}")
        if problems:
            kind = "parameter" if causality == Fmi2Causality.parameter else "input"
            raise ValueError(f"{name} {kind}s out of range: " + "; ".join(problems))

    # ------------------------------------------------------------------ initial outputs
    def _preview(self) -> None:
        """Outputs from the current parameters and inputs, in initialisation mode."""
        self._preview_dirty = False
        impl = getattr(self, "_impl_exit_initialization_mode", None)
        if impl is None:
            return
        self._previewing = True
        try:
            self._check_ranges(Fmi2Causality.parameter)
            impl()
        except Exception:  # noqa: BLE001 - inputs not set yet: keep the previous values
            pass
        finally:
            self._previewing = False


for _name in _HOOKS:
    getattr(GuardedSlave, f"_guarded_{_name}")._fmi_guarded = True
    if _name != "do_step":  # do_step stays abstract: every FMU writes its own
        setattr(GuardedSlave, _name, getattr(GuardedSlave, f"_guarded_{_name}"))
