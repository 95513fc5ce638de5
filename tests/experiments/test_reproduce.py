"""``python -m experiments reproduce --quick``: files, determinism across backends, resume."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from experiments.reproduce import main
from experiments.table1 import ALL_MODES, MODES, ROWS

pytestmark = pytest.mark.open3d
DETERMINISTIC = ("trials.csv", "summary.csv", "summary.md")


def run(out: Path, *extra: str) -> None:
    """A quick run; with fresh percept ids only unless ``extra`` says ``--ids``."""
    ids = [] if "--ids" in extra else ["--ids", "fresh"]
    assert main(["--quick", "--no-progress", "--out", str(out), *ids, *extra]) == 0


def test_quick_reproduction_writes_every_file_and_row(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    run(tmp_path / "serial", "--workers", "1", "--perception", "both", "--ids", "both")
    out = capsys.readouterr().out
    assert "Table 1 in simulation" in out and "| d | Multiple recoveries | 24 | 79.0% |" in out
    for name in (*DETERMINISTIC, "timings.csv", "timing.md", "config.json", "trials.jsonl"):
        assert (tmp_path / "serial" / name).exists(), name
    trials = list(csv.DictReader((tmp_path / "serial/trials.csv").read_text().splitlines()))
    assert len(trials) == 9 * len(ROWS)  # every mode, with point clouds and both ablations
    assert [r["mode"] for r in trials[:9]] == list(ALL_MODES)
    assert list(ALL_MODES[:3]) == ["paper", "probabilistic", "possibilistic"] == list(MODES)
    summary = list(csv.DictReader((tmp_path / "serial/summary.csv").read_text().splitlines()))
    assert [s["row"] for s in summary[::9]] == [r.key for r in ROWS]
    assert [s["mode"] for s in summary[:9]] == list(ALL_MODES)
    # the README's table: one line per row, a column per mode and per ablation
    table = (tmp_path / "serial/table1.md").read_text().splitlines()
    assert "ours, possibilistic mode [95% CI]" in table[0] and len(table) == 2 + len(ROWS)
    assert "ours, paper mode, stable-id ablation [95% CI]" in table[0]
    assert "ours, paper mode, id-percept ablation [95% CI]" in table[0]
    assert "(poss.)" in table[0] and "| d | Multiple recoveries | 24 | 79% |" in out
    config = json.loads((tmp_path / "serial/config.json").read_text())
    assert config["arguments"]["seed"] == 2005 and "gtsam" in config["versions"]
    # the same seed on two worker processes gives byte-identical result files
    run(tmp_path / "pool", "--workers", "2", "--perception", "both", "--ids", "both")
    for name in DETERMINISTIC:
        assert (tmp_path / "serial" / name).read_bytes() == (
            tmp_path / "pool" / name
        ).read_bytes(), name


def test_resume_after_a_partial_run(tmp_path: Path) -> None:
    full, part = tmp_path / "full", tmp_path / "part"
    run(full, "--workers", "1", "--rows", "a2", "c2")
    run(part, "--workers", "1", "--rows", "a2", "c2")
    lines = (part / "trials.jsonl").read_text().splitlines()
    assert json.loads(lines[2])["mode"] == "possibilistic"  # the trial killed mid-line
    (part / "trials.jsonl").write_text(
        "\n".join(lines[:2]) + "\n" + lines[2][:17]
    )  # killed mid-line
    for name in DETERMINISTIC:
        (part / name).unlink()
    run(part, "--workers", "1", "--rows", "a2", "c2")
    for name in DETERMINISTIC:
        assert (part / name).read_bytes() == (full / name).read_bytes(), name


def test_a_modes_results_do_not_depend_on_the_other_modes_run(tmp_path: Path) -> None:
    """``--semantics`` picks the run modes; each mode's trials are byte-identical whichever
    others run beside it (the seed's spawn key is the row and repetition, not the mode)."""
    rows = ["--workers", "1", "--rows", "a3", "b2", "c2", "--trials", "2"]
    run(tmp_path / "both", *rows)
    run(tmp_path / "prob", *rows, "--semantics", "probabilistic")
    run(tmp_path / "poss", *rows, "--semantics", "possibilistic")

    def lines(name: str) -> list[str]:
        return (tmp_path / name / "trials.csv").read_text().splitlines()

    both = lines("both")
    assert len(both) == 1 + 3 * 2 * 3
    for name, mode in (("prob", "probabilistic"), ("poss", "possibilistic")):
        got = lines(name)
        assert got[0] == both[0]
        assert {line.split(",")[3] for line in got[1:]} == {"paper", mode}
        assert got[1:] == [line for line in both[1:] if line.split(",")[3] in ("paper", mode)]
    assert "possibilistic" not in (tmp_path / "prob/summary.md").read_text()
    assert "possibilistic" not in (tmp_path / "prob/table1.md").read_text()


def test_bad_arguments(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["--trials", "0", "--out", str(tmp_path)]) == 2
    assert "argument --trials: must be from 1 to 10000, got 0" in capsys.readouterr().err
    run(tmp_path / "x", "--workers", "1", "--rows", "a2")
    capsys.readouterr()
    x = ["--quick", "--no-progress", "--out", str(tmp_path / "x"), "--rows", "a2", "--ids", "fresh"]
    assert main([*x, "--seed", "7"]) == 4  # another seed, same directory
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "holds trials of another run (seed: 2005 != 7)" in err
    assert "--restart" in err
    assert main([*x, "--semantics", "possibilistic"]) == 4  # other run modes, same directory
    assert "modes: " in capsys.readouterr().err
    assert main(["--semantics", "fuzzy", "--out", str(tmp_path / "y")]) == 2
    assert "invalid choice: 'fuzzy'" in capsys.readouterr().err


@pytest.mark.dask
def test_tiny_sweep_on_a_local_dask_cluster_matches_the_serial_run(tmp_path: Path) -> None:
    run(tmp_path / "serial", "--workers", "1", "--rows", "a2", "c1")
    run(tmp_path / "dask", "--workers", "2", "--dask", "local", "--rows", "a2", "c1")
    for name in DETERMINISTIC:
        assert (tmp_path / "serial" / name).read_bytes() == (
            tmp_path / "dask" / name
        ).read_bytes(), name


def test_regression_a4_rep40_probabilistic_does_not_crash() -> None:
    """Found by a full run: every hypothesis agreed on the anchor, so the gtsam record had no
    anchor variable to query."""
    from experiments.table1 import ROWS, trial_specs
    from experiments.table1 import run_trial as trial

    row = next(r for r in ROWS if r.key == "a4")
    spec = next(s for s in trial_specs(2005, 41, [row], ["probabilistic"]) if s.params["rep"] == 40)
    assert trial(spec)["outcome"] not in ("internal-error", "hang")


def test_run_modes_and_their_configurations() -> None:
    from belief.worlds import Semantics
    from experiments.table1 import MODES_BY_SEMANTICS, recovery_config
    from planning.recovery import Mode

    assert MODES == ("paper", "probabilistic", "possibilistic")
    assert MODES_BY_SEMANTICS["both"] == MODES
    got = {m: (recovery_config(m).mode, recovery_config(m).semantics) for m in MODES}
    assert got == {
        "paper": (Mode.PAPER, Semantics.PROBABILISTIC),
        "probabilistic": (Mode.PROBABILISTIC, Semantics.PROBABILISTIC),
        "possibilistic": (Mode.PROBABILISTIC, Semantics.POSSIBILISTIC),
    }
    with pytest.raises(ValueError, match="unknown run mode 'fuzzy'"):
        recovery_config("fuzzy")


def _summary(modes: tuple[str, ...]) -> list[dict[str, object]]:
    from experiments.table1 import summarize

    rows = [
        {
            "row": r,
            "mode": m,
            "anchors": 1,
            "correct": int(m != "paper"),
            "actions": 3 + j,
            "recoveries": 1,
        }
        for r in ("a2", "c1")
        for j, m in enumerate(modes)
    ]
    return summarize(rows)


def test_the_readme_table_has_a_column_per_mode() -> None:
    from experiments.table1 import table_markdown

    timing = {("a2", "probabilistic"): (0.004, 0.011), ("a2", "possibilistic"): (0.003, 0.010)}
    text = table_markdown(_summary(MODES), timing).splitlines()
    head = [c.strip() for c in text[0].strip("|").split("|")]
    assert head[4:] == [
        "ours, paper mode [95% CI]",
        "ours, probabilistic mode [95% CI]",
        "ours, possibilistic mode [95% CI]",
        "mean actions (paper / prob. / poss.)",
        "planning median / max, ms (prob.)",
        "planning median / max, ms (poss.)",
    ]
    assert text[1] == "|" + "---|" * len(head)
    assert text[2] == (
        "| a2 | Find 2 odors | 11 | 82% | 0% [0, 79] | 100% [21, 100] | 100% [21, 100] "
        "| 3.0 / 4.0 / 5.0 | 4 / 11 | 3 / 10 |"
    )
    assert text[3].endswith("| - | - |")  # c1 has no planning times
    two = table_markdown(_summary(("paper", "probabilistic"))).splitlines()
    assert "possibilistic" not in two[0] and "mean actions (paper / prob.)" in two[0]


@pytest.mark.parametrize("modes", [MODES, ("paper", "probabilistic")])
def test_the_success_figure_has_a_bar_per_mode(modes: tuple[str, ...]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from experiments.figures import plot_success

    fig, ax = plt.subplots()
    plot_success(_summary(modes), ax)
    assert len(ax.patches) == 2 * (1 + len(modes))  # two rows: the paper's bar, one per mode
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert [lab for lab in labels if "possibilistic" in lab] == (
        ["simulation, possibilistic mode (95% CI)"] if "possibilistic" in modes else []
    )
    plt.close(fig)


def test_true_sensors_flag_gives_the_simulator_another_sensor_model(tmp_path: Path) -> None:
    """Mis-specification: ``--true-sensors FILE`` sets the simulator's noise, not the belief's."""
    from belief.sensor_model import Detection, SensorModel
    from experiments.table1 import ROW_BY_KEY, build, trial_specs

    model = SensorModel.default().with_(mark=Detection(0.5, 0.1))
    path = tmp_path / "worse.sensors"
    path.write_text(model.text())
    mode = "probabilistic+id-percepts"  # the camera's rates are the id percepts' drawn noise
    spec = trial_specs(2005, 1, [ROW_BY_KEY["c2"]], [mode], path.read_text())[0]
    scenario, recovery = build(spec)
    assert (scenario.robot.noise.mark_detect_prob, scenario.robot.noise.false_mark_rate) == (
        0.5,
        0.1,
    )
    assert recovery.config.noise == SensorModel.default()  # the belief keeps the library's model
    plain = trial_specs(2005, 1, [ROW_BY_KEY["c2"]], [mode])[0]
    assert "true_sensors" not in plain.params  # default runs are unchanged
    out = tmp_path / "run"
    code = main(["--quick", "--rows", "c2", "--semantics", "probabilistic", "--workers", "1",
                 "--no-progress", "--out", str(out), "--true-sensors", str(path)])  # fmt: skip
    assert code == 0
    assert "detection 0.5" in (out / "config.json").read_text()
    bad = tmp_path / "bad.sensors"
    bad.write_text("(sensor-model x (observe mark :from nowhere))")
    assert main(["--quick", "--out", str(tmp_path / "r2"), "--true-sensors", str(bad)]) == 5
