"""Reading descriptions written in the paper's syntax.

Paper §3-§4: descriptions are conjunctions of literals such as
``(and (shape g1 = garbage-can) (near g1 b1 = t) (shape b1 = ball) (mark b1 = t))``.
This module reads that syntax into the :class:`ObjectDescription` tree. The
accepted forms are

* ``(prop s = v ...)``: a unary property of symbol ``s`` with one or more
  accepted values (``(mark pi2 = t f)``: either);
* ``(rel s1 s2 = t|f ...)``: a binary relation between two symbols;
* ``(the s)`` / ``(a s)`` / ``(an s)``: the article of ``s`` (definite by default);
* ``(and lit ...)`` around several literals (a single literal may stand alone).

The primary object is the first symbol written, unless ``primary`` names
another. Every error names the source, line and column, and says what was
expected.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from anchoring.description import (
    Definiteness,
    ObjectDescription,
    PropertyConstraint,
    RelatedObject,
    RelationConstraint,
)
from anchoring.errors import (
    ContradictoryDescriptionError,
    DescriptionError,
    ParseError,
    UndeclaredSymbolError,
    UnknownPropertyError,
)
from anchoring.sexpr import Atom, Node, SList, parse_one, render
from anchoring.vocabulary import BOOLEAN, DEFAULT_VOCABULARY, Vocabulary

__all__ = ["parse_description"]

_ARTICLES = {
    "the": Definiteness.DEFINITE,
    "a": Definiteness.INDEFINITE,
    "an": Definiteness.INDEFINITE,
}


def _show(node: Node) -> str:
    """A node as error messages quote it: at most 80 characters."""
    return render(node, 80)


@dataclass
class _Sym:
    name: str
    article: Definiteness | None = None
    article_at: str = ""
    declared: bool = False
    props: dict[str, tuple[tuple[str, ...], str]] = field(default_factory=dict)


@dataclass(frozen=True)
class _Rel:
    name: str
    subject: str
    object: str
    values: tuple[str, ...]
    at: str


class _Reader:
    def __init__(self, vocabulary: Vocabulary, source: str) -> None:
        self.vocab = vocabulary
        self.source = source
        self.syms: dict[str, _Sym] = {}
        self.rels: list[_Rel] = []
        self.rel_at: dict[tuple[str, str, str], int] = {}  # (name, subject, object) -> index

    def at(self, node: Node) -> str:
        return f"{self.source}:{node.line}:{node.column}"

    def fail(self, node: Node, expected: str) -> ParseError:
        return ParseError(expected, self.source, node.line, node.column)

    def sym(self, atom: Node) -> _Sym:
        if not isinstance(atom, Atom) or atom.quoted or atom.text in ("=", "and"):
            raise self.fail(atom, f"expected a symbol, found {_show(atom)}")
        return self.syms.setdefault(atom.text, _Sym(atom.text))

    def literal(self, node: Node) -> None:
        if not isinstance(node, SList) or not node.items:
            raise self.fail(
                node, f"expected a literal such as (shape g1 = cup), found {_show(node)}"
            )
        head = node.head()
        if head is None:
            raise self.fail(
                node, f"expected a property or relation name, found {_show(node.items[0])}"
            )
        if head in _ARTICLES:
            self.article(node, _ARTICLES[head])
            return
        if head in ("and", "not", "or"):
            raise self.fail(node, f"'{head}' may only stand at the top of a description")
        eq = [i for i, x in enumerate(node.items) if isinstance(x, Atom) and x.text == "="]
        if not eq:
            raise self.fail(
                node, f"expected '=' and a value in {_show(node)}, as in ({head} s = v)"
            )
        i = eq[0]
        args, vals = node.items[1:i], node.items[i + 1 :]
        if not vals:
            raise self.fail(node.items[i], f"expected a value after '=' in {_show(node)}")
        for v in vals:
            if not isinstance(v, Atom) or v.text == "=":
                raise self.fail(v, f"expected a value, found {_show(v)}")
        values = tuple(dict.fromkeys(v.text for v in vals if isinstance(v, Atom)))
        if len(args) == 1:
            self.unary(node, head, args[0], values)
        elif len(args) == 2:
            self.binary(node, head, args[0], args[1], values)
        else:
            raise self.fail(
                node,
                f"expected one symbol (a property) or two (a relation) before '=', "
                f"found {len(args)}",
            )

    def article(self, node: SList, art: Definiteness) -> None:
        if len(node.items) != 2:
            raise self.fail(node, f"expected ({node.head()} SYMBOL), found {_show(node)}")
        s = self.sym(node.items[1])
        s.declared = True
        if s.article is not None and s.article is not art:
            raise ContradictoryDescriptionError(
                f"{self.at(node)}: symbol {s.name!r} is both definite and indefinite "
                f"(see also {s.article_at})"
            )
        s.article, s.article_at = art, self.at(node)

    def unary(self, node: SList, name: str, arg: Node, values: tuple[str, ...]) -> None:
        where = self.at(node)
        if self.vocab.is_relation(name):
            raise DescriptionError(
                f"{where}: {name!r} is a relation between two symbols: expected "
                f"({name} SYMBOL SYMBOL = t), found {_show(node)}"
            )
        try:
            spec = self.vocab.property(name)
        except UnknownPropertyError as e:
            raise UnknownPropertyError(f"{where}: {e}") from None
        s = self.sym(arg)
        for v in values:
            spec.check_value(v, f"of symbol {s.name!r} at {where}")
        s.declared = True
        if name in s.props:
            old, old_at = s.props[name]
            both = tuple(v for v in old if v in values)
            if not both:
                raise ContradictoryDescriptionError(
                    f"{where}: symbol {s.name!r} has {name} = {' '.join(values)}, but "
                    f"{old_at} says {name} = {' '.join(old)}"
                )
            s.props[name] = (both, old_at)
        else:
            s.props[name] = (spec.order(values), where)

    def binary(self, node: SList, name: str, x: Node, y: Node, values: tuple[str, ...]) -> None:
        where = self.at(node)
        if name in self.vocab.properties:
            raise DescriptionError(
                f"{where}: {name!r} is a property of one symbol: expected "
                f"({name} SYMBOL = value), found {_show(node)}"
            )
        try:
            self.vocab.relation(name)
        except UnknownPropertyError as e:
            raise UnknownPropertyError(f"{where}: {e}") from None
        bad = [v for v in values if v not in BOOLEAN]
        if bad:
            raise self.fail(
                node, f"expected t or f as the value of relation {name!r}, found {bad[0]}"
            )
        sx, sy = self.sym(x), self.sym(y)
        if sx.name == sy.name:
            raise DescriptionError(f"{where}: relation {name!r} relates {sx.name!r} to itself")
        key = (name, sx.name, sy.name)
        if key in self.rel_at:
            r = self.rels[self.rel_at[key]]
            both = tuple(v for v in r.values if v in values)
            if not both:
                raise ContradictoryDescriptionError(
                    f"{where}: ({name} {sx.name} {sy.name}) is {' '.join(values)}, but "
                    f"{r.at} says {' '.join(r.values)}"
                )
            self.rels[self.rel_at[key]] = _Rel(name, r.subject, r.object, both, r.at)
            return
        self.rel_at[key] = len(self.rels)
        self.rels.append(_Rel(name, sx.name, sy.name, values, where))

    def build(self, primary: str | None, root: Node) -> ObjectDescription:
        if not self.syms:
            raise self.fail(root, "expected at least one literal in the description")
        first = primary if primary is not None else next(iter(self.syms))
        if first not in self.syms:
            raise UndeclaredSymbolError(
                f"{self.source}: the primary symbol {first!r} does not occur in the description"
            )
        by_sym: dict[str, list[_Rel]] = {}
        for r in self.rels:
            by_sym.setdefault(r.subject, []).append(r)
            by_sym.setdefault(r.object, []).append(r)
        for s in self.syms.values():
            if not s.declared:
                rel = by_sym[s.name][0]
                raise UndeclaredSymbolError(
                    f"{rel.at}: relation {rel.name!r} names symbol {s.name!r}, which the "
                    f"description never describes (give it a property, or write (a {s.name}))"
                )
        parent: dict[str, str | None] = {first: None}
        order = [first]
        tree_edges: dict[str, list[_Rel]] = {}
        for current in order:
            for r in by_sym.get(current, ()):
                other = r.object if r.subject == current else r.subject
                if other not in parent:
                    parent[other] = current
                    order.append(other)
                if parent.get(other) == current:
                    tree_edges.setdefault(other, []).append(r)
                elif parent.get(current) != other:
                    raise DescriptionError(
                        f"{r.at}: symbol {other!r} is related both to {parent[other]!r} and to "
                        f"{current!r}; descriptions must be trees rooted at {first!r}"
                    )
        unreached = [s for s in self.syms if s not in parent]
        if unreached:
            raise DescriptionError(
                f"{self.source}: symbol {unreached[0]!r} is not related to the primary "
                f"symbol {first!r} (directly or through secondary objects)"
            )

        children: dict[str, list[str]] = {}
        for child in order[1:]:
            p = parent[child]
            assert p is not None
            children.setdefault(p, []).append(child)
        # Built bottom up, without recursion: a chain of 988 symbols is 988 levels deep.
        made: dict[str, ObjectDescription] = {}
        for name in reversed(order):  # breadth-first order reversed: children before parents
            s = self.syms[name]
            props = tuple(PropertyConstraint(p, vals) for p, (vals, _) in s.props.items())
            links = []
            for child in children.get(name, ()):
                rels = tuple(
                    RelationConstraint(r.name, r.values, inverse=r.subject == child)
                    for r in tree_edges[child]
                )
                links.append(RelatedObject(rels, made.pop(child)))
            made[name] = ObjectDescription(
                name, s.article or Definiteness.DEFINITE, props, tuple(links)
            )
        return made[first]


def parse_description(
    text: str,
    vocabulary: Vocabulary = DEFAULT_VOCABULARY,
    *,
    source: str = "<string>",
    primary: str | None = None,
) -> ObjectDescription:
    """Parse a description in the paper's syntax.

    Parameters
    ----------
    text : str
        For example ``"(and (shape g1 = garbage-can) (near g1 b1 = t) (shape b1 = ball))"``.
    vocabulary : Vocabulary
        The properties and relations the description may use.
    source : str
        The file name used in error messages.
    primary : str, optional
        The symbol the description denotes; by default the first one written.

    Returns
    -------
    ObjectDescription
        The description tree rooted at the primary symbol.

    Raises
    ------
    ParseError
        Malformed syntax; the message names source, line, column and what was expected.
    UnknownPropertyError, InvalidValueError, UndeclaredSymbolError,
    ContradictoryDescriptionError, DescriptionError
        A well-formed text that says something the vocabulary or the
        framework does not allow; the message names the position.

    Examples
    --------
    >>> d = parse_description("(and (shape g1 = garbage-can) (near g1 b1 = t) (shape b1 = ball))")
    >>> d.symbols()
    ('g1', 'b1')
    >>> str(d)
    '(and (shape g1 = garbage-can) (near g1 b1 = t) (shape b1 = ball))'
    """
    root = parse_one(text, source, what="description")
    reader = _Reader(vocabulary, source)
    if isinstance(root, SList) and root.head() == "and":
        literals = root.items[1:]
        if not literals:
            raise reader.fail(root, "expected at least one literal after 'and'")
    elif isinstance(root, SList):
        literals = (root,)
    else:
        raise reader.fail(
            root, f"expected a description such as (and (shape g1 = cup)), found {_show(root)}"
        )
    for lit in literals:
        reader.literal(lit)
    return reader.build(primary, root)
