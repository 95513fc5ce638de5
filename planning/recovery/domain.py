"""The recovery domain: the shipped ``anchoring.ptl`` (paper §4: one generic domain).

:func:`anchoring_domain` is the one way the library gets the domain of its
recovery problems; a user's own domain file is read with
:func:`planning.load_domain`.
"""

from __future__ import annotations

from functools import cache
from importlib import resources

from planning.domain import Domain
from planning.domain_parser import parse_domain

__all__ = ["DOMAIN_RESOURCE", "anchoring_domain", "domain_text"]

DOMAIN_RESOURCE = "planning/domains/anchoring.ptl"
"""Where the shipped domain lives in the source tree (for messages and reports)."""


def domain_text() -> str:
    """The text of the shipped domain ``planning/domains/anchoring.ptl``."""
    return (resources.files("planning") / "domains" / "anchoring.ptl").read_text(encoding="utf-8")


@cache
def anchoring_domain() -> Domain:
    """The shipped generic recovery domain (parsed once; domains are immutable values)."""
    return parse_domain(domain_text(), DOMAIN_RESOURCE)
