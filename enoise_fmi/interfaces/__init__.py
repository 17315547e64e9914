"""The FMUs' interfaces as data: every variable of each FMU, in the order it is registered.

One module per FMU (``f16_flight``, ``f100_engine``, ``jet_noise``, ``track_replay``) lists
its variables (name, type, causality, variability, unit, start value, description) as
:class:`Variable` rows; the FMU wrapper registers them with :func:`register` and keeps only
the glue between the FMI calls and the model.  The order of the rows is the order of the
value references in ``modelDescription.xml``.
"""

from __future__ import annotations

from dataclasses import dataclass

from pythonfmu import Boolean, Fmi2Causality, Fmi2Initial, Fmi2Variability, Integer, Real, String

_TYPES = {"Real": Real, "Integer": Integer, "Boolean": Boolean, "String": String}


@dataclass(frozen=True)
class Variable:
    """One FMU variable.

    ``kind`` "Real" | "Integer" | "Boolean" | "String"; ``causality`` "parameter" | "input" |
    "output"; ``variability`` None for the default (parameters fixed, Real inputs and outputs
    continuous, the others discrete); ``unit`` as in the model description ("" none);
    ``start`` the value the FMU holds before the master sets or computes it.
    """

    name: str
    kind: str
    causality: str
    unit: str
    start: object
    description: str
    variability: str | None = None

    def fmi_variable(self):
        """The pythonfmu variable of this row (outputs are registered with initial="exact";
        the build turns those computed at initialisation into "calculated")."""
        causality = getattr(Fmi2Causality, self.causality)
        variability = self.variability or (
            "fixed" if self.causality == "parameter"
            else "continuous" if self.kind == "Real" else "discrete")
        kwargs = dict(causality=causality, variability=getattr(Fmi2Variability, variability),
                      description=self.description)
        if self.causality == "output":
            kwargs["initial"] = Fmi2Initial.exact
        return _TYPES[self.kind](self.name, **kwargs)


def register(slave, variables) -> None:
    """Set each variable's start value on ``slave`` and register it, in order."""
    for v in variables:
        setattr(slave, v.name, v.start)
        slave.register_variable(v.fmi_variable())


def units(variables) -> dict[str, str]:
    """Unit of every variable by name (the wrappers' ``units`` for the build)."""
    return {v.name: v.unit for v in variables}
