"""FMI glue shared by the E-NoiSE FMU scripts in ``fmus/`` (bundled into every FMU's resources).

- :mod:`enoise_fmi.guard`: :class:`~enoise_fmi.guard.GuardedSlave`, the pythonfmu base class
  of the three FMUs: FMI call-sequence checks, no Python exception reaching pythonfmu where it
  can be avoided, ``%``-escaped log messages, initial outputs computed in initialisation mode;
- :mod:`enoise_fmi.ranges`: the ranges of parameters and inputs, one table used by the FMUs'
  checks, their ``modelDescription.xml`` ``min``/``max`` and the scenario validation;
- :mod:`enoise_fmi.interfaces`: every FMU's variables as data (name, type, causality, unit,
  start value, description), registered by the wrappers in ``fmus/``, which keep only the
  glue between the FMI calls and the models.

This package may import pythonfmu and ``enoise``; ``enoise`` never imports it.
"""
