"""Reproductions: each paper's plan (readings.Reproduction) expanded into one sample task per (row, plant)
(expand), run through the batch engine (studies.batch) into OUT/runs/PAPER/ (resuming the rows recorded with the same command),
judged against the paper's printed figures (judge) and written as reproduce.json, report.md and report.html
(reproduce_report). The directory, the resumption rules and the verdicts are described in `mjtestbed reproduce
--help` (mjtestbed/cli/reproduce.py)."""

from __future__ import annotations

import math
import shutil
import sys
from dataclasses import dataclass
from pathlib import Path

from mjtestbed.errors import ConfigError
from mjtestbed.experiments import readings, registry
from mjtestbed.experiments.results import atomic_path
from mjtestbed.studies.batch import SampleTask, recorded, run_command, run_tasks
from mjtestbed.studies.draws import pass_rate, rate_text, seed_count, spread

FORMAT_VERSION = 1
RUN_PATHS = ("plant", "scheme", "duration")      # options that are run settings rather than --set overrides
MAX_FIGURES = 8                                 # per paper, in report.html


@dataclass(frozen=True)
class RowTask(SampleTask):
    """A sample of a reproduction: also which paper and plan row it comes from, the row's reading label, and whether
    to keep a figure. values holds the row's options {path: value} (readings, overrides, scheme, duration). Its run
    directory is runs/PAPER/NAME; a record of another command there is other work (run again)."""

    paper: str = ""
    row: int = 0
    reading: str = "default"
    figure: bool = False
    draw: int = 0                # which seed of the row's draws: seed = the setup's seed + draw

    @property
    def path(self) -> str:
        return f"{self.paper}/{self.name}"

    def same_work(self, record: dict) -> bool:
        return record.get("command") == self.command

    def extra_files(self, result) -> dict:
        """{"tracking.FORMAT": bytes} (the figure format in force) for rows that keep a figure (made in the worker,
        beside the simulation)."""
        ts = result.timeseries
        if not self.figure or ts.get("t") is None or ts["t"].size < 2:
            return {}
        tracking = result.case.analysis.tracking(ts)
        if not tracking:
            return {}
        import tempfile

        from mjtestbed.render.plots import plot_pairs, signal_units

        with tempfile.TemporaryDirectory() as tmp:
            path = plot_pairs(ts["t"], tracking, signal_units(result.case), Path(tmp) / "tracking.png",
                              f"{result.scenario.label}: tracking")
            return {path.name: path.read_bytes()}


# ------------------------------------------------------------------------------------------------------ planning

def row_task(paper: str, index: int, setup: str, plant: str, options: dict, *, row: int = 0,
             reading: str = "default", figure: bool = False, draw: int = 0, prefix: str = "") -> RowTask:
    """The task that runs setup on plant with options {path: value} (scheme and duration among them), on the
    setup's seed + draw; its directory NNN-SETUP-PLANT (prefix before it, '-seedS' after it for draw > 0)."""
    from mjtestbed.experiments.registry import get_scenario

    seed = get_scenario(setup).seed + draw
    sets = readings.as_overrides({k: v for k, v in options.items() if k not in RUN_PATHS})
    name = f"{prefix}{index:03d}-{setup}-{plant}" + (f"-seed{seed}" if draw else "")
    cmd = run_command(setup, plant, options["scheme"], options["duration"], seed, tuple(sets),
                      f"rerun/{paper}/{name}")
    return RowTask(index, name, seed, setup, plant, options["scheme"], options["duration"], tuple(sets),
                   dict(options), False, cmd, paper=paper, row=row, reading=reading, figure=figure and not draw,
                   draw=draw)


def draw_tasks(task: RowTask, seeds: int | None = None) -> list[RowTask]:
    """The runs that judge a row: its setup's seed and the next ones, DRAW_SEEDS (or `seeds`) of them when its
    scenario has random draws (registry.draws), else the one run whatever `seeds` says."""
    drawn = registry.draws(task.build_scenario())
    n = seed_count(drawn, seeds) if drawn else 1
    prefix = "baseline-" if task.name.startswith("baseline-") else ""
    return [task] + [row_task(task.paper, task.index, task.scenario, task.plant, task.values, row=task.row,
                              reading=task.reading, draw=k, prefix=prefix) for k in range(1, n)]


