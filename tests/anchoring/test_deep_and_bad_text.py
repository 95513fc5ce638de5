"""Fuzzing that reaches (issue 14.4, 14.6, 14.8): deep nesting, long chains, huge texts, odd files.

Every parser must answer 10^4 and 10^5 levels of nesting with a typed, positioned error (or
parse, where the text is valid), never ``RecursionError``; texts over 4 MiB and special files
are refused at once; constructors refuse bad values with the library's typed errors.
"""

from __future__ import annotations

import math
import os
import sys

import pytest

from anchoring import AnchorStore, Percept, find_situation, parse_description
from anchoring.errors import (
    AnchoringError,
    DuplicatePerceptError,
    InvalidParameterError,
    InvalidPerceptError,
    ParseError,
)
from anchoring.relational import merge_percepts
from anchoring.sexpr import MAX_DEPTH, MAX_TEXT_CHARS, Atom, SList, read, read_file, render
from anchoring.vocabulary import PropertySpec, RelationMeasure, RelationSpec, Vocabulary
from planning.parser import parse_domain, parse_formula, parse_problem
from planning.plan_text import parse_plan
from planning.recovery.toplevel import TopLevelPlan

PARSERS = {
    "description": parse_description,
    "plan": parse_plan,
    "top-level plan": TopLevelPlan.parse,
    "formula": parse_formula,
    "domain": parse_domain,
    "problem": parse_problem,
}


@pytest.mark.parametrize("depth", [10**4, 10**5])
@pytest.mark.parametrize("name", list(PARSERS))
def test_deep_nesting_is_a_positioned_parse_error(name, depth):
    text = "(" * depth + ")" * depth
    with pytest.raises(ParseError) as e:
        PARSERS[name](text)
    assert (e.value.line, e.value.column) == (1, MAX_DEPTH + 1)
    assert f"deeper than {MAX_DEPTH}" in str(e.value)
    assert len(str(e.value)) < 200


@pytest.mark.parametrize("depth", [10**4, 10**5])
def test_deep_formula_is_a_positioned_parse_error(depth):
    for text in ("(not " * depth + "(mark x = t)" + ")" * depth, "(and " * depth + ")" * depth):
        with pytest.raises(ParseError, match=r"<string>:1:\d+: .*nested deeper"):
            parse_formula(text)
        with pytest.raises(ParseError, match=r"p\.ptl:1:\d+: .*nested deeper"):
            parse_problem(f"(ptl-problem p :domain d :goal {text})", "p.ptl")


def test_formula_depth_limit_is_explicit():
    ok = "(not " * 99 + "(mark x = t)" + ")" * 99  # 100 lists deep
    assert parse_formula(ok) is not None
    with pytest.raises(ParseError, match="a formula nested deeper than 100 levels"):
        parse_formula("(not " + ok + ")")


def test_reader_accepts_exactly_max_depth():
    node = read("(" * MAX_DEPTH + ")" * MAX_DEPTH)[0]
    assert len(render(node)) == 2 * MAX_DEPTH
    with pytest.raises(ParseError):
        read("(" * (MAX_DEPTH + 1) + ")" * (MAX_DEPTH + 1))
    assert read("(((x)))", max_depth=3)
    with pytest.raises(ParseError):
        read("(((x)))", max_depth=2)


def test_render_is_iterative_and_can_cut():
    node: Atom | SList = Atom("x")
    for _ in range(5 * sys.getrecursionlimit()):
        node = SList((node,))
    text = render(node)
    assert text.count("(") == 5 * sys.getrecursionlimit()
    assert render(node, 10) == "(" * 10 + "..."


def chain(k: int) -> str:
    lits = []
    for i in range(k):
        lits.append(f"(shape s{i} = ball)")
        if i + 1 < k:
            lits.append(f"(near s{i} s{i + 1} = t)")
    return "(and " + " ".join(lits) + ")"


def test_a_chain_of_988_symbols_parses_prints_and_compares():
    d = parse_description(chain(988))
    assert len(d.symbols()) == 988
    assert d.symbols()[-1] == "s987"
    again = parse_description(str(d))
    assert again == d and hash(again) == hash(d)
    assert str(again) == str(d)


@pytest.mark.slow
def test_a_chain_of_3000_symbols_parses():
    d = parse_description(chain(3000))
    assert len(d.symbols()) == 3000
    assert parse_description(str(d)) == d


def test_text_size_limit():
    big = "(and (shape g1 = ball))" + " " * MAX_TEXT_CHARS
    for name in ("description", "plan", "problem"):
        with pytest.raises(ParseError, match=r"at most 4194304 \(4 MiB\)"):
            PARSERS[name](big)


