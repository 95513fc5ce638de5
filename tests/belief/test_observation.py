"""The typed observation: printing, reading, equality and its cached hash."""

from __future__ import annotations

import os
import pickle
import subprocess
import sys
from dataclasses import replace

import pytest

from belief.errors import BeliefError
from belief.observation import Observation


def test_prints_and_reads_back() -> None:
    for o in (
        Observation("mark!", ("pi2",), "t"),
        Observation("touching!", ("cup1", "cup2"), "f"),
        Observation("door!", (), "open"),
    ):
        assert Observation.parse(str(o)) == o
    assert str(Observation("near!", ["b1"], "pi3")) == "(near! b1 = pi3)"  # type: ignore[arg-type]


@pytest.mark.parametrize(("name", "args", "value"), [("mark!", ("p i",), "t"), ("=", (), "t"),
                                                     ("mark!", ("pi2",), "")])  # fmt: skip
def test_parts_must_be_atoms(name: str, args: tuple[str, ...], value: str) -> None:
    with pytest.raises(BeliefError, match="is not an atom"):
        Observation(name, args, value)


def test_equal_values_hash_alike_and_replace_rehashes() -> None:
    a, b = Observation("odor!", ("cup1",), "ethanol"), Observation("odor!", ("cup1",), "ethanol")
    assert a == b and hash(a) == hash(b) and a is not b
    other = replace(a, value="other")
    assert other == Observation("odor!", ("cup1",), "other")
    assert {a: 1, other: 2}[Observation("odor!", ("cup1",), "other")] == 2
    assert repr(a) == "Observation(name='odor!', args=('cup1',), value='ethanol')"


def test_a_value_pickled_in_another_process_hashes_as_here() -> None:
    """The cached hash is not pickled: string hashes differ between processes."""
    code = (
        "import pickle, sys; from belief.observation import Observation; "
        "sys.stdout.buffer.write(pickle.dumps(Observation('mark!', ('pi2',), 't')))"
    )
    env = {**os.environ, "PYTHONHASHSEED": "12345"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, env=env, check=True)
    theirs = pickle.loads(out.stdout)
    here = Observation("mark!", ("pi2",), "t")
    assert theirs == here and hash(theirs) == hash(here)
    assert {here: "found"}[theirs] == "found"