def baseline_task(task: RowTask, index: int) -> RowTask | None:
    """The row's setup, plant and options on its vehicle's strongest baseline (Vehicle.baseline: the paper's
    scheme-gain options dropped), or None: the row does not run the paper's scheme, or the vehicle has no
    baseline."""
    scn = task.build_scenario()
    baseline = registry.vehicle(scn.vehicle).baseline
    if baseline is None or baseline == task.scheme or registry.scheme_paper(scn.vehicle, task.scheme) != task.paper:
        return None
    options = {k: v for k, v in task.values.items() if not k.startswith("scheme_params.")}
    options["scheme"] = baseline
    return row_task(task.paper, index, task.scenario, task.plant, options, row=task.row, prefix="baseline-")


def expand(paper: str, duration: float | None = None, log=None) -> list[RowTask]:
    """Every (row, plant) of the paper's plan as a task, in plan order then plant order; the paper's readings apply
    to the rows whose scheme implements it (registry.scheme_paper). duration (s), when given, replaces every row's.
    The first row of each setup under the default readings (else its first row) keeps its tracking figure, on its
    first plant. log(text), when given, receives a note for each field of a setup that a hole the row leaves at its
    default changes (e.g. a variant setup whose mass the default mass reading resets)."""
    from mjtestbed.experiments.registry import get_scenario
    from mjtestbed.experiments.scenario import _parse_value

    plan = registry.reproduction(paper)
    tasks, figures = [], _figure_rows(plan.rows)
    for i, row in enumerate(plan.rows):
        where = f"reproduce {paper} row {i} ({row.setup}, {row.reading_label})"
        try:
            base = get_scenario(row.setup)
            applies = registry.scheme_paper(base.vehicle, row.scheme or base.scheme) == paper
            if row.readings and not applies:
                raise ConfigError(f"its scheme {row.scheme or base.scheme!r} does not implement {paper}, whose "
                                  f"readings it names")
            options = registry.reading_options(paper, row.readings) if applies else {}
            for item in row.overrides:
                path, sep, text = item.partition("=")
                if not sep or not path.strip():
                    raise ConfigError(f"--set {item!r}: expected path=value")
                options[path.strip()] = _parse_value(text.strip())
        except ConfigError as e:
            raise ConfigError(f"{where}: {e}") from None
        if log is not None and applies:
            for note in _default_changes(paper, row, base):
                log(f"note: {where}: {note}")
        plants = tuple(row.plants) or base.plants
        if "plant" in options:
            if row.plants and options["plant"] not in row.plants:
                raise ConfigError(f"{where}: its readings set plant={options['plant']!r}, not among the row's "
                                  f"plants {', '.join(row.plants)}")
            plants = (options["plant"],)
        options["scheme"] = row.scheme or options.get("scheme", base.scheme)
        options["duration"] = float(duration or row.duration or options.get("duration", base.duration))
        for plant in plants:
            tasks.append(row_task(paper, len(tasks), row.setup, plant, options, row=i, reading=row.reading_label,
                                  figure=i in figures and plant == plants[0]))
    for t in tasks:
        try:
            t.build_scenario()
        except ConfigError as e:
            raise ConfigError(f"reproduce {paper} row {t.row} ({t.scenario} on {t.plant}): {e}") from None
    return tasks


def _default_changes(paper: str, row: readings.ReproRow, base) -> list[str]:
    """'hole=reading sets path to v (the setup has w)' for each default reading of a hole the row does not name."""
    out = []
    for name, hole in (registry.holes(paper) if registry.has_holes(paper) else {}).items():
        if name in row.readings:
            continue
        for path, v in hole.reading(hole.default).options.items():
            try:
                w = readings._get(base, path)
            except AttributeError:
                continue
            if not readings._same(w, v):
                out.append(f"{name}={hole.default} sets {path} to {v!r} (the setup has {w!r})")
    return out


def _figure_rows(rows) -> set[int]:
    """Plan rows that keep a figure: per setup, its first row under the default readings, else its first row."""
    best: dict[str, int] = {}
    for i, r in enumerate(rows):
        j = best.get(r.setup)
        if j is None or (r.reading_label == "default" and rows[j].reading_label != "default"):
            best[r.setup] = i
    return set(list(best.values())[:MAX_FIGURES])


# ------------------------------------------------------------------------------------------------------ verdicts

