"""The experiment plan: scenarios x boid counts x controllers x paired seeds, and bench.json.

The default reproduces the paper's Tables 2 and 3 (Harsadi et al. 2021): the bundled
moving and complex environments, controllers pf, dpc and astar, 70 and 90 boids, 100
runs each. Seeds S .. S+runs-1 are shared by every controller (paired seeds: the same
seed gives every controller the same world and the same flock), so differences
between controllers are not differences of luck.

bench.json (docs/cli.md, `pathfollow bench`, output files) records the plan's inputs
and a sha256 fingerprint of every scenario file, written before the first episode;
`load_experiment` reads it back for a resumed run and refuses a changed file.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pathfollow.base.errors import InputError
from pathfollow.experiments.worlds import (
    GENERATED,
    MAP_PROBLEM,
    generated_family,
    is_generated,
)
from pathfollow.model.scenario import resolve_scenario_path

DEFAULT_SCENARIOS = ("moving", "complex")
DEFAULT_CONTROLLERS = ("pf", "dpc", "astar")
DEFAULT_BOIDS = (70, 90)
DEFAULT_RUNS = 100


# Named suites: (families, difficulties, instances, controllers). `standard` is every
# route-finding family at every difficulty, 25 worlds each, for every controller we
# have; `companion` the companion family, 10 worlds each.
SUITES: dict[str, tuple[tuple[str, ...], tuple[int, ...], int, tuple[str, ...]]] = {
    "standard": (
        ("clutter", "rooms", "maze", "traps", "sweepers", "gates", "crowds", "chase"),
        (1, 2, 3),
        25,
        ("pf", "pf-paper", "dpc", "astar", "astar-orca", "direct"),
    ),
    "companion": (  # follow mode: companions in corridors and doorways (families.py)
        ("companion",),
        (1, 2, 3),
        10,
        ("pf", "astar", "astar-orca", "dpc", "direct"),
    ),
}

MANIFEST = "bench.json"  # the experiment of an output directory
MANIFEST_FORMAT = 1
EXPERIMENT_KEYS = ("scenarios", "controllers", "boids", "runs", "seed", "latency")


@dataclass(frozen=True)
class Job:
    scenario_file: str
    controller: str
    boids: int
    seed: int
    latency: str
    mode: str = ""  # "reach" or "follow" for every scenario; "": each scenario's own


def suite_specs(name: str) -> list[str]:
    """The `gen:FAMILY:D` specs of a named suite."""
    if name not in SUITES:
        raise InputError.message(f"unknown suite {name!r} (valid: {', '.join(SUITES)})")
    families, difficulties, _, _ = SUITES[name]
    return [f"{GENERATED}{f}:{d}" for f in families for d in difficulties]


def expand(spec: str) -> list[str]:
    """Scenario specs for one --scenarios entry: a scenario file or bundled name as it
    is, `gen:FAMILY:D` (a generated family; the episode seed picks the world) as it is,
    and a MovingAI .scen file as one `MAP#SCEN#INDEX` spec per problem (the map is
    found beside the .scen file by its base name)."""
    if is_generated(spec):
        generated_family(spec)  # names a family and a difficulty it has
        return [spec]
    if not spec.endswith(".scen"):
        return [str(resolve_scenario_path(spec))]
    from pathfollow.io.movingai import load_scen

    scen = Path(spec)
    problems = load_scen(scen)
    return [
        f"{scen.parent / Path(p.map_name).name}{MAP_PROBLEM}{scen}{MAP_PROBLEM}{i}"
        for i, p in enumerate(problems)
    ]


def plan(
    scenarios: Sequence[str],
    controllers: Sequence[str],
    boids: Sequence[int],
    runs: int,
    seed: int,
    latency: str,
    mode: str = "",
) -> list[Job]:
    """Every episode of the experiment, in a fixed order. A scenario file (however it
    is named), controller or boid count given twice is refused: its episodes would be
    counted twice, as if they were independent."""
    files = [f for s in scenarios for f in expand(s)]
    _refuse_repeats("--scenarios", files, same_file)
    _refuse_repeats("--controllers", controllers, str)
    _refuse_repeats("--boids", boids, int)
    return [
        Job(f, c, b, s, latency, mode)
        for f in files
        for b in boids
        for c in controllers
        for s in range(seed, seed + runs)
    ]


def same_file(spec: str) -> tuple[str, ...]:
    """What a scenario spec runs, for telling repeats apart: the real path of its file
    (of the map and the .scen file, and the index, for a map problem)."""
    if spec.startswith(GENERATED):
        return (spec,)
    parts = spec.split(MAP_PROBLEM)
    return (*(os.path.realpath(part) for part in parts[:2]), *parts[2:])


def _refuse_repeats(flag: str, items: Sequence[Any], identity: Callable[[Any], Any]) -> None:
    seen: dict[Any, Any] = {}
    for item in items:
        key = identity(item)
        if key not in seen:
            seen[key] = item
            continue
        first = seen[key]
        same = f"{first} is given twice" if first == item else f"{first} and {item} are one file"
        raise InputError.message(
            f"bench {flag}: {same}; give each once (a repeat would count the same episodes again)"
        )


def fingerprint(spec: str) -> str:
    """sha256 of the files behind a scenario spec (the map and .scen file of a problem)."""
    digest = hashlib.sha256()
    if spec.startswith(GENERATED):  # the worlds are the generator's: fingerprint its code
        from pathfollow.experiments import families

        return hashlib.sha256(Path(families.__file__).read_bytes()).hexdigest()
    parts = spec.split(MAP_PROBLEM)[:2] if MAP_PROBLEM in spec else [spec]
    for part in parts:
        digest.update(Path(part).read_bytes())
    return digest.hexdigest()


def experiment_of(
    scenarios: Sequence[str],
    controllers: Sequence[str],
    boids: Sequence[int],
    runs: int,
    seed: int,
    latency: str,
    mode: str = "",
) -> dict[str, Any]:
    """What bench.json records: the plan's inputs and a fingerprint of every file."""
    files = [f for s in scenarios for f in expand(s)]
    return {
        "format": MANIFEST_FORMAT,
        "scenarios": list(scenarios),
        "controllers": list(controllers),
        "boids": list(boids),
        "runs": runs,
        "seed": seed,
        "latency": latency,
        "mode": mode,
        "fingerprints": {f: fingerprint(f) for f in dict.fromkeys(files)},
    }


