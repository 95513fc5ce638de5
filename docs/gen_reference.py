"""The API reference pages of the site: one page per public module of the five packages.

``docs/gen_pages.py`` writes them during ``mkdocs build`` (``make docs``); the pages exist only
in the build. :func:`reference_pages` is the whole content, so that a test can compare the pages
with the packages' public names without building the site.

A page renders what its module defines and lists the names the module re-exports with a link to
the page that renders them, so that every object is rendered once. The modules and their names
come from griffe (the loader mkdocstrings itself uses), which reads the source: nothing is
imported.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from functools import cache
from pathlib import Path

import griffe

PACKAGES = ("anchoring", "belief", "planning", "sensors", "experiments")
ROOT = Path(__file__).resolve().parents[1]
REFERENCE = "reference"


def is_public_path(path: str) -> bool:
    """Whether a dotted module path names a public module (no part starts with ``_``)."""
    return not any(part.startswith("_") for part in path.split("."))


def has_page(module: str) -> bool:
    """Whether the module at a dotted path has a page: a public module of the five packages."""
    return is_public_path(module) and module.split(".")[0] in PACKAGES


def _modules(module: griffe.Module) -> Iterator[griffe.Module]:
    yield module
    for member in module.modules.values():
        if is_public_path(member.path) and not member.is_alias:
            yield from _modules(member)


@cache
def load() -> dict[str, griffe.Module]:
    """The five packages as griffe loads them, aliases resolved between them (loaded once)."""
    loader = griffe.GriffeLoader(
        search_paths=[str(ROOT)], docstring_parser=griffe.Parser.numpy, allow_inspection=False
    )
    packages = {name: loader.load(name) for name in PACKAGES}
    loader.resolve_aliases(external=False)
    return packages  # type: ignore[return-value]


def public_modules() -> list[griffe.Module]:
    """Every public module of the five packages, packages first, in path order."""
    found = [m for pkg in load().values() for m in _modules(pkg)]
    return sorted(found, key=lambda m: m.path.split("."))


def definition(obj: griffe.Object | griffe.Alias) -> griffe.Object | None:
    """The object where it is defined (an alias followed), or None where that is not loaded."""
    try:
        return obj.final_target if obj.is_alias else obj  # type: ignore[return-value,union-attr]
    except (griffe.AliasResolutionError, griffe.CyclicAliasError):
        return None


def page_path(module: griffe.Module) -> str:
    """The page of a module: ``reference/a/b.md``, or ``reference/a/index.md`` for a package."""
    parts = module.path.split(".")
    if module.is_init_module:
        parts.append("index")
    return f"{REFERENCE}/{'/'.join(parts)}.md"


def module_page(module: griffe.Module) -> tuple[str, list[str]]:
    """A module's page (Markdown with a ``:::`` directive) and the names the page renders."""
    here: list[str] = []
    elsewhere: list[tuple[str, str]] = []
    for name, member in module.members.items():
        if not member.is_public:
            continue
        target = definition(member) if member.is_alias else None
        if (target or member).is_module:
            continue  # a package's modules have pages of their own
        if target is not None and has_page(target.module.path):
            elsewhere.append((name, target.path))
        else:
            here.append(name)
    lines = [
        f"# `{module.path}`",
        "",
        f"::: {module.path}",
        "    options:",
        f"      members: {json.dumps(here) if here else 'false'}",
    ]
    if elsewhere:
        lines += [
            "",
            "## Re-exported here",
            "",
            "| name | defined in |",
            "|---|---|",
            *(
                f"| [`{name}`][{target}] | `{target.rsplit('.', 1)[0]}` |"
                for name, target in sorted(elsewhere)
            ),
        ]
    return "\n".join(lines) + "\n", here


def reference_pages() -> dict[str, str]:
    """Every page of the API reference by its path under ``docs/``, and the section's nav."""
    pages: dict[str, str] = {}
    nav = []
    for module in public_modules():
        path = page_path(module)
        pages[path], _ = module_page(module)
        depth = module.path.count(".")
        nav.append(f"{'    ' * depth}* [{module.path}]({path.removeprefix(REFERENCE + '/')})")
    pages[f"{REFERENCE}/SUMMARY.md"] = "\n".join(nav) + "\n"
    return pages