def _number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _factor(a, b: float) -> float:
    """max(r, 1/r) of r = a/b: 1 when both are zero; inf when only one is, when the signs differ or a is missing."""
    if not _number(a):
        return math.inf
    if a == 0 or b == 0:
        return 1.0 if a == b else math.inf
    r = a / b
    return max(r, 1 / r) if r > 0 else math.inf


def judge(status: str, simulated_s: float | None, ours: dict, paper: dict) -> tuple[dict, str]:
    """(ratio {key: ours/paper or None where either is missing or zero}, verdict) of one row."""
    if status == "error":
        return {}, "error"
    keys = list(ours) + [k for k in paper if k not in ours]
    ratio = {k: ours[k] / paper[k] if _number(ours.get(k)) and _number(paper.get(k)) and ours[k] and paper[k]
             else None for k in keys}
    if status != "ok":
        return ratio, f"diverges (t={simulated_s:.3g} s)" if _number(simulated_s) else "diverges"
    factors = [_factor(ours.get(k), b) for k, b in paper.items() if _number(b)]
    if not factors:
        return ratio, "no paper figure"
    worst = max(factors)
    return ratio, "within 2x" if worst <= 2 else "within 10x" if worst <= 10 else "not reproduced"


_CLASSES = ("error", "diverges", "not reproduced", "within 10x", "within 2x", "no paper figure")   # worst first


def draw_result(plan: readings.Reproduction, task: RowTask, record: dict, metrics: dict | None) -> dict:
    """One run of a row, judged: {seed, status, reason, simulated_s, wall_time_s, ours, paper, ratio, class
    (judge's verdict), verdict (the run's requirements verdict: pass, fail, diverged, error)}."""
    status, reason = record["status"], record.get("reason") or record.get("error", "")
    ours, paper = {}, {}
    if metrics is not None:
        try:
            ours, paper = plan.compare(metrics, task.build_scenario())
        except Exception as e:  # noqa: BLE001 - a plan's compare that fails is reported on its row
            status, reason = "error", f"compare failed: {type(e).__name__}: {e}"
            print(f"warning: {task.paper} row {task.index} ({task.scenario}): {reason}", file=sys.stderr)
    ratio, cls = judge(status, record.get("simulated_s"), ours, paper)
    verdict = "error" if status == "error" or metrics is None else metrics.get("verdict", status)
    return {"seed": task.seed, "status": status, "reason": reason, "simulated_s": record.get("simulated_s"),
            "wall_time_s": record.get("wall_time_s"), "ours": ours, "paper": paper, "ratio": ratio, "class": cls,
            "verdict": "diverged" if verdict == "diverged" or status == "diverged" else verdict}


def _worst(draws: list[dict]) -> dict:
    """The draw whose class is worst (the first of them): a row meets a class only if every draw does."""
    return min(draws, key=lambda d: _CLASSES.index(d["class"].split(" (")[0]))


def _medians(draws: list[dict], worst: dict) -> tuple[dict, dict]:
    """({figure: median over the finished draws}, {figure: [q1, q3]}); a figure that is not a number anywhere
    keeps the first finished draw's value; without a finished draw, the worst draw's figures."""
    finished = [d for d in draws if d["status"] == "ok"]
    if len(draws) == 1 or not finished:
        return dict(worst["ours"]), {}
    medians, iqr = {}, {}
    for k in dict.fromkeys(k for d in finished for k in d["ours"]):
        s = spread(d["ours"].get(k) for d in finished)
        medians[k] = s["median"] if s["n"] else finished[0]["ours"].get(k)
        if s["n"]:
            iqr[k] = [s["q1"], s["q3"]]
    return medians, iqr


def _classes_text(draws: list[dict]) -> str:
    """'within 2x 12, within 10x 8' over the draws (classes in the order of _CLASSES, best first)."""
    names = [d["class"].split(" (")[0] for d in draws]
    return ", ".join(f"{c} {names.count(c)}" for c in reversed(_CLASSES) if c in names)