def load_experiment(out: Path) -> tuple[dict[str, Any], list[Job]]:
    """bench.json of `out` and the jobs it plans; refuses a changed scenario file."""
    path = out / MANIFEST
    file = str(path)
    try:
        experiment = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError.single(
            file, None, f"not found (is {out} a bench output directory?)"
        ) from None
    except (OSError, json.JSONDecodeError) as exc:
        raise InputError.single(file, None, f"unreadable: {exc}") from None
    if not isinstance(experiment, dict) or experiment.get("format") != MANIFEST_FORMAT:
        raise InputError.single(file, "format", f"expected {MANIFEST_FORMAT}")
    missing = [k for k in (*EXPERIMENT_KEYS, "fingerprints") if k not in experiment]
    if missing:
        raise InputError.single(file, missing[0], "missing")
    for spec, digest in experiment["fingerprints"].items():
        try:
            same = fingerprint(spec) == digest
        except OSError:
            raise InputError.single(file, "fingerprints", f"{spec} is gone") from None
        if not same:
            raise InputError.single(file, "fingerprints", f"{spec} changed since the bench started")
    scenarios, controllers, boids, runs, seed, latency = (experiment[k] for k in EXPERIMENT_KEYS)
    mode = str(experiment.get("mode", ""))  # absent from bench.json before format v1.4
    jobs = plan(scenarios, controllers, boids, runs, seed, latency, mode)
    return experiment, jobs
