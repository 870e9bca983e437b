"""Every case-file schema of the package, strict, with ``build()`` to domain objects.

One boundary for inputs (DESIGN.md): each TOML table is a strict pydantic
model here (:mod:`rotorrandom.cases.base`), values are checked by the same
:class:`~rotorrandom.quantities.Quantity` rules the library's constructors
use, all defaults live here once, and a whole file is a
:class:`~rotorrandom.cases.base.CaseFile` that refuses unknown tables. The
command line reads cases only through this package.
"""

from rotorrandom.cases.base import (
    PACKAGED_CASES,
    CaseFile,
    CaseModel,
    load_case,
    read_toml,
    resolve_case,
    validate,
)
from rotorrandom.cases.gust import GustCase

__all__ = [
    "PACKAGED_CASES",
    "CaseFile",
    "CaseModel",
    "GustCase",
    "load_case",
    "read_toml",
    "resolve_case",
    "validate",
]
