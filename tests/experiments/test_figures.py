"""The experiments' figures: maps named by their trial, the Table 1 legend, the faults table."""

from __future__ import annotations

import re
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from experiments.figures import map_figures, map_name
from experiments.table1 import ROWS, trial_specs


@pytest.mark.open3d
def test_map_named_by_its_trial(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    titles: list[str] = []
    save = matplotlib.figure.Figure.savefig

    def keep(fig, path, **kw):  # the titles, read as the figure is written
        titles.append(fig.get_suptitle())
        titles.append(fig.axes[0].get_title())
        return save(fig, path, **kw)

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", keep)
    paths = map_figures(2005, ["c2"], tmp_path)
    assert [p.name for p in paths] == ["map_c2_0000_probabilistic_seed2005.png"]
    assert paths[0].stat().st_size > 10_000
    assert (
        titles[0]
        == "Table 1, c2: Find can near ball with mark\ntrial c2/0000/probabilistic, seed 2005"
    )
    outcome = r"(correct|(wrong|clean-failure|internal-error|hang) \(truth [\w-]+\))"
    assert re.fullmatch(rf"g1: (anchored \w+|[a-z-]+), {outcome}; \d+ actions", titles[1])


def test_map_name() -> None:
    spec = trial_specs(7, 1, [next(r for r in ROWS if r.key == "d")], ["paper"])[0]
    assert map_name(spec) == "map_d_0000_paper_seed7.png"
    plt.close("all")
