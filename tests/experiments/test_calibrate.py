from __future__ import annotations

import json
import shlex
from importlib import resources
from pathlib import Path

import pytest

from belief.sensor_model import Accuracy, Detection, SensorModel
from experiments.calibrate import main
from sensors.noise import SensorNoise

PROG = "python -m experiments calibrate"


def _run(tmp_path: Path, *extra: str, scenes: int = 12) -> tuple[int, Path, Path]:
    out, tables = tmp_path / "cal.sensors", tmp_path / "cal.json"
    argv = ["--seed", "2005", "--scenes", str(scenes), "--perception", "ids", "--no-progress"]
    code = main([*argv, *extra, "--out", str(out), "--position-out", str(tables)])
    return code, out, tables


def test_a_calibration_with_ids_perception_measures_the_simulators_rates(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, out, tables = _run(tmp_path, scenes=60)
    assert code == 0
    model = SensorModel.load(out)
    noise = SensorNoise()  # the simulator's rates (the hand-set model's)
    mark = model["mark"].likelihood
    presence = model["presence"].likelihood
    assert isinstance(mark, Detection) and isinstance(presence, Detection)
    t = json.loads(tables.read_text())
    assert t["mark"]["visible"] >= 40 and t["mark"]["hidden"] >= 500  # enough samples
    assert mark.detection == pytest.approx(noise.mark_detect_prob, abs=0.08)
    assert mark.false_alarm == pytest.approx(noise.false_mark_rate, abs=0.015)
    assert presence.detection == pytest.approx(1 - noise.miss_rate, abs=0.04)
    for name, confusion in (("shape", noise.shape_confusion), ("color", noise.color_confusion)):
        lik = model[name].likelihood
        assert isinstance(lik, Accuracy)
        # partly occluded objects are confused more often (occluded_confusion)
        assert 1 - confusion - 0.06 <= lik.accuracy < 1.0
        assert lik.classes == len(t[name]["values"])
    for name in ("odor", "near", "touching"):  # not measured: the hand-set model's
        assert model[name] == SensorModel.default()[name]
    bins = t["position"]["bins"]
    # whole views only (the pipeline adds a cut segment's error itself)
    assert 0 < sum(b["count"] for b in bins) <= t["shape"]["n"]
    near = [b for b in bins if b["range_max"] <= 2.0 and b["count"] >= 20]
    far = [b for b in bins if b["range_min"] >= 4.0 and b["count"] >= 5]
    assert near and far
    # the range noise grows with range (SensorNoise.position_sd_per_m)
    assert max(b["rms_range"] for b in near) < max(b["rms_range"] for b in far)
    assert all(0 < b["rms_range"] < 0.5 and 0 < b["rms_lateral"] < 0.5 for b in bins)
    text = out.read_text()
    assert text.startswith("; Written by experiments/calibrate.py")
    assert "--scenes 60 --perception ids" in text and "faults none" in text
    assert f"{t['mark']['reported_hidden']} of {t['mark']['hidden']}" in text
    assert "mark       detection" in capsys.readouterr().out


def test_reflections_raise_the_false_mark_rate(tmp_path: Path) -> None:
    code, plain, _ = _run(tmp_path / "plain")
    assert code == 0
    code, reflective, tables = _run(tmp_path / "refl", "--fault", "reflection:0.3")
    assert code == 0
    base = SensorModel.load(plain)["mark"].likelihood
    refl = SensorModel.load(reflective)["mark"].likelihood
    assert isinstance(base, Detection) and isinstance(refl, Detection)
    assert base.false_alarm < 0.06 and refl.false_alarm > 0.2
    assert "faults reflection:0.3" in reflective.read_text()
    assert json.loads(tables.read_text())["faults"] == ["reflection:0.3"]


def test_a_mark_that_tells_nothing_writes_no_model(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Every detection reported with a mark: the tables are written, the model is not."""
    out = tmp_path / "cal.sensors"
    out.write_text("old\n")
    code, _, tables = _run(tmp_path, "--fault", "reflection:1.0")
    assert code == 1
    assert out.read_text() == "old\n"  # untouched: written atomically or not at all
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cal.json", "cal.sensors"]
    assert json.loads(tables.read_text())["mark"]["false_alarm"] > 0.9
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"{PROG}: a mark is reported on") and "\n" not in err


def test_too_few_scenes_give_no_model(tmp_path: Path) -> None:
    code, out, tables = _run(tmp_path, scenes=1)  # setup a: cups, no mark anywhere
    assert code == 1 and not out.exists()
    assert json.loads(tables.read_text())["mark"]["visible"] == 0


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--scenes", "0"], "--scenes: must be from 1 to"),
        (["--scenes", "many"], "--scenes: not an integer"),
        (["--seed", "-1"], "--seed: must be a non-negative integer"),
        (["--perception", "sonar"], "--perception: invalid choice"),
        (["--fault", "reflection"], "expected KIND:RATE"),
        (["--fault", "glare:0.2"], "unknown fault kind 'glare'"),
        (["--fault", "reflection:1.5"], "must be a probability in [0, 1]"),
        (["--fault", "reflection:nan"], "must be a probability in [0, 1]"),
        (["--position-out", "OUT"], "--out and --position-out name the same file"),
        (["--out", "DIR"], "is a directory"),
    ],
)
def test_bad_options_are_one_line_usage_errors(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str], message: str
) -> None:
    out = tmp_path / "cal.sensors"
    argv = [str(out) if a == "OUT" else str(tmp_path) if a == "DIR" else a for a in argv]
    base = ["--scenes", "1", "--perception", "ids", "--no-progress", "--out", str(out)]
    assert main([*base, *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"{PROG}: ") and message in err and "\n" not in err
    assert not out.exists()


def test_out_is_required(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["--scenes", "1"]) == 2
    assert "--out" in capsys.readouterr().err


def test_a_calibration_of_the_point_cloud_pipeline(tmp_path: Path) -> None:
    """The pipeline's rates are measured, not drawn: presence, shapes and colours mostly
    right, and its whole-view positions within centimetres near the robot."""
    out, tables = tmp_path / "cal.sensors", tmp_path / "cal.json"
    argv = ["--seed", "7", "--scenes", "15", "--perception", "cloud", "--no-progress"]
    assert main([*argv, "--out", str(out), "--position-out", str(tables)]) == 0
    model, t = SensorModel.load(out), json.loads(tables.read_text())
    assert t["perception"] == "cloud"
    presence, shape = model["presence"].likelihood, model["shape"].likelihood
    assert isinstance(presence, Detection) and presence.detection > 0.9
    assert isinstance(shape, Accuracy) and shape.accuracy > 0.9
    near = [b for b in t["position"]["bins"] if b["range_max"] <= 2.5 and b["count"] >= 10]
    assert near and all(b["rms_range"] < 0.05 and b["rms_lateral"] < 0.05 for b in near)


def test_the_shipped_calibrated_model_loads_and_says_how_it_was_made() -> None:
    text = (resources.files("belief") / "models" / "calibrated.sensors").read_text()
    model = SensorModel.calibrated()
    assert model.name == "calibrated"
    assert set(model.observables) == set(SensorModel.default().observables)
    assert model != SensorModel.default()
    assert "python -m experiments calibrate" in text and "perception cloud" in text


@pytest.mark.slow
def test_the_shipped_calibrated_model_is_what_its_command_writes(tmp_path: Path) -> None:
    """Run the command named in the file's header again: the same model comes out."""
    text = (resources.files("belief") / "models" / "calibrated.sensors").read_text()
    command = text.splitlines()[1].removeprefix(";").strip()
    words = shlex.split(command)[4:]  # after python -m experiments calibrate
    i, j = words.index("--out"), words.index("--position-out")
    words[i + 1], words[j + 1] = str(tmp_path / "c.sensors"), str(tmp_path / "c.json")
    assert main([*words, "--no-progress"]) == 0
    assert SensorModel.load(tmp_path / "c.sensors") == SensorModel.calibrated()


# ----------------------------------------------------------------- --sensor-model


def test_the_belief_model_of_a_trial() -> None:
    from experiments.table1 import belief_model

    hand, calibrated = SensorModel.default(), SensorModel.calibrated()
    assert belief_model({}, "cloud") == calibrated  # the default: calibrated
    assert belief_model({"sensor_model": "calibrated"}, "cloud") == calibrated
    assert belief_model({"sensor_model": "calibrated"}, "ids") == hand  # ids: the simulator's
    assert belief_model({"sensor_model": "hand"}, "cloud") == hand
    worse = hand.with_(mark=Detection(0.6, 0.3))
    params = {"sensor_model": "file", "sensor_model_text": worse.text()}
    assert belief_model(params, "ids") == worse  # a file is used whatever the perception
    with pytest.raises(ValueError, match="unknown sensor model"):
        belief_model({"sensor_model": "guess"}, "ids")


def test_the_sensor_model_flag_travels_with_the_trials_and_a_resume_checks_it(
    tmp_path: Path,
) -> None:
    from experiments import faults, reproduce
    from experiments.table1 import ROW_BY_KEY, build, trial_specs

    worse = SensorModel.default().with_(mark=Detection(0.6, 0.3))
    path = tmp_path / "worse.sensors"
    path.write_text(worse.text())
    params = {"sensor_model": "file", "sensor_model_text": worse.text()}
    spec = trial_specs(2005, 1, [ROW_BY_KEY["c2"]], ["probabilistic"], None, params)[0]
    scenario, recovery = build(spec)
    assert recovery.config.noise == worse
    assert scenario.robot.noise == SensorNoise()  # the simulator's noise is not the belief's
    fspec = faults.trial_specs(2005, 1, [ROW_BY_KEY["c2"]], ["reflection"], [0.2], ("paper",),
                               sensor_model=params)[0]  # fmt: skip
    assert fspec.params["sensor_model_text"] == worse.text()
    out = tmp_path / "run"
    argv = ["--quick", "--rows", "c2", "--semantics", "probabilistic", "--ids", "fresh",
            "--workers", "1", "--no-progress", "--out", str(out)]  # fmt: skip
    assert reproduce.main([*argv, "--sensor-model", str(path)]) == 0
    config = json.loads((out / "config.json").read_text())
    assert config["arguments"]["sensor_model"] == str(path)
    assert reproduce.main([*argv, "--sensor-model", "hand"]) == 4  # another run's trials
    bad = tmp_path / "bad.sensors"
    bad.write_text("(sensor-model x (observe mark :from nowhere))")
    assert reproduce.main([*argv, "--sensor-model", str(bad)]) == 5  # a bad input file
    assert faults.main(["--quick", "--out", str(tmp_path / "f"), "--sensor-model", "nope"]) == 5


def test_the_shipped_reflective_calibration_knows_the_room_has_reflections() -> None:
    """belief/models/calibrated-reflection-0.2.sensors: the command run with
    ``--fault reflection:0.2`` (docs/sensors.md compares it with the others on that fault)."""
    ref = resources.files("belief") / "models" / "calibrated-reflection-0.2.sensors"
    with resources.as_file(ref) as path:
        model = SensorModel.load(path)
    text = ref.read_text()
    assert "--fault reflection:0.2" in text and "perception cloud" in text
    mark, plain = model["mark"].likelihood, SensorModel.calibrated()["mark"].likelihood
    assert isinstance(mark, Detection) and isinstance(plain, Detection)
    assert 0.15 < mark.false_alarm < 0.3 and plain.false_alarm < 0.02
