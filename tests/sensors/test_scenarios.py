"""The paper's four setups build from a seed and produce the percepts the paper describes."""

from __future__ import annotations

import numpy as np
import pytest

from anchoring import Percept, find_situation, parse_description
from sensors import InvalidWorldError, Scenario, SensorNoise, make_scenario
from sensors.scenarios import FAMILIES

pytestmark = pytest.mark.open3d

PERFECT = SensorNoise.perfect()
SEEDS = range(4)


def _by_name(s: Scenario, percepts: list[Percept]) -> dict[str, Percept]:
    return {s.truth(p.id).name: p for p in percepts}


def _case(s: Scenario, percepts: list[Percept], index: int = 0) -> int:
    return find_situation(parse_description(s.targets[index].description), percepts).case


@pytest.mark.parametrize("n", [2, 3, 4, 5])
def test_a_cups_odor_only_up_close(n: int) -> None:
    for seed in SEEDS:
        s = make_scenario("a", n, np.random.default_rng(seed), PERFECT)
        # the setup's premise (every cup in the first image) is the ray cast's ground truth;
        # the point-cloud pipeline may miss a cup of 20 pixels, as a real one would
        s.robot.perception = "ids"
        assert s.places[0] == "r1_1"
        assert len(s.places) == n + 1
        cups = [o for o in s.world.objects if o.name.startswith("cup_")]
        assert len(cups) == n
        assert all(o.color == "green" for o in cups)
        assert len({o.odor for o in cups}) == n
        seen = _by_name(s, s.robot.look())
        assert {o.name for o in cups} <= set(seen)
        assert all("odor" not in p.properties for p in seen.values())
        assert _case(s, list(seen.values())) == 2  # only partial matches: the odour is unobserved
        answer = s.answer
        assert answer is not None
        pid = s.robot.percept_id(answer)
        assert pid is not None
        assert "odor" in s.robot.smell(pid).unobserved  # too far from r1_1
        i = [o.name for o in cups].index(answer)
        place = f"r1_{i + 2}"
        assert s.world.smellable_from(answer, place)
        s.robot.move_to(place)
        assert s.robot.smell(pid).most_likely("odor") == "ethanol"
        assert s.is_correct(pid)
        assert not s.is_correct("f")


@pytest.mark.parametrize("n", [2, 3, 4])
def test_b_bottles_mark_then_rearranged(n: int) -> None:
    for seed in SEEDS:
        rng = np.random.default_rng(seed)
        s = make_scenario("b", n, rng, PERFECT)
        seen = _by_name(s, s.robot.look())
        bottles = [o.name for o in s.world.objects if o.kind.name == "gas-bottle"]
        assert len(bottles) == n
        assert set(bottles) <= set(seen)
        assert len({s.world.object(b).color for b in bottles}) == 1
        marked = [b for b in bottles if "mark" in seen[b].properties]
        assert marked == [s.answer]
        assert _case(s, list(seen.values())) in (3, 4)  # the first Find is easy
        before = {b: s.world.object(b).xy for b in bottles}
        s.rearrange(rng)
        assert any(np.linalg.norm(s.world.object(b).xy - before[b]) > 0.1 for b in bottles)
        again = _by_name(s, s.robot.look())
        assert not any("mark" in p.properties for p in again.values())
        assert s.robot.percept_id(s.answer) == again[s.answer].id  # fresh ids: the newest
        views = [p for p in s.places[1:] if s.world.mark_visible_from(s.answer, p)]
        assert views
        s.robot.move_to(views[0])
        assert "mark" in _by_name(s, s.robot.look(target=again[s.answer].id))[s.answer].properties


def test_c1_ball_hidden_from_the_start() -> None:
    for seed in SEEDS:
        s = make_scenario("c1", None, np.random.default_rng(seed), PERFECT)
        seen = _by_name(s, s.robot.look())
        assert set(seen) == {"can_1", "can_2"}
        assert not s.world.visible_from("ball_1", "r1_1")
        view_places = [p for p in s.places if s.world.visible_from("ball_1", p)]
        assert view_places
        s.robot.move_to(view_places[0])
        now = _by_name(s, s.robot.look())
        assert "ball_1" in now
        ball = now["ball_1"]
        assert ball.properties["shape"] == {"ball": 1.0}
        assert ball.properties["color"] == {"red": 1.0}
        other = "can_2" if s.answer == "can_1" else "can_1"
        assert ball.distance_to(seen[s.answer]) < 0.6  # near (degree 1)
        assert ball.distance_to(seen[other]) > 1.1  # not near
        sit = find_situation(parse_description(s.description), [*seen.values(), ball])
        assert [c.percept.id for c in sit.complete] == [seen[s.answer].id]
        assert s.is_correct(seen[s.answer].id)


def test_c2_mark_on_the_secondary_turned_away() -> None:
    for seed in SEEDS:
        s = make_scenario("c2", None, np.random.default_rng(seed), PERFECT)
        seen = _by_name(s, s.robot.look())
        assert set(seen) == {"can_1", "ball_1"}
        assert "mark" in seen["ball_1"].unobserved
        # the paper's worked example: primary case 3, secondary case 2 -> situation case 2
        assert _case(s, list(seen.values())) == 2
        views = [p for p in s.places if s.world.mark_visible_from("ball_1", p)]
        assert views
        assert "r1_1" not in views
        s.robot.move_to(views[0])
        now = _by_name(s, s.robot.look(target=seen["ball_1"].id))
        assert now["ball_1"].properties["mark"] == {"t": 1.0}
    s = make_scenario("c2", None, np.random.default_rng(0), PERFECT, with_mark=False)
    assert s.answer is None
    assert s.is_correct(None)


