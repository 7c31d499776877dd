"""Falsification: search a box of `--set` paths for the sample that breaks a requirement (its signed margin below
zero, experiments.requirements), in the manner of S-TaLiRo and Breach and ARCH-COMP's falsification track, on the
testbed's own plants and schemes.

A search (`search`) asks its optimiser for a batch of points of the unit cube [0, 1]^d, maps them onto the box
(`Axis`), runs one simulation per point through the batch engine (studies.batch: in this process, on a local
process pool kept for the whole search, or on a Dask cluster) and tells the optimiser the margins. Methods: CMA-ES
(the `cma` package, bounded, one batch per population), TPE (optuna's sampler, ask/tell in batches of the same
size) and uniform random search, all on the same budget and batch size. A search stops at its first counterexample
(a failed requirement, or a run that diverged) or at the end of its budget. `--seeds K` repeats every method with K
search seeds; the summary gives ARCH-COMP's measures, the falsification rate and the median number of simulations
to the first falsification over the falsified searches.

Resumable: each evaluated sample is one line of its search's journal (DIR/searches/METHOD-sK/journal.jsonl,
appended as it finishes; a torn last line is ignored). Rerunning replays the search: the optimiser's asks are
deterministic given its seed and the margins told, so every recorded sample is told again from the journal and
only the missing ones are simulated. A sample writes nothing else: only the counterexample (or, when none is found,
the best sample) becomes an ordinary run directory, with its figures, at the end.

The directory's files are listed in `mjtestbed falsify --help` (mjtestbed/cli/falsify.py).
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
import math
import os
import re
import shlex
import socket
import statistics
import sys
import time
import traceback
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mjtestbed.errors import ConfigError
from mjtestbed.experiments import registry
from mjtestbed.experiments.scenario import Scenario, apply_overrides
from mjtestbed.studies.batch import _check_definition, _lock, connect, execute_tasks, local_pool, run_command

FORMAT_VERSION = 1
METHODS = ("cma", "tpe", "random")
JOURNAL = "journal.jsonl"
DEFINITION = "falsify-definition.json"
PENALTY = 1e12          # what an optimiser is told for a sample without a finite margin (an error, +-inf)
_IDENTITY = ("format", "scenario", "plant", "scheme", "duration", "seed", "overrides", "requirement", "space",
             "budget", "batch")
_TIMES = ("setup_s", "loop_s", "judge_s", "execute_s", "simulated_s")   # summed per search into timing.json
_SPACE = re.compile(r"^\s*([A-Za-z_][\w.\[\]]*)\s*=\s*([^:=]+):([^:=]+)$")


# ------------------------------------------------------------------------------------------------------ the space

@dataclass(frozen=True)
class Axis:
    """One searched `--set` path and its range [lo, hi] (the path's units)."""

    path: str
    lo: float
    hi: float

    def value(self, u: float) -> float:
        """The value at u in [0, 1]."""
        return float(self.lo + float(np.clip(u, 0.0, 1.0)) * (self.hi - self.lo))


def parse_space(text: str) -> Axis:
    """'PATH=LO:HI' -> Axis; ConfigError unless LO < HI are finite numbers."""
    m = _SPACE.match(text) if isinstance(text, str) else None
    if not m:
        raise ConfigError(f"--space {text!r}: expected PATH=LO:HI, e.g. setup.disturbance_amplitude[0]=0:0.2")
    try:
        lo, hi = float(m.group(2)), float(m.group(3))
    except ValueError:
        raise ConfigError(f"--space {text!r}: LO and HI must be numbers") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise ConfigError(f"--space {text!r}: needs finite LO < HI, got LO={lo:g}, HI={hi:g}")
    return Axis(m.group(1), lo, hi)


def within(axes: list[Axis], assumptions) -> list[Axis]:
    """Each axis cut to the bound the paper's proof assumes on its path (experiments.vehicle.Assumed);
    ConfigError for an axis the proof assumes nothing about, or one that lies wholly outside its bound."""
    bounds = {a.path: a for a in assumptions}
    out = []
    for ax in axes:
        b = bounds.get(ax.path)
        if b is None:
            raise ConfigError(f"--within-assumptions: the paper's proof assumes no bound on {ax.path}; its bounds "
                              f"are on {', '.join(bounds) or 'nothing'}")
        lo, hi = max(ax.lo, b.lo), min(ax.hi, b.hi)
        if not lo < hi:
            raise ConfigError(f"--within-assumptions: --space {ax.path}={ax.lo:g}:{ax.hi:g} lies outside the "
                              f"assumed {b.lo:g}..{b.hi:g} ({b.equation})")
        out.append(Axis(ax.path, lo, hi))
    return out


def _get(scenario: Scenario, path: str):
    """The value at a `--set` path of a scenario ('setup.initial_position[0]'); ConfigError naming the path."""
    obj = scenario
    for part in re.findall(r"[A-Za-z_]\w*|\[\d+\]", path):
        try:
            obj = obj[int(part[1:-1])] if part.startswith("[") else getattr(obj, part)
        except (AttributeError, IndexError, TypeError, KeyError):
            raise ConfigError(f"--space {path}: no such field in scenario {scenario.name}") from None
    return obj


def get_field(scenario: Scenario, path: str) -> float | None:
    """The number at a `--set` path of a scenario ('setup.initial_position[0]'); None where there is none."""
    try:
        obj = _get(scenario, path)
    except ConfigError:
        return None
    if isinstance(obj, (tuple, list)) and obj and len(set(obj)) == 1:    # a vector set by one number
        obj = obj[0]
    return float(obj) if isinstance(obj, (int, float)) and not isinstance(obj, bool) else None


def assumption_ratios(scenario: Scenario, assumptions) -> list[dict]:
    """Where a sample lies against each assumed bound: {path, value, lo, hi, equation, inside, ratio}, ratio the
    value over the bound it passes (hi above, lo below; None inside or for a zero bound)."""
    out = []
    for a in assumptions:
        v = get_field(scenario, a.path)
        inside = v is not None and a.lo <= v <= a.hi
        bound = a.hi if v is not None and v > a.hi else a.lo
        ratio = None if inside or v is None or bound == 0 else v / bound
        out.append({"path": a.path, "value": v, "lo": a.lo, "hi": a.hi, "equation": a.equation, "inside": inside,
                    "ratio": ratio})
    return out


# ------------------------------------------------------------------------------------------------------- the task

@dataclass(frozen=True)
class SearchTask:
    """One sample of a search as plain picklable data (studies.batch.Task): a registered scenario with the base and
    the sampled --set overrides, judged by one requirement. Its outcome is a line of the search's journal."""

    index: int
    seed: int
    scenario: str
    plant: str
    scheme: str
    duration: float
    overrides: tuple[str, ...]
    values: dict
    requirement: str               # a name of the run's requirements (the vehicle's and `extra`)
    extra: tuple[str, ...] = ()    # more requirements as 'NAME[UNIT]=FORMULA' text

    @property
    def path(self) -> str:
        return f"{self.index:05d}"

    def build_scenario(self) -> Scenario:
        from mjtestbed.experiments.registry import scenario_from_options

        return scenario_from_options(self.scenario, plant=self.plant, scheme=self.scheme, duration=self.duration,
                                     seed=self.seed, overrides=self.overrides)

    def execute(self) -> dict:
        """Simulate and judge the one requirement; never raises for the sample's own failure."""
        from mjtestbed.experiments.requirements import evaluate
        from mjtestbed.experiments.results import signal_meta
        from mjtestbed.experiments.runner import simulate

        out = {"index": self.index, "status": "error", "reason": "", "error": "", "margin": None,
               "first_violation_s": None, "passed": None, "simulated_s": 0.0, "setup_s": 0.0, "loop_s": 0.0,
               "judge_s": 0.0, "execute_s": 0.0, "worker": f"{socket.gethostname()}:{os.getpid()}"}
        t0 = time.perf_counter()
        try:
            scn = self.build_scenario()
            req = pick(registry.requirements(scn, parse_extra(self.extra)), self.requirement)
            case = registry.build_case(scn)
            out["setup_s"] = time.perf_counter() - t0           # what any run of the sample pays before its loop
            result = simulate(scn, case=case)
            t1 = time.perf_counter()
            outcome = evaluate(req, result.timeseries, signal_meta(result))
            out["judge_s"] = time.perf_counter() - t1
            out.update(status=result.status, reason=result.reason, margin=outcome.margin,
                       first_violation_s=outcome.first_violation_s, passed=outcome.passed,
                       simulated_s=result.simulated_s, loop_s=result.wall_time_s)
        except Exception as e:  # noqa: BLE001 - a failing sample is a result, recorded with its traceback
            out["error"] = f"{type(e).__name__}: {e}"
            out["traceback"] = traceback.format_exc()
        out["execute_s"] = time.perf_counter() - t0
        return out

    def failed(self, exc: BaseException) -> dict:
        return {"index": self.index, "status": "error", "reason": "", "error": f"{type(exc).__name__}: {exc}",
                "margin": None, "first_violation_s": None, "passed": None, "simulated_s": 0.0, "loop_s": 0.0,
                "execute_s": 0.0, "worker": "?"}

    def write(self, store: Path, outcome: dict) -> None:
        """Append the sample's journal line (index, values, outcome) to store/journal.jsonl."""
        line = json.dumps({**outcome, "values": self.values}) + "\n"
        with open(Path(store) / JOURNAL, "a") as f:
            f.write(line)


def parse_extra(texts) -> tuple:
    from mjtestbed.experiments.requirements import parse_require

    return tuple(parse_require(t) for t in texts)


def pick(requirements, name: str):
    """The requirement of that name; ConfigError naming the known ones."""
    for r in requirements:
        if r.name == name:
            return r
    raise ConfigError(f"--require {name}: no such requirement; known: {', '.join(r.name for r in requirements)} "
                      "(or give NAME[UNIT]=FORMULA)")


def read_journal(store: Path) -> dict[int, dict]:
    """{index: journal line} of a search's journal (a torn last line is ignored: its sample runs again)."""
    path = Path(store) / JOURNAL
    out = {}
    if path.is_file():
        for line in path.read_text().splitlines():
            try:
                rec = json.loads(line)
            except json.JSONDecodeError:
                continue
            out[int(rec["index"])] = rec
    return out


def _drop_torn_line(path: Path) -> None:
    """Cut a journal's torn last line (a write interrupted mid-line), so that new lines start on a line of their
    own."""
    from mjtestbed.experiments.results import write_text

    if path.is_file():
        text = path.read_text()
        if text and not text.endswith("\n"):
            write_text(path, text[:text.rfind("\n") + 1])


def falsified(rec: dict) -> bool:
    """Whether a journal line is a counterexample: the requirement failed, or the run diverged."""
    return rec["status"] == "diverged" or rec.get("passed") is False


def _told(rec: dict) -> float:
    """What the optimiser is told: the margin, clipped to +-PENALTY; an error is +PENALTY, a divergence
    -PENALTY."""
    if rec["status"] == "diverged":
        return -PENALTY
    m = rec.get("margin")
    if m is None or math.isnan(m):
        return PENALTY
    return float(np.clip(m, -PENALTY, PENALTY))


# -------------------------------------------------------------------------------------------------- the optimisers

def batch_size(dim: int) -> int:
    """Simulations per ask: CMA-ES's default population 4 + floor(3 ln d), for every method."""
    return 4 + int(3 * math.log(max(dim, 1)))


class _Random:
    """Uniform random search."""

    def __init__(self, dim: int, seed: int, batch: int):
        self.rng, self.dim, self.batch = np.random.default_rng([seed, 7]), dim, batch

    def ask(self) -> np.ndarray:
        return self.rng.random((self.batch, self.dim))

    def tell(self, points: np.ndarray, values: list[float]) -> None:
        pass


class _Cma:
    """CMA-ES on [0, 1]^d (cma's bound handling), population `batch`, step size 0.3, restarted from a seeded random
    mean when it stops."""

    def __init__(self, dim: int, seed: int, batch: int):
        self.dim, self.seed, self.batch, self.restarts = dim, seed, batch, 0
        self.rng = np.random.default_rng([seed, 11])
        self._start(np.full(dim, 0.5))

    def _start(self, x0: np.ndarray) -> None:
        import cma

        opts = {"bounds": [0.0, 1.0], "popsize": self.batch, "seed": 1 + 1000 * self.seed + self.restarts,
                "verbose": -9, "verb_log": 0, "verb_disp": 0}
        if self.dim == 1:
            x0 = np.array([x0[0], 0.5])          # cma needs two dimensions; the second is ignored
        with contextlib.redirect_stdout(None):
            self.es = cma.CMAEvolutionStrategy(list(x0), 0.3, opts)

    def ask(self) -> np.ndarray:
        self._asked = self.es.ask()
        return np.clip(np.asarray(self._asked, dtype=float)[:, :self.dim], 0.0, 1.0)

    def tell(self, points: np.ndarray, values: list[float]) -> None:
        self.es.tell(self._asked, list(values))
        if self.es.stop():
            self.restarts += 1
            self._start(self.rng.random(self.dim))


class _Tpe:
    """optuna's TPE sampler (seeded), `batch` trials per ask."""

    def __init__(self, dim: int, seed: int, batch: int):
        import optuna

        optuna.logging.set_verbosity(optuna.logging.WARNING)
        self.names = [f"u{i}" for i in range(dim)]
        self.dists = {n: optuna.distributions.FloatDistribution(0.0, 1.0) for n in self.names}
        self.study = optuna.create_study(direction="minimize", sampler=optuna.samplers.TPESampler(seed=seed))
        self.batch, self.trials = batch, []

    def ask(self) -> np.ndarray:
        self.trials = [self.study.ask(self.dists) for _ in range(self.batch)]
        return np.array([[t.params[n] for n in self.names] for t in self.trials])

    def tell(self, points: np.ndarray, values: list[float]) -> None:
        for t, v in zip(self.trials, values):
            self.study.tell(t, v)


def optimiser(method: str, dim: int, seed: int, batch: int):
    makers = {"cma": _Cma, "tpe": _Tpe, "random": _Random}
    if method not in makers:
        raise ConfigError(f"--method {method!r}: allowed: {', '.join(METHODS)}")
    return makers[method](dim, seed, batch)


# -------------------------------------------------------------------------------------------------------- planning

@dataclass
class Problem:
    """What every search of a study shares: the base scenario (overrides applied), its base overrides, the
    requirement (name and object), the searched axes and the paper's assumed bounds (for the ratios)."""

    base: Scenario
    overrides: tuple[str, ...]
    requirement: object            # experiments.requirements.Requirement
    extra: tuple[str, ...]
    axes: list[Axis]
    assumptions: tuple
    within_assumptions: bool

    def sample_overrides(self, values: dict) -> tuple[str, ...]:
        """The base overrides, then one --set per sampled path; elements ('PATH[i]') are written as the whole
        vector, the others kept at the base scenario's values."""
        vectors: dict[str, list] = {}
        plain = []
        for path, v in values.items():
            m = re.fullmatch(r"(.+)\[(\d+)\]", path)
            if m is None:
                plain.append(f"{path}={v!r}")
                continue
            name, i = m.group(1), int(m.group(2))
            if name not in vectors:
                current = _get(self.base, name)
                if not isinstance(current, (tuple, list)):
                    raise ConfigError(f"--space {path}: {name} is not a vector; drop the [{i}]")
                vectors[name] = list(current)
            if not 0 <= i < len(vectors[name]):
                raise ConfigError(f"--space {path}: {name} has {len(vectors[name])} elements")
            vectors[name][i] = v
        return self.overrides + tuple(plain) + tuple(f"{n}={','.join(repr(x) for x in vec)}"
                                                     for n, vec in vectors.items())

    def task(self, index: int, point: np.ndarray) -> SearchTask:
        values = {ax.path: ax.value(u) for ax, u in zip(self.axes, point)}
        b = self.base
        return SearchTask(index, b.seed, b.name, b.plant, b.scheme, b.duration, self.sample_overrides(values),
                          values, self.requirement.name, self.extra)

    def command(self, values: dict, out: str) -> str:
        """The `mjtestbed run` command that reruns the sample with these values into out."""
        b = self.base
        argv = shlex.split(run_command(b.name, b.plant, b.scheme, b.duration, b.seed,
                                       self.sample_overrides(values), out))
        for text in self.extra:
            argv[-2:-2] = ["--require", text]
        return shlex.join(argv)

    def scenario(self, values: dict) -> Scenario:
        return apply_overrides(self.base, list(self.sample_overrides(values)))


def plan(base: Scenario, *, require: str | None, space: list[str], overrides: list[str],
         within_assumptions: bool = False) -> Problem:
    """The problem of falsifying `require` (a requirement name, 'NAME[UNIT]=FORMULA', or None: the vehicle claim's)
    on `base` over `space` ('PATH=LO:HI' each; none: the space the vehicle's paper assumes). ConfigError for an
    unknown requirement or path, LO >= HI, or a path given twice; every corner of the box is checked up front."""
    claim = registry.vehicle(base.vehicle).claim
    extra: tuple[str, ...] = ()
    if require is None:
        if claim is None:
            raise ConfigError(f"--require: vehicle {base.vehicle} declares no main claim; name a requirement")
        require = claim.requirement
    elif "=" in require:
        extra = (require,)
    reqs = registry.requirements(base, parse_extra(extra))
    req = pick(reqs, parse_extra(extra)[0].name if extra else require)
    assumptions = claim.assumptions if claim is not None else ()
    if not space:
        if not assumptions:
            raise ConfigError(f"--space: vehicle {base.vehicle} declares no assumed space; give PATH=LO:HI")
        space = claim.space()
    axes = [parse_space(s) for s in space]
    paths = [a.path for a in axes]
    if len(set(paths)) != len(paths):
        raise ConfigError(f"--space: each path once, got {paths}")
    if within_assumptions:
        axes = within(axes, assumptions)
    problem = Problem(base, tuple(overrides), req, extra, axes, assumptions, within_assumptions)
    for corner in (0.0, 1.0):                     # bad paths and values fail before anything runs
        problem.scenario({a.path: a.value(corner) for a in axes})
    return problem


def definition(problem: Problem, *, budget: int, methods: list[str], seeds: int, seed: int) -> dict:
    b, r = problem.base, problem.requirement
    return {"format": FORMAT_VERSION, "scenario": b.name, "vehicle": b.vehicle, "plant": b.plant, "scheme": b.scheme,
            "duration": b.duration, "seed": b.seed, "overrides": list(problem.overrides),
            "requirement": {"name": r.name, "formula": r.formula, "unit": r.unit, "source": r.source},
            "space": [{"path": a.path, "lo": a.lo, "hi": a.hi} for a in problem.axes],
            "within_assumptions": problem.within_assumptions,
            "assumptions": [dataclasses.asdict(a) for a in problem.assumptions],
            "budget": budget, "batch": batch_size(len(problem.axes)), "methods": methods, "seeds": seeds,
            "search_seed": seed}


# ------------------------------------------------------------------------------------------------------ searching

@contextlib.contextmanager
def _runner(workers: int, scheduler: str | None, connect_timeout_s: float, first: SearchTask):
    """run(tasks, store): execute_tasks on a Dask client, in this process (one worker) or on one local pool kept
    for every batch of every search (started when a first sample is to be simulated)."""
    if scheduler:
        client = connect(scheduler, connect_timeout_s)
        try:
            yield lambda tasks, store: execute_tasks(tasks, store, client=client, progress=False)
        finally:
            client.close()
    elif workers == 1:
        yield lambda tasks, store: execute_tasks(tasks, store, in_process=True, progress=False)
    else:
        with contextlib.ExitStack() as stack:
            pools = []

            def run(tasks, store):
                if not pools:                        # started at the first sample to simulate (none on a replay)
                    pools.append(stack.enter_context(local_pool(workers, first)))
                return execute_tasks(tasks, store, pool=pools[0], progress=False)

            yield run


def search(problem: Problem, method: str, search_seed: int, budget: int, store: Path, run, *, bar=None) -> dict:
    """One search into store: replay the journal, simulate what it lacks, until the first counterexample or the end
    of the budget. Returns its record: method, search_seed, simulations, falsified, simulations_to_falsify,
    best (index, margin, values, status) and margins (per sample, in ask order)."""
    store.mkdir(parents=True, exist_ok=True)
    _drop_torn_line(store / JOURNAL)
    batch = batch_size(len(problem.axes))
    opt = optimiser(method, len(problem.axes), search_seed, batch)
    journal = read_journal(store)
    done: list[dict] = []
    while len(done) < budget and not any(falsified(r) for r in done):
        points = opt.ask()
        tasks = [problem.task(len(done) + k, p) for k, p in enumerate(points[:budget - len(done)])]
        for t in tasks:
            rec = journal.get(t.index)
            if rec is not None and rec["values"] != t.values:
                raise ConfigError(f"--out: {store / JOURNAL} records other samples (sample {t.index}: "
                                  f"{rec['values']} against {t.values}); rerun with the same options, or choose "
                                  "another --out")
        todo = [t for t in tasks if t.index not in journal]
        if todo:
            run(todo, store)
            journal = read_journal(store)
        recs = [journal[t.index] for t in tasks]
        if len(tasks) == batch:
            opt.tell(points, [_told(r) for r in recs])
        done += recs
        if bar is not None:
            bar.update(len(recs))
            best = min((r["margin"] for r in done if r.get("margin") is not None), default=None)
            bar.set_postfix_str(f"best margin {best:.4g} {problem.requirement.unit}" if best is not None else "")
    first = next((r for r in done if falsified(r)), None)
    scored = [r for r in done if r.get("margin") is not None and not math.isnan(r["margin"])]
    best = first or (min(scored, key=lambda r: (r["margin"], r["index"])) if scored else None)
    return {"method": method, "search_seed": search_seed, "simulations": len(done), "falsified": first is not None,
            "simulations_to_falsify": first["index"] + 1 if first else None,
            "errors": sum(r["status"] == "error" for r in done),
            "best": None if best is None else {k: best.get(k) for k in
                                               ("index", "margin", "values", "status", "reason", "first_violation_s",
                                                "error")},
            "margins": [r.get("margin") for r in done], "diverged": [r["status"] == "diverged" for r in done],
            "timing": {k: sum(r.get(k) or 0.0 for r in done) for k in _TIMES}}


def summary(searches: list[dict], methods: list[str]) -> dict:
    """Per method: searches, falsified, falsification rate and the median simulations to the first falsification
    over the falsified searches (ARCH-COMP's measures; None when none falsified)."""
    out = {}
    for m in methods:
        runs = [s for s in searches if s["method"] == m]
        hits = [s["simulations_to_falsify"] for s in runs if s["falsified"]]
        out[m] = {"searches": len(runs), "falsified": len(hits), "rate": len(hits) / len(runs) if runs else None,
                  "median_simulations_to_falsify": statistics.median(hits) if hits else None}
    return out


def run_study(problem: Problem, out: Path, *, budget: int, methods: list[str] | None = None, seeds: int = 1,
              seed: int = 0, workers: int | None = None, scheduler: str | None = None,
              connect_timeout_s: float = 5.0, progress: bool = True, reports: bool = True, log=print) -> dict:
    """Every (method, search seed) search into out/searches (resumable), then falsify.json, timing.json and, with
    reports, the counterexample's (else the best sample's) run directory, figures, falsify.md and falsify.html.
    Returns falsify.json's content."""
    from mjtestbed.experiments.results import write_json

    methods = list(methods or ["cma"])
    for m in methods:
        if m not in METHODS:
            raise ConfigError(f"--method {m!r}: allowed: {', '.join(METHODS)}")
    if len(set(methods)) != len(methods):
        raise ConfigError(f"--method: each method once, got {methods}")
    if not isinstance(budget, int) or budget < 1:
        raise ConfigError(f"--budget: must be a positive integer, got {budget!r}")
    if not isinstance(seeds, int) or seeds < 1:
        raise ConfigError(f"--seeds: must be a positive integer, got {seeds!r}")
    if workers is not None and (not isinstance(workers, int) or workers < 1):
        raise ConfigError(f"--workers: must be a positive integer, got {workers!r}")
    from mjtestbed.studies.batch import default_workers

    workers = workers or default_workers()
    d = definition(problem, budget=budget, methods=methods, seeds=seeds, seed=seed)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    searches, wall0 = [], time.perf_counter()
    with _lock(out):
        _check_definition(out, d, DEFINITION, _IDENTITY)
        where = f"Dask scheduler {scheduler}" if scheduler else "this process" if workers == 1 else \
            f"{workers} local worker(s)"
        log(f"falsify {problem.requirement.name} on {problem.base.name} ({problem.base.plant}, "
            f"{problem.base.scheme}): {len(problem.axes)}-D space, budget {budget}, "
            f"{', '.join(methods)} x {seeds} search seed(s), batches of {d['batch']}, on {where}")
        try:
            with _runner(workers, scheduler, connect_timeout_s, problem.task(0, np.full(len(problem.axes), 0.5))) \
                    as run:
                for m in methods:
                    for k in range(seeds):
                        bar = _bar(f"{m} seed {seed + k}", budget) if progress else None
                        try:
                            searches.append(search(problem, m, seed + k, budget,
                                                   out / "searches" / f"{m}-s{seed + k}", run, bar=bar))
                        finally:
                            if bar is not None:
                                bar.close()
        except KeyboardInterrupt:
            from mjtestbed.errors import Interrupted

            raise Interrupted("falsify interrupted; the evaluated samples are kept in the journals, rerun to "
                              "resume") from None
        wall = time.perf_counter() - wall0
        timing = {"wall_time_s": wall, "workers": 1 if scheduler else workers, "scheduler": scheduler,
                  "simulations": sum(s["simulations"] for s in searches),
                  **{k: sum(s["timing"][k] for s in searches) for k in _TIMES},
                  "finished_at": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
        doc = result_doc(problem, d, searches)
        if reports:
            doc = write_reports(problem, doc, out)
        write_json(out / "falsify.json", doc)
        write_json(out / "timing.json", timing)
    return doc


def _bar(desc: str, total: int):
    from mjtestbed.experiments.runner import progress_bar

    return progress_bar(total=total, desc=desc, unit="sim", file=sys.stderr, dynamic_ncols=True, mininterval=0.5)


def result_doc(problem: Problem, d: dict, searches: list[dict]) -> dict:
    """falsify.json's content (deterministic: no times, no workers): the definition, the overall outcome (the
    first falsified search's counterexample, else the best margin of all), every search and the summary."""
    searches = [{k: v for k, v in s.items() if k != "timing"} for s in searches]
    hit = next((s for s in searches if s["falsified"]), None)
    scored = [s for s in searches if s["best"] is not None and s["best"]["margin"] is not None]
    top = hit or (min(scored, key=lambda s: s["best"]["margin"]) if scored else None)
    best = top["best"] if top else None
    for s in searches:
        s["rerun"] = problem.command(s["best"]["values"], f"rerun/{s['method']}-s{s['search_seed']}") \
            if s["best"] else None
    return {
        **d,
        "method": top["method"] if top else d["methods"][0],
        "simulations": sum(s["simulations"] for s in searches),
        "falsified": hit is not None,
        "best_margin": {"value": best["margin"] if best else None, "unit": problem.requirement.unit,
                        "status": best["status"] if best else None, "reason": best["reason"] if best else None},
        "parameters": best["values"] if best else None,
        "found_by": None if top is None else {"method": top["method"], "search_seed": top["search_seed"],
                                              "sample": best["index"]},
        "counterexample": "counterexample" if hit else None,
        "rerun": problem.command(best["values"], "rerun") if best else None,
        "assumption_ratios": assumption_ratios(problem.scenario(best["values"]), problem.assumptions) if best
        else [],
        "searches": searches,
        "summary": summary(searches, d["methods"]),
    }


# -------------------------------------------------------------------------------------------------------- outputs

def write_reports(problem: Problem, doc: dict, out: Path) -> dict:
    """The counterexample's (else the best sample's) run directory with its figures and command.txt (the command
    that reruns it), requirement.png (its signals against the requirement's bound), convergence.png, falsify.md and
    falsify.html; returns doc with the run directory's name and the figures."""
    from mjtestbed.experiments.results import load_timeseries, write_text
    from mjtestbed.studies.execute import run_to_directory

    figures = [convergence_plot(doc, out / "convergence.png").name]
    run_dir = None
    if doc["parameters"] is not None:
        run_dir = "counterexample" if doc["falsified"] else "best"
        scn = problem.scenario(doc["parameters"])
        run_to_directory(scn, out / run_dir, requirements=parse_extra(problem.extra))
        write_text(out / run_dir / "command.txt", doc["rerun"] + "\n")
        ts, meta = load_timeseries(out / run_dir / "timeseries.npz")
        figures.append(requirement_plot(problem.requirement, ts, meta, doc, out / "requirement.png").name)
    doc = {**doc, "run_dir": run_dir, "figures": figures}
    write_text(out / "falsify.md", markdown(doc))
    write_text(out / "falsify.html", html_report(doc, out))
    return doc


def convergence_plot(doc: dict, path: Path) -> Path:
    """The best margin so far against the number of simulations, one line per method and search seed (a diverged
    sample counts as margin 0 unless its own is lower; samples without a finite margin are left out); a cross at
    each search's first counterexample."""
    from mjtestbed.render.plots import labelled, plt, save_figure, wrapped

    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    for s in doc["searches"]:
        m = np.array([np.nan if v is None else v for v in s["margins"]], dtype=float)
        m = np.where(np.array(s["diverged"], dtype=bool), np.fmin(np.where(np.isfinite(m), m, 0.0), 0.0), m)
        m = np.where(np.isfinite(m), m, np.nan)
        best = np.fmin.accumulate(m) if m.size else m
        n = np.arange(1, m.size + 1)
        finite = np.isfinite(best)
        (line,) = ax.step(n[finite], best[finite], where="post", marker=".", markersize=3,
                          label=f"{s['method']}, seed {s['search_seed']}")
        k = (s["simulations_to_falsify"] or 0) - 1
        if s["falsified"] and np.isfinite(best[k]):
            ax.plot([k + 1], [best[k]], "x", color=line.get_color(), markersize=9)
    ax.axhline(0.0, color="k", linewidth=0.8)
    ax.set_xlabel("simulations [-]")
    ax.set_ylabel(labelled("best margin so far", doc["best_margin"]["unit"]))
    ax.set_title(wrapped(f"{_subject(doc)}: falsifying {doc['requirement']['name']} (x: first counterexample)"),
                 fontsize=9)
    if doc["searches"]:
        ax.legend(loc="best", fontsize=7)
    return save_figure(fig, path)


def _subject(doc: dict) -> str:
    """'SCENARIO / SCHEME on PLANT': what a search's figures are about."""
    return f"{doc['scenario']} / {doc['scheme']} on {doc['plant']}"


def requirement_plot(requirement, ts: dict, meta: dict, doc: dict, path: Path) -> Path:
    """Each bound of the requirement on the run: its left side against its right side over time, the judged window
    shaded, the first violation marked."""
    from mjtestbed.experiments.requirements import bound_traces
    from mjtestbed.render.plots import labelled, plt, save_figure

    traces = bound_traces(requirement, ts, meta)
    fig, axes = plt.subplots(max(len(traces), 1), 1, figsize=(6.4, 1.9 * max(len(traces), 1) + 0.9), sharex=True,
                             squeeze=False)
    for ax, tr in zip(axes[:, 0], traces):
        ax.plot(tr["t"], tr["value"], label="value", linewidth=1.0)
        ax.plot(tr["t"], tr["bound"], "--", color="r", label=f"bound ({tr['op']})", linewidth=1.0)
        t0, t1 = float(tr["t"][0]), float(tr["t"][-1])
        if tr["window"] is not None and tr["window"][0] < t1:
            ax.axvspan(max(tr["window"][0], t0), min(tr["window"][1], t1), color="0.9", zorder=0,
                       label="judged window")
        ax.set_ylabel(labelled("side", requirement.unit))
        ax.set_title(tr["text"] if len(tr["text"]) < 90 else tr["text"][:87] + "...", fontsize=7)
        ax.legend(loc="best", fontsize=6)
    first = None
    for s in doc["searches"]:
        if s["best"] is not None and s["best"]["values"] == doc["parameters"]:
            first = s["best"]["first_violation_s"]
            break
    for ax in axes[:, 0]:
        if first is not None:
            ax.axvline(first, color="k", linewidth=0.8)
    axes[-1, 0].set_xlabel("t [s]")
    margin, status = doc["best_margin"]["value"], doc["best_margin"]["status"]
    fig.suptitle(f"{_subject(doc)}\n{doc['requirement']['name']}: margin {_fmt(margin)} {requirement.unit}"
                 + (" (the run diverged)" if status == "diverged" else ""), fontsize=9)
    return save_figure(fig, path)


def _fmt(v) -> str:
    return "-" if v is None else f"{v:.6g}" if isinstance(v, float) else str(v)


def outcome_lines(doc: dict) -> list[str]:
    """The outcome in a few sentences (falsify.md, and reproduce's finding)."""
    r, b = doc["requirement"], doc["best_margin"]
    where = "within the paper's assumptions" if doc["within_assumptions"] else "over the given space"
    if doc["falsified"]:
        f = doc["found_by"]
        how = (f"the run diverged ({doc['best_margin']['reason']}; margin {_fmt(b['value'])} {b['unit']})"
               if b["status"] == "diverged" else f"`{r['name']}` fails with margin {_fmt(b['value'])} {b['unit']}")
        lines = [f"**Falsified** {where}: {how}, at sample {f['sample'] + 1} of {f['method']} seed "
                 f"{f['search_seed']}; counterexample run directory `{doc['counterexample']}`."]
    else:
        lines = [f"**Not falsified** {where} in {doc['simulations']} simulation(s): best margin {_fmt(b['value'])} "
                 f"{b['unit']}."]
    outside = [a for a in doc["assumption_ratios"] if not a["inside"]]
    if doc["assumption_ratios"]:
        if outside:
            lines.append("Outside the paper's assumptions: " + "; ".join(
                f"`{a['path']}` = {_fmt(a['value'])}, {_fmt(a['ratio'])}x its bound "
                f"{_fmt(a['hi'] if a['value'] is not None and a['value'] > a['hi'] else a['lo'])} ({a['equation']})"
                for a in outside) + ".")
        else:
            lines.append("It lies inside every bound the paper's proof assumes"
                         + (": it contradicts the paper's claim on this plant." if doc["falsified"] else "."))
    return lines


def markdown(doc: dict) -> str:
    r = doc["requirement"]
    lines = [f"# Falsifying {r['name']} on {doc['scenario']}", "",
             f"Scenario `{doc['scenario']}`, plant `{doc['plant']}`, scheme `{doc['scheme']}`, {doc['duration']:g} s, "
             f"run seed {doc['seed']}. Requirement `{r['name']}` [{r['unit']}]: `{r['formula']}` ({r['source']}).",
             "", *outcome_lines(doc), "", f"Rerun: `{doc['rerun']}`" if doc["rerun"] else "", "",
             "## Space", "", "| path | lo | hi |", "|---|---|---|"]
    lines += [f"| {a['path']} | {a['lo']:g} | {a['hi']:g} |" for a in doc["space"]]
    lines += ["", f"Budget {doc['budget']} per search, batches of {doc['batch']}.", "", "## Searches", "",
              "| method | search seed | simulations | falsified | simulations to falsify | best margin |",
              "|---|---|---|---|---|---|"]
    for s in doc["searches"]:
        lines.append(f"| {s['method']} | {s['search_seed']} | {s['simulations']} | {'yes' if s['falsified'] else 'no'}"
                     f" | {_fmt(s['simulations_to_falsify'])} | {_fmt(s['best']['margin'] if s['best'] else None)} |")
    lines += ["", "| method | falsified / searches | median simulations to falsify |", "|---|---|---|"]
    lines += [f"| {m} | {v['falsified']} / {v['searches']} | {_fmt(v['median_simulations_to_falsify'])} |"
              for m, v in doc["summary"].items()]
    if doc["parameters"]:
        lines += ["", "## Parameters found", "", "| path | value |", "|---|---|"]
        lines += [f"| {p} | {v:.6g} |" for p, v in doc["parameters"].items()]
    if doc["assumption_ratios"]:
        lines += ["", "## Against the paper's assumptions", "", "| path | value | assumed | ratio | equation |",
                  "|---|---|---|---|---|"]
        lines += [f"| {a['path']} | {_fmt(a['value'])} | {a['lo']:g}..{a['hi']:g} | "
                  f"{'inside' if a['inside'] else _fmt(a['ratio'])} | {a['equation']} |"
                  for a in doc["assumption_ratios"]]
    lines += [""] + [f"![{f}]({f})" for f in doc.get("figures", [])]
    return "\n".join(lines) + "\n"


def html_report(doc: dict, out: Path) -> str:
    """falsify.md as a self-contained page, the figures inline."""
    import html

    from mjtestbed.studies.reproduce_report import _inline

    body = [f"<pre>{html.escape(markdown({**doc, 'figures': []}))}</pre>"]
    body += [_inline(out / f, f) for f in doc.get("figures", [])]
    return ("<!doctype html><html><head><meta charset='utf-8'><title>falsify</title><style>body{font-family:sans-serif;"
            "max-width:60em;margin:auto}pre{white-space:pre-wrap}img{max-width:100%}</style></head><body>"
            + "\n".join(body) + "</body></html>\n")