def test_not_a_string_is_a_parse_error():
    with pytest.raises(ParseError, match="expected a text"):
        parse_description(b"(and (shape g1 = ball))")  # type: ignore[arg-type]


@pytest.mark.parametrize("char", ["\x00", "\x01", "\x1b", "\x7f", "\u200b"])
def test_control_characters_in_atoms_are_positioned_errors(char):
    with pytest.raises(ParseError, match=r"<string>:1:14: unexpected control character"):
        parse_description(f"(and (shape g{char}1 = ball))")
    with pytest.raises(InvalidPerceptError, match="not a valid atom"):
        Percept(f"pi{char}1", "vision", {"shape": "ball"})


def test_read_file_refuses_special_files(tmp_path):
    assert read_file(__file__).startswith('"""')
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    for path, words in [
        (fifo, "FIFO"),
        ("/dev/zero", "device"),
        (tmp_path, "directory"),
        (tmp_path / "missing", "No such file"),
    ]:
        with pytest.raises(ParseError, match=words) as e:
            read_file(path)
        assert str(e.value).startswith(f"{path}:0:0: ")
    big = tmp_path / "big.ptl"
    big.write_bytes(b" " * (MAX_TEXT_CHARS + 1))
    with pytest.raises(ParseError, match="at most 4194304"):
        read_file(big)
    bad = tmp_path / "bad.ptl"
    bad.write_bytes(b"(a \xff)")
    with pytest.raises(ParseError, match="UTF-8"):
        read_file(bad)


# ------------------------------------------------------------------ constructors
@pytest.mark.parametrize(
    "make",
    [
        lambda: PropertySpec("colour", ("red", "red")),
        lambda: PropertySpec("colour", ("red",), threshold=math.nan),
        lambda: PropertySpec("two words"),
        lambda: PropertySpec("ok\x00"),
        lambda: RelationSpec("near", RelationMeasure.DISTANCE, full=math.nan),
        lambda: RelationSpec("near", RelationMeasure.DISTANCE, threshold=math.inf),
        lambda: Vocabulary({"a": PropertySpec("b")}),
        lambda: AnchorStore(relocation_rate=math.nan),
        lambda: AnchorStore(relocation_rate=-1.0),
        lambda: AnchorStore(relocation_rate=math.inf),
        lambda: AnchorStore(relocation_rate="fast"),  # type: ignore[arg-type]
    ],
)
def test_constructors_raise_typed_errors(make):
    with pytest.raises(InvalidParameterError) as e:
        make()
    assert isinstance(e.value, AnchoringError) and isinstance(e.value, ValueError)
    assert str(e.value)


def test_noisy_camera_is_typed():
    from belief.errors import InvalidNoiseError
    from experiments.bench.instances import noisy_camera

    for fn, fp in [(math.nan, 0.0), (0.0, math.inf), (-0.1, 0.0), (1.0, 0.0)]:
        with pytest.raises(InvalidNoiseError):
            noisy_camera(fn, fp)


# ------------------------------------------------------------------ duplicate ids
def ball(pid: str, modality: str = "vision", mark: str = "t", **kw: object) -> Percept:
    return Percept(pid, modality, {"shape": "ball", "mark": mark}, **kw)  # type: ignore[arg-type]


def test_duplicate_ids_from_one_sensor_are_refused_everywhere():
    report = [ball("pi1", mark="t"), ball("pi1", mark="f")]
    desc = parse_description("(and (shape b1 = ball) (mark b1 = t))")
    with pytest.raises(DuplicatePerceptError, match=r"pi1 \(vision\)") as e:
        find_situation(desc, report)
    assert e.value.duplicates == (("pi1", "vision"),)
    with pytest.raises(DuplicatePerceptError):
        AnchorStore().find("b1", desc, report)
    with pytest.raises(DuplicatePerceptError):
        AnchorStore().find("b1", desc, list(reversed(report)))


def test_one_id_from_two_sensors_merges_in_any_order():
    a = ball("pi1", "vision", position=(1.0, 2.0), time=1.0)
    b = Percept("pi1", "olfaction", {"odor": "ethanol"}, time=1.0)
    one, other = merge_percepts([a, b]), merge_percepts([b, a])
    assert len(one) == 1
    assert one == other
    desc = parse_description("(and (shape b1 = ball) (mark b1 = t))")
    assert (
        find_situation(desc, [a, b]).outcome.result == find_situation(desc, [b, a]).outcome.result
    )
