"""What a command computes, as library functions that return an ``xarray.Dataset``.

Each ``rotorrandom`` command parses its options, calls one study function of
this package, and prints, plots and writes what it returns (DESIGN.md: the CLI
only presents). Import a study from its module
(``from rotorrandom.studies.bending import bending_study``).
"""