def row_result(plan: readings.Reproduction, task: RowTask, draws: list[dict], run_dir: str,
               baseline: list[dict] | None = None, baseline_scheme: str = "") -> dict:
    """A row of reproduce.json from its judged draws (draw_result; the first on the setup's seed). status, reason,
    simulated_s and class are the worst draw's (a row meets a class only if every draw does); metrics, the
    medians over the finished draws (metrics_iqr: their quartiles) and ratio the medians over the paper's
    figures; n, counts, pass_rate and ci95 (95 % Wilson) of the draws' requirements verdicts, which the verdict
    text states (with the count of each class for a row with random draws). baseline: the judged draws of the vehicle's strongest baseline
    (baseline_scheme) on the row's setup, if any."""
    worst = _worst(draws)
    medians, iqr = _medians(draws, worst)
    paper = worst["paper"] or draws[0]["paper"]
    ratio = worst["ratio"] if len(draws) == 1 or not iqr else judge("ok", None, medians, paper)[0]
    rates = pass_rate([d["verdict"] for d in draws])
    drawn = list(registry.draws(task.build_scenario()))
    verdict = worst["class"]
    if drawn or len(draws) > 1:
        verdict += f"; over {len(draws)} draw{'s' * (len(draws) > 1)}: {_classes_text(draws)}"
    verdict += f"; requirements {rate_text(rates)}"
    out = {"setup": task.scenario, "reading": task.reading, "options": dict(task.values), "plant": task.plant,
           "status": worst["status"], "reason": worst["reason"],
           "metrics": {**medians, "simulated_s": worst["simulated_s"], "wall_time_s": draws[0]["wall_time_s"]},
           "paper_values": paper, "ratio": ratio, "class": worst["class"], "verdict": verdict, "run_dir": run_dir,
           "drawn": drawn, "seeds": [d["seed"] for d in draws], "n": rates["n"], "counts": rates["counts"],
           "pass_rate": rates["pass_rate"], "ci95": rates["ci95"]}
    if iqr:
        out["metrics_iqr"] = iqr
    if baseline:
        b = pass_rate([d["verdict"] for d in baseline])
        out["baseline"] = {"scheme": baseline_scheme, "n": b["n"], "counts": b["counts"], "pass_rate": b["pass_rate"],
                           "ci95": b["ci95"], "text": f"strongest baseline {baseline_scheme}: requirements "
                                                      f"{rate_text(b)}"}
    return out


def paper_entry(plan: readings.Reproduction, rows: list[dict], tasks: list[RowTask]) -> dict:
    """{"citation", "rows", "findings": [{"claim", "evidence": [indices into rows]}]} of one paper."""
    findings = []
    for f in plan.findings:
        evidence = [i for i, t in enumerate(tasks) if t.row in f.evidence]
        claim = f.claim
        if callable(claim):
            try:
                claim = claim(rows)
            except Exception as e:  # noqa: BLE001 - shown in the report, never silently dropped
                claim = f"(claim not computed: {type(e).__name__}: {e})"
                print(f"warning: {plan.paper} finding {len(findings)}: {claim}", file=sys.stderr)
        findings.append({"claim": str(claim), "evidence": evidence})
    return {"citation": plan.citation, "rows": rows, "findings": findings}


# ----------------------------------------------------------------------------------------------------- execution

def _papers(which: str) -> list[str]:
    """The papers of `reproduce PAPER|all`; ConfigError naming the known ones."""
    known = registry.plan_papers()
    if which == "all" and known:
        return known
    if which not in known:
        raise ConfigError(f"paper: no reproduction plan for {which!r}; known: {', '.join(known) or 'none'}"
                          + (", all" if known else ""))
    return [which]


def _open_output(out: Path, which: str, force: bool) -> bool:
    """Check DIR; True when it holds a previous reproduction made by the same command (resume)."""
    from mjtestbed.experiments.results import check_output_dir, read_json

    marker = out / "plan.json"
    if not force and marker.is_file() and read_json(marker).get("reproduce") == which:
        return True
    check_output_dir(out, force)
    return False


@dataclass
class PaperRuns:
    """A paper's rows (expand: one task per row and plant) and every run that judges them: each row's draws, and
    the draws of the vehicle's strongest baseline on each row's setup (shared by the rows of one setup)."""

    rows: list[RowTask]
    draws: list[list[RowTask]]                   # per row
    baselines: list[list[RowTask] | None]        # per row: its baseline's draws, or None

    def all(self) -> list[RowTask]:
        """Every run, each once."""
        runs = [t for d in self.draws for t in d] + [t for b in self.baselines if b for t in b]
        return list({t.path: t for t in runs}.values())


