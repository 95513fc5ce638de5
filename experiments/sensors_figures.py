"""Pictures of the paper's four setups: a map and the camera's view, before and after a move.

For each setup (a, b, c1, c2, d) writes ``<family>_start.png`` (the first look
from ``r1_1``) and ``<family>_moved.png`` (after moving to a second place and
looking again; for (b) after the bottles were rearranged), each a map beside
the camera view.

Run: ``python -m experiments.sensors_figures [--out DIR] [--seed N] [--families a b]``.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from sensors import SensorNoise, make_scenario
from sensors.plotting import plot_map, plot_view
from sensors.scenarios import FAMILIES

SECOND_PLACE = {"a": "r1_2", "b": "r1_3", "c1": "r1_4", "c2": "r1_3", "d": "r1_3"}


def save_figures(family: str, out: Path, seed: int, noise: SensorNoise | None = None) -> list[Path]:
    """Write the two pictures of one setup; returns their paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s = make_scenario(family, None, np.random.default_rng(seed), noise)
    paths = []
    out.mkdir(parents=True, exist_ok=True)
    for stage in ("start", "moved"):
        if stage == "moved":
            if family == "b":
                s.rearrange(np.random.default_rng(seed + 1))
            s.robot.move_to(SECOND_PLACE[family] if family != "d" else "r1_3")
        s.robot.look()
        assert s.robot.last_view is not None
        fig, axs = plt.subplots(
            1, 2, figsize=(13.0, 6.0), width_ratios=[1.0, 1.15], layout="constrained"
        )
        what = "; ".join(t.description for t in s.targets)
        plot_map(s.world, s.robot, ax=axs[0], title=f"setup ({family}) {stage}: {what}")
        plot_view(s.robot.last_view, ax=axs[1], robot=s.robot)
        path = out / f"{family}_{stage}.png"
        fig.savefig(path, dpi=90)
        plt.close(fig)
        paths.append(path)
    return paths


def main(argv: Sequence[str] | None = None) -> int:
    """Save the pictures of the chosen setups."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("--out", type=Path, default=Path("results/sensors_figures"))
    parser.add_argument("--seed", type=int, default=3)
    parser.add_argument("--families", nargs="*", default=list(FAMILIES), choices=FAMILIES)
    parser.add_argument("--perfect", action="store_true", help="no sensor noise")
    args = parser.parse_args(argv)
    noise = SensorNoise.perfect() if args.perfect else None
    for fam in args.families:
        for p in save_figures(fam, args.out, args.seed, noise):
            print(p)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
