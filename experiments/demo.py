"""The paper's anchoring situations, printed step by step: ``python -m experiments demo``.

Prints the paper's table of anchoring cases (§3), then builds each of its
situations from percepts: the worked example (§3, a garbage can near a ball
whose mark faces away) and setups a to c and case 5 (§5); it classifies each by
the table of cases and shows what the anchoring module decides, before and
after the observation that resolves it. It runs no simulation and no planner,
and takes about a second; ``python -m experiments reproduce`` runs the
recoveries themselves.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence

from anchoring import AnchorStore, Percept, find_situation, parse_description
from anchoring.cases import table
from experiments import cli
from planning.cli import exit_codes_help

PROG = "python -m experiments demo"


def _rule(title: str) -> None:
    print()
    print(f"== {title} ".ljust(78, "="))


def case_table() -> None:
    """Print the paper's table of cases as the library computes it."""
    _rule("The table of anchoring cases (paper §3)")
    print(f"{'case':>4}  {'full':>4}  {'partial':>7}  {'definite':<22}  indefinite")
    for case, full, partial, definite, indefinite in table():
        d = f"{definite.result.value} / {definite.action.value}"
        i = f"{indefinite.result.value} / {indefinite.action.value}"
        print(f"{case:>4}  {full:>4}  {partial:>7}  {d:<22}  {i}")
    cautious = table(cautious=True)[3][3]
    print(f"case 4, definite, cautious: {cautious.result.value} / {cautious.action.value}")


def worked_example() -> None:
    """The relational example of §3: a garbage can near a red ball with a mark."""
    _rule("Worked example (§3): 'g1 is a garbage can near a red ball with a mark'")
    d = parse_description(
        "(and (shape g1 = garbage-can) (near g1 b1 = t) (shape b1 = ball) (color b1 = red)"
        " (mark b1 = t))"
    )
    can = Percept("pi1", properties={"shape": "garbage-can", "color": "green"}, position=[2, 1])
    ball = Percept("pi2", properties={"shape": "ball", "color": "red"}, position=[2.5, 1.2])
    s = find_situation(d, [can, ball])
    print(s)
    print("-> the ball must be observed from other viewpoints, looking for its mark.")
    seen = find_situation(d, [can, ball.with_properties(mark="t")])
    print(f"after the mark is seen from r1_3: {seen.outcome}; anchor g1 -> {seen.selected}")


def complementary_sensors() -> None:
    """Setup (a): green cups that only the e-nose can tell apart."""
    _rule("Setup (a): 'the green cup that smells of ethanol' (3 cups)")
    store = AnchorStore()
    cups = [
        Percept(f"pi{i}", properties={"shape": "cup", "color": "green"}, position=[i, 0.0])
        for i in range(1, 4)
    ]
    desc = "(and (shape c1 = cup) (color c1 = green) (odor c1 = ethanol))"
    out = store.find("c1", desc, cups)
    print(out)
    smells = {"pi1": "water", "pi2": "ethanol", "pi3": "vinegar"}
    sniffed = [c.merged(Percept(c.id, "olfaction", {"odor": smells[c.id]})) for c in cups]
    out = store.find("c1", desc, sniffed)
    print(f"after smelling every cup: {out}")


def displaced_objects() -> None:
    """Setup (b): the marked gas bottle, rearranged, must be reacquired."""
    _rule("Setup (b): reacquire the gas bottle gb-b with a white mark")
    store = AnchorStore()
    bottles = [
        Percept("pi1", properties={"shape": "gas-bottle", "mark": "t"}, position=[3.0, 1.0]),
        Percept("pi2", properties={"shape": "gas-bottle"}, position=[3.0, 2.0]),
    ]
    print(store.find("gb-b", "(and (shape gb-b = gas-bottle) (mark gb-b = t))", bottles))
    later = [
        Percept("q1", properties={"shape": "gas-bottle"}, position=[3.2, 1.3], time=120.0),
        Percept("q2", properties={"shape": "gas-bottle"}, position=[2.8, 0.8], time=120.0),
    ]
    out = store.reacquire("gb-b", later)
    print(f"after the bottles were moved, mark turned away: {out}")
    assert out.situation is not None
    print(f"  candidates inside the position gate: {out.situation.to_text()}")


def relations() -> None:
    """Setup (c): the can near an occluded ball."""
    _rule("Setup (c1): 'the green garbage can near the red ball', ball hidden")
    d = "(and (shape g1 = garbage-can) (color g1 = green) (near g1 b1 = t) (shape b1 = ball)"
    d += " (color b1 = red))"
    cans = [
        Percept("pi1", properties={"shape": "garbage-can", "color": "green"}, position=[1, 3]),
        Percept("pi2", properties={"shape": "garbage-can", "color": "green"}, position=[4, 3]),
    ]
    s = find_situation(parse_description(d), cans)
    print(s)
    ball = Percept("pi3", properties={"shape": "ball", "color": "red"}, position=[4.4, 3.3])
    found = find_situation(parse_description(d), [*cans, ball])
    print(f"after the tour finds the ball: {found.outcome}; g1 -> {found.selected}")


def conflict() -> None:
    """Case 5: a definite description that two percepts fully match."""
    _rule("Case 5: 'the green cup' with two green cups in view")
    cups = [Percept(f"pi{i}", properties={"shape": "cup", "color": "green"}) for i in (1, 2)]
    out = AnchorStore().find("c1", "(and (shape c1 = cup) (color c1 = green))", cups)
    print(out)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the demo; returns the process exit code."""
    return cli.run_command(PROG, _parser(), argv, _demo)


def _parser() -> argparse.ArgumentParser:
    return cli.Parser(
        prog=PROG,
        description="Print the paper's table of anchoring cases, then build each of its "
        "anchoring situations from percepts (the worked example of section 3, setups a to c, "
        "case 5) and show what the anchoring module decides, before and after the observation "
        "that resolves it. No simulation and no planner: it takes about a second (python -m "
        "experiments reproduce runs the recoveries).",
        epilog=exit_codes_help(),
    )


def _demo(args: argparse.Namespace) -> int:
    case_table()
    worked_example()
    complementary_sensors()
    displaced_objects()
    relations()
    conflict()
    print()
    return 0