def plan_runs(paper: str, duration: float | None = None, seeds: int | None = None, log=None) -> PaperRuns:
    """The rows of `paper` (expand) with their draws and baselines; seeds: draws per row with random draws
    (None: studies.draws.DRAW_SEEDS)."""
    rows = expand(paper, duration, log=log)
    by_options: dict = {}
    baselines = []
    for t in rows:
        b = baseline_task(t, len(by_options))            # the rows of one setup and options share one
        baselines.append(None if b is None else by_options.setdefault((b.scenario, b.plant, b.overrides,
                                                                       b.duration), b))
    cache: dict = {}
    return PaperRuns(rows, [draw_tasks(t, seeds) for t in rows],
                     [None if b is None else cache.setdefault(b.path, draw_tasks(b, seeds)) for b in baselines])


def _judged(plan, tasks: list[RowTask], out: Path) -> list[dict]:
    return [draw_result(plan, t, rec, m) for t, (rec, m) in zip(tasks, recorded(out / "runs", tasks))]


def _collect(paper: str, runs: PaperRuns, out: Path) -> dict:
    """The paper's reproduce.json entry from the run directories in out."""
    plan = registry.reproduction(paper)
    rows = []
    for t, draws, base in zip(runs.rows, runs.draws, runs.baselines):
        rows.append(row_result(plan, t, _judged(plan, draws, out), f"runs/{t.path}",
                               _judged(plan, base, out) if base else None, base[0].scheme if base else ""))
    return paper_entry(plan, rows, runs.rows)


def reproduce(which: str, out: Path, *, workers: int | None = None, duration: float | None = None,
              force: bool = False, envelope: bool = False, falsify: bool = False, report_dir: Path | None = None,
              progress: bool = True, seeds: int | None = None, report_only: bool = False, log=print) -> dict:
    """`mjtestbed reproduce` of one paper or "all": run the rows not yet recorded in out (every row with force),
    each row with random draws over `seeds` seeds (None: DRAW_SEEDS), and the vehicle's strongest baseline on each
    paper-scheme row's setup; then write reproduce.json, report.md and report.html there; with envelope, add each
    paper's envelope along its most telling axis; with falsify, a search for a counterexample to each paper's main
    claim within its assumptions, as a finding; copy the reports into report_dir when given. report_only: run
    nothing, rewrite the reports of out from its reproduce.json (reproduce_report.rewrite_reports). Returns the
    reproduce.json object."""
    from mjtestbed.studies.reproduce_report import rewrite_reports, write_reports

    if report_only:
        doc = rewrite_reports(Path(out))
        if report_dir is not None:
            copy_reports(doc, Path(out), Path(report_dir))
        return doc

    if workers is not None and workers < 1:
        raise ConfigError(f"--workers: must be a positive integer, got {workers}")
    if duration is not None and not (math.isfinite(duration) and duration > 0):
        raise ConfigError(f"--duration: must be a positive number of seconds, got {duration}")
    seed_count((), seeds)                                     # a bad --seeds is refused before anything runs
    papers = _papers(which)
    runs = {p: plan_runs(p, duration, seeds, log=lambda text: print(text, file=sys.stderr)) for p in papers}
    tasks = {p: r.all() for p, r in runs.items()}
    out = Path(out)
    if _open_output(out, which, force):
        log(f"reproduce {which}: resuming {out}")
    plan = {"format": FORMAT_VERSION, "reproduce": which, "papers": papers,
            "commands": {p: [t.command for t in ts] for p, ts in tasks.items()}}
    longest_first = sorted((t for p in papers for t in tasks[p]), key=lambda t: -t.duration)   # a shorter tail
    run_tasks(longest_first, out, plan, store="runs", definition_file="plan.json", workers=workers, in_process=None,
              retry_failed=True, rerun_changed=True, rerun_all=force, progress=progress,
              desc=f"reproduce {', '.join(papers)}", unit="run", noun="runs", what="reproduce", log=log)
    doc = {"papers": {p: _collect(p, runs[p], out) for p in papers}}
    write_reports(doc, out)
    if envelope:
        _attach_envelopes(doc, out, workers=workers, duration=duration, progress=progress)
    if falsify:
        _attach_falsifications(doc, out, workers=workers, duration=duration, progress=progress, log=log)
    if report_dir is not None:
        copy_reports(doc, out, Path(report_dir))
    return doc


