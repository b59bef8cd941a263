"""Experiments: scenarios x controllers x boid counts x paired seeds (docs/cli.md, bench).

The default reproduces the paper's Tables 2 and 3 (Harsadi et al. 2021) with paired
seeds; means carry a 95% confidence interval from Student's t. One job per module:

- `planning`: the experiment plan, paired seeds, scenario specs and bench.json;
- `executors`: one episode per job, run serially, on a local process pool or on Dask;
- `stats`: the Student's t table and the 95% interval of a mean;
- `results`: results.csv writing and reading, and which rows a resume keeps;
- `outdir`: the output directory's lock, the files a bench writes there, `--force`;
- `report`: the summary groups, summary.json and summary.md beside the paper's tables;
- `bins`: difficulty_bins.json, outcomes per controller by difficulty bin;
- `plotting`: plot.png (matplotlib, imported only when a plot is drawn);
- `progress`: the progress bar on stderr;
- `driver`: `run_bench` and `resume`, from the plan to every output file;
- `throughput`: `bench speed`;
- `startup`, `astar_speed`: the start-up and grid A* parts of `bench speed`, imported
  from their modules (`from pathfollow.experiments.bench.astar_speed import astar_speed`:
  re-exported here, the function would be shadowed by the submodule of the same name);
- `scaling`: `bench scaling` (its plot in `scaling_plot`);
- the other `pathfollow bench` subcommands, each in its module, imported from there
  by its command: `suite_page` (`bench suite`), `results_page` (`bench results`),
  `step_profile` (`bench profile`), `core_speed` (`bench core`), `pf_speed` (`bench
  pf`), `controller_cost` (`bench controllers`), `env_speed` (`bench env-speed`),
  `ablation`, `follow_table` (`bench follow`), `engine_table` (`bench engines`) and
  `soak`.

Every name below is importable from here (`bench.plan`, `from
pathfollow.experiments.bench import Progress`) and loads its module on first use.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from pathfollow._lazy import lazy_exports

_MODULES = {
    "planning": (
        "DEFAULT_BOIDS",
        "DEFAULT_CONTROLLERS",
        "DEFAULT_RUNS",
        "DEFAULT_SCENARIOS",
        "EXPERIMENT_KEYS",
        "MANIFEST",
        "MANIFEST_FORMAT",
        "SUITES",
        "Job",
        "expand",
        "experiment_of",
        "fingerprint",
        "load_experiment",
        "plan",
        "suite_specs",
    ),
    "executors": ("WAKE_S", "default_jobs", "make_executor", "run_job", "run_jobs"),
    "stats": ("ci95",),
    "results": (
        "RESULT_FIELDS",
        "TIMING_FIELDS",
        "CsvAppender",
        "job_key",
        "kept_rows",
        "read_results",
        "row_key",
    ),
    "outdir": ("LOCK", "OUTPUTS", "locked", "make_dir"),
    "report": ("PAPER_TABLES", "summarize", "summary_markdown", "write_summary"),
    "bins": ("difficulty_bins",),
    "plotting": ("plot",),
    "progress": ("Progress",),
    "driver": ("resume", "run_bench"),
    "throughput": ("BARE_STEPS", "SPEED_BOIDS", "speed", "speed_markdown"),
    "scaling": ("point_count", "run_scaling", "scaling_markdown"),
}
_EXPORTS = {name: f"{__name__}.{module}" for module, names in _MODULES.items() for name in names}
__getattr__ = lazy_exports(__name__, _EXPORTS)
__all__ = [
    "BARE_STEPS",
    "DEFAULT_BOIDS",
    "DEFAULT_CONTROLLERS",
    "DEFAULT_RUNS",
    "DEFAULT_SCENARIOS",
    "EXPERIMENT_KEYS",
    "LOCK",
    "MANIFEST",
    "MANIFEST_FORMAT",
    "OUTPUTS",
    "PAPER_TABLES",
    "RESULT_FIELDS",
    "SPEED_BOIDS",
    "SUITES",
    "TIMING_FIELDS",
    "WAKE_S",
    "CsvAppender",
    "Job",
    "Progress",
    "ci95",
    "default_jobs",
    "difficulty_bins",
    "expand",
    "experiment_of",
    "fingerprint",
    "job_key",
    "kept_rows",
    "load_experiment",
    "locked",
    "make_dir",
    "make_executor",
    "plan",
    "plot",
    "point_count",
    "read_results",
    "resume",
    "row_key",
    "run_bench",
    "run_job",
    "run_jobs",
    "run_scaling",
    "scaling_markdown",
    "speed",
    "speed_markdown",
    "suite_specs",
    "summarize",
    "summary_markdown",
    "write_summary",
]

if TYPE_CHECKING:
    from pathfollow.experiments.bench.bins import difficulty_bins
    from pathfollow.experiments.bench.driver import resume, run_bench
    from pathfollow.experiments.bench.executors import (
        WAKE_S,
        default_jobs,
        make_executor,
        run_job,
        run_jobs,
    )
    from pathfollow.experiments.bench.outdir import LOCK, OUTPUTS, locked, make_dir
    from pathfollow.experiments.bench.planning import (
        DEFAULT_BOIDS,
        DEFAULT_CONTROLLERS,
        DEFAULT_RUNS,
        DEFAULT_SCENARIOS,
        EXPERIMENT_KEYS,
        MANIFEST,
        MANIFEST_FORMAT,
        SUITES,
        Job,
        expand,
        experiment_of,
        fingerprint,
        load_experiment,
        plan,
        suite_specs,
    )
    from pathfollow.experiments.bench.plotting import plot
    from pathfollow.experiments.bench.progress import Progress
    from pathfollow.experiments.bench.report import (
        PAPER_TABLES,
        summarize,
        summary_markdown,
        write_summary,
    )
    from pathfollow.experiments.bench.results import (
        RESULT_FIELDS,
        TIMING_FIELDS,
        CsvAppender,
        job_key,
        kept_rows,
        read_results,
        row_key,
    )
    from pathfollow.experiments.bench.scaling import point_count, run_scaling, scaling_markdown
    from pathfollow.experiments.bench.stats import ci95
    from pathfollow.experiments.bench.throughput import (
        BARE_STEPS,
        SPEED_BOIDS,
        speed,
        speed_markdown,
    )