def test_d_three_cans_with_complications() -> None:
    flags = set()
    for seed in range(8):
        s = make_scenario("d", None, np.random.default_rng(seed), PERFECT)
        assert [t.symbol for t in s.targets] == ["g1", "g2", "g3"]
        assert s.home == "r1_1"
        mh, bh = s.info["mark_hidden"], s.info["ball_hidden"]
        flags.add((mh, bh))
        s.robot.move_to("r1_2")
        g1 = s.targets[0].answer
        assert g1 is not None
        seen = _by_name(s, s.robot.look())
        assert {"green_can_1", "green_can_2"} <= set(seen)
        assert ("mark" in seen[g1].properties) == (not mh)
        s.robot.move_to("r1_3")
        seen = _by_name(s, s.robot.look())
        assert {"blue_can_1", "blue_can_2"} <= set(seen)
        assert ("ball_1" in seen) == (not bh)
        s.robot.move_to("r1_4")
        seen = _by_name(s, s.robot.look())
        assert _case(s, list(seen.values()), 2) == 3
        assert s.robot.move_to("r1_1").ok
    assert len(flags) >= 3  # the seeds give different complications
    s = make_scenario(
        "d", None, np.random.default_rng(0), PERFECT, mark_hidden=True, ball_hidden=True
    )
    assert s.info["mark_hidden"]
    assert s.info["ball_hidden"]


def test_d_has_as_many_ambiguous_anchorings_as_the_papers_runs() -> None:
    # sensors.scenarios.multiple: the paper's 8 runs had 2-3 plain ones and a hidden mark and/or
    # an occluded ball in the others, between a quarter and a half of the 24 anchorings
    infos = [make_scenario("d", None, np.random.default_rng(s), PERFECT).info for s in range(24)]
    ambiguous = sum(i["mark_hidden"] + i["ball_hidden"] for i in infos)
    plain = sum(not (i["mark_hidden"] or i["ball_hidden"]) for i in infos)
    assert 3 * 24 / 4 <= ambiguous <= 3 * 24 / 2
    assert 24 / 8 < plain < 24 / 2
    assert any(i["mark_hidden"] and i["ball_hidden"] for i in infos)


@pytest.mark.parametrize("family", FAMILIES)
def test_same_seed_same_world_and_percepts(family: str) -> None:
    def run(seed: int) -> tuple[list[tuple[str, float, float, float]], list[Percept]]:
        s = make_scenario(family, None, np.random.default_rng(seed))
        layout = [(o.name, o.x, o.y, o.yaw) for o in s.world.objects]
        out = s.robot.look()
        s.robot.move_to(s.places[1])
        return layout, out + s.robot.look()

    assert run(5) == run(5)
    assert run(5)[0] != run(6)[0]


def test_bad_scenario_requests() -> None:
    rng = np.random.default_rng(0)
    with pytest.raises(InvalidWorldError, match="unknown setup"):
        make_scenario("e", None, rng)
    with pytest.raises(InvalidWorldError, match="2 to 5"):
        make_scenario("a", 6, rng)
    with pytest.raises(InvalidWorldError, match="fixed number"):
        make_scenario("c1", 3, rng)
    with pytest.raises(InvalidWorldError, match="no rearrange"):
        make_scenario("a", 2, rng).rearrange(rng)


def test_scenarios_pickle_for_workers() -> None:
    import pickle

    for family in ("c2", "b"):
        s = make_scenario(family, None, np.random.default_rng(2), PERFECT)
        first = s.robot.look()
        copy = pickle.loads(pickle.dumps(s))
        assert copy.robot.look() == s.robot.look()
        names = [copy.robot.truth(p.id).name for p in copy.robot.look()]
        assert [s.robot.truth(p.id).name for p in first] == names
    before = [(o.name, o.x) for o in s.world.objects]
    copy.rearrange(np.random.default_rng(0))
    assert copy.world is copy.robot.world
    assert [(o.name, o.x) for o in s.world.objects] == before


def _naive_find_a(s: Scenario) -> str | None:
    """Sniff each green cup seen from r1_1 (from the place nearest it); pick the first 'ethanol'."""
    for p in s.robot.look():
        if p.most_likely("shape") != "cup" or p.most_likely("color") != "green":
            continue
        assert p.position is not None
        near = s.world.places_within(p.position, 0.5)
        if not near:
            continue
        s.robot.move_to(near[0])
        if s.robot.smell(p.id).most_likely("odor") == "ethanol":
            return p.id
    return None


def test_a_success_rate_falls_with_enose_accuracy() -> None:
    rates = {}
    for acc in (1.0, 0.6):
        ok = 0
        for seed in range(30):
            noise = SensorNoise.perfect(enose_accuracy=acc)
            s = make_scenario("a", None, np.random.default_rng(100 + seed), noise)
            ok += s.is_correct(_naive_find_a(s))
        rates[acc] = ok / 30
    assert rates[1.0] == 1.0
    assert rates[0.6] < 0.85
