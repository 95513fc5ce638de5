"""A griffe extension that turns the docstrings' Sphinx roles into links of the site.

The docstrings are numpy style with Sphinx cross-reference roles (``:class:`Percept```,
``:func:`~belief.formulate```, ``:mod:`anchoring.cases```), which mkdocstrings does not read:
it would print them as they are. Written by hand because no package does this (the griffe
extensions on the package index parse Sphinx attribute comments, not roles), and rewriting the
roles in some 900 places of the source would not make them any easier to read there.

Each role becomes an autorefs cross-reference to the object it names, found the way Sphinx
finds it (the name as written, else in the scope of the documented object and its parents,
through their imports), to the page that renders it. A name of one of our packages that is
found is a plain reference, so a link to an object the site does not render fails the strict
build; a name outside them (``numpy.random.Generator``) or not found is an optional one, drawn
as code. A literal block's ``text::`` keeps one colon, as Sphinx prints it.
"""

from __future__ import annotations

import html
import re
import sys
from pathlib import Path
from typing import Any

import griffe

sys.path.insert(0, str(Path(__file__).resolve().parent))
import gen_reference  # beside this file, not a package

ROLE = re.compile(r":(?:mod|func|class|meth|attr|data|exc|obj|const):`(?P<text>[^`]+)`")
EXPLICIT_TITLE = re.compile(r"(?P<title>.+?)\s*<(?P<target>[^<>]+)>")
LITERAL_BLOCK = re.compile(r"(?<=\S)::$", flags=re.M)


def _lookup(path: str) -> griffe.Object | griffe.Alias | None:
    """The object at a dotted path in the five packages, or None."""
    head, _, rest = path.partition(".")
    # All five packages, loaded once: mkdocstrings loads them one by one as its pages need them.
    obj: Any = gen_reference.load().get(head)
    for part in rest.split(".") if rest else ():
        if obj is None:
            return None
        try:
            obj = obj.members.get(part)
        except (griffe.AliasResolutionError, griffe.CyclicAliasError):
            return None
    return obj  # type: ignore[no-any-return]


def resolve(name: str, scope: str) -> griffe.Object | None:
    """The object ``name`` stands for in a docstring of the object at ``scope``, or None.

    As Sphinx looks it up: the name as written, else in the scope of the object and of each of
    its parents (their members and their imports), else as a method of a class of its module.
    """
    name = name.removesuffix("()")
    first, _, rest = name.partition(".")
    candidates = [name]
    here = _lookup(scope)
    module = None
    while here is not None:
        candidates.append(f"{here.path}.{name}")
        try:
            imported = here.resolve(first)
        except (griffe.NameResolutionError, griffe.AliasResolutionError, KeyError):
            imported = None
        if imported:
            candidates.append(f"{imported}.{rest}" if rest else imported)
        if here.is_module and module is None:
            module = here
        here = here.parent
    if module is not None:  # a method named in its module's docstring
        candidates += [f"{c.path}.{name}" for c in module.classes.values() if not c.is_alias]
    for candidate in candidates:
        found = _lookup(candidate)
        if found is not None:
            return gen_reference.definition(found)
    return None


def rendered(obj: griffe.Object) -> bool:
    """Whether the site renders an object under its own heading.

    Public, and so its parents, in a module with a page; a member of a class needs a docstring
    of its own (the pages list a module's members by name, documented or not).
    """
    if not gen_reference.has_page(obj.module.path):
        return False
    if obj.parent is not None and not obj.parent.is_module and obj.docstring is None:
        return False
    while not obj.is_module:
        if not obj.is_public:
            return False
        obj = obj.parent  # type: ignore[assignment]
    return True


def anchor(obj: griffe.Object) -> griffe.Object:
    """What a link to an object goes to: the object, or a class for its undocumented attribute.

    A dataclass field is described in its class's "Attributes" section, not under a heading.
    """
    parent = obj.parent
    if obj.is_attribute and obj.docstring is None and parent is not None and parent.is_class:
        return parent
    return obj


def convert(text: str, scope: str) -> str:
    """A docstring with its roles as cross-references and its ``::`` as ``:``."""

    def link(match: re.Match[str]) -> str:
        written = " ".join(match["text"].split())
        titled = EXPLICIT_TITLE.fullmatch(written)
        if titled:
            shown, written = titled["title"], titled["target"]
        else:
            short = written.startswith("~")
            written = written.lstrip("~")
            shown = written.rsplit(".", 1)[-1] if short else written
        title = f"<code>{html.escape(shown)}</code>"
        found = resolve(written, scope)
        target = None if found is None else anchor(found)
        if target is None:
            return f'<autoref identifier="{html.escape(written)}" optional>{title}</autoref>'
        optional = "" if rendered(target) else " optional"
        return f'<autoref identifier="{html.escape(target.path)}"{optional}>{title}</autoref>'

    return LITERAL_BLOCK.sub(":", ROLE.sub(link, text))


class SphinxRoles(griffe.Extension):
    """Rewrites every docstring that mkdocstrings loads (see the module's docstring)."""

    def on_object(self, *, obj: griffe.Object, loader: griffe.GriffeLoader, **kwargs: Any) -> None:
        """Convert the docstring of an object once its package is loaded."""
        if obj.docstring is not None:
            obj.docstring.value = convert(obj.docstring.value, obj.path)

    def on_package(self, *, pkg: griffe.Module, loader: griffe.GriffeLoader, **kwargs: Any) -> None:
        """Convert the package's own docstring (``on_object`` sees only its members)."""
        self.on_object(obj=pkg, loader=loader)
