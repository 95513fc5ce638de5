"""The experiments: the paper's Table 1 in simulation, and what measures the library.

* Table 1 (:mod:`experiments.reproduce`; its rows, trials and summaries in
  :mod:`experiments.table1`), why its rows come out as they do (:mod:`experiments.explain`,
  :mod:`experiments.witness`), and the camera's calibration (:mod:`experiments.calibrate`);
* recovery under injected faults (:mod:`experiments.faults`);
* what they share: the trial runner on processes or a Dask cluster with a results store that
  cannot mix (:mod:`experiments.runner`), time limits (:mod:`experiments.watchdog`), the
  command line (:mod:`experiments.cli`), statistics (:mod:`experiments.stats`), figures
  (:mod:`experiments.figures`, :mod:`experiments.sensors_figures`) and provenance
  (:mod:`experiments.provenance`);
* benchmarks: :mod:`experiments.bench_planner` (with :mod:`experiments.bench`),
  :mod:`experiments.bench_belief`, :mod:`experiments.bench_sensors`,
  :mod:`experiments.bench_localization`, :mod:`experiments.bench_budgets`;
* the notebooks, run by :mod:`experiments.run_notebooks`.

The commands are ``python -m experiments COMMAND`` (``--help`` lists them). Nothing in the
library imports this package.
"""