def recheck_row(paper: str, row: dict) -> dict:
    """Re-run one row of a reproduce.json (same setup, plant, options and seeds, in this process; its baseline
    left out) and return the fresh row (run_dir empty): what the committed verdicts are checked against."""
    plan = registry.reproduction(paper)
    draws = []
    for k in range(row.get("n", 1)):
        task = row_task(paper, 0, row["setup"], row["plant"], row["options"], reading=row["reading"], draw=k)
        outcome = task.execute()
        draws.append(draw_result(plan, task, outcome, outcome["metrics"]))
    return row_result(plan, task, draws, "")


def _attach_envelopes(doc: dict, out: Path, *, workers, duration, progress: bool) -> None:
    """Each paper's envelope along its most telling axis (its vehicle record's telling_axis), into
    out/envelopes/PAPER and the reports."""
    from mjtestbed.studies.envelope import attach
    from mjtestbed.studies.reproduce_report import write_reports

    axes = {p: v.telling_axis for v in registry.vehicles() for p in v.papers}
    for paper, entry in doc["papers"].items():
        axis = axes.get(paper)
        if axis is None:
            print(f"reproduce --envelope: {paper}: no telling axis in its vehicle's record; no envelope",
                  file=sys.stderr)
            continue
        scn = registry.scenario_from_options(axis.scenario, duration=duration)
        entry["envelope"] = attach(scn, axis.axis, out / "envelopes" / paper, workers=workers, progress=progress,
                                   what=axis.what)
        entry["envelope"]["dir"] = f"envelopes/{paper}"
    write_reports(doc, out)


def _attach_falsifications(doc: dict, out: Path, *, workers, duration, progress: bool, log) -> None:
    """Each paper's main claim (its vehicle record's claim) searched with CMA-ES within the paper's assumptions on
    its budget, into out/falsify/PAPER (resumable), added to the paper's findings citing the counterexample."""
    from mjtestbed.studies.falsify import outcome_lines, plan, run_study
    from mjtestbed.studies.reproduce_report import write_reports

    claims = {p: v.claim for v in registry.vehicles() for p in v.papers}
    for paper, entry in doc["papers"].items():
        claim = claims.get(paper)
        if claim is None:
            print(f"reproduce --falsify: {paper}: no claim in its vehicle's record; no search", file=sys.stderr)
            continue
        scn = registry.scenario_from_options(claim.scenario, duration=duration)
        problem = plan(scn, require=claim.requirement, space=[], overrides=[], within_assumptions=True)
        res = run_study(problem, out / "falsify" / paper, budget=claim.budget, workers=workers, progress=progress,
                        log=log)
        where = f"falsify/{paper}"
        text = " ".join(line.replace("**", "").replace("`", "") for line in outcome_lines(res))
        entry["findings"].append({
            "claim": f"Falsification of {claim.requirement} ({claim.source}) on {claim.scenario}, CMA-ES with "
                     f"{claim.budget} simulations within the paper's assumptions: {text}"
                     + (f" Rerun: {res['rerun']}" if res["falsified"] else ""),
            "evidence": [], "counterexample": f"{where}/{res['counterexample']}" if res["falsified"] else None,
            "falsify": where})
    write_reports(doc, out)


def copy_reports(doc: dict, out: Path, report_dir: Path) -> None:
    """Copy reproduce.json, report.md, report.html, the ratio figures and the envelope maps they link to from out
    into report_dir (e.g. docs/reproduction), each written under a temporary name and renamed."""
    from mjtestbed.render.plots import FORMATS
    from mjtestbed.studies.reproduce_report import RATIOS

    report_dir.mkdir(parents=True, exist_ok=True)
    figures = [Path(e["envelope"]["dir"]) / f for e in doc["papers"].values() if e.get("envelope")
               for f in e["envelope"]["figures"]]             # the envelope maps report.md links to
    figures += [f for p in doc["papers"] for fmt in FORMATS
                if (out / (f := Path(RATIOS.format(paper=p)).with_suffix("." + fmt))).is_file()]
    for n in ["reproduce.json", "report.md", "report.html"] + [str(f) for f in figures]:
        (report_dir / n).parent.mkdir(parents=True, exist_ok=True)
        with atomic_path(report_dir / n) as tmp:
            shutil.copyfile(out / n, tmp)
