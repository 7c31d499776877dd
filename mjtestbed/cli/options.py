"""What the commands share: their parser, the run options and the scenario those options name."""

from __future__ import annotations

import argparse
import sys

from mjtestbed import api
from mjtestbed.errors import ConfigError


SCENARIO_HELP = "registered scenario name (mjtestbed list) or a scenario file FILE.toml (docs/api.md)"


def parse_size(text: str) -> tuple[int, int]:
    """argparse type for WIDTHxHEIGHT."""
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT such as 640x480, got {text!r}") from None
    return w, h


def add_command(subparsers, name: str, *, help: str, epilog: str, description: str | None = None):
    """A subcommand parser whose help ends with the given examples (raw formatting keeps their lines)."""
    return subparsers.add_parser(name, help=help, description=description or help, epilog=epilog,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)


def add_force(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--force", action="store_true",
                        help="replace an existing, non-empty --out (by default it is left untouched and the command "
                             "exits with 2)")


def add_batch_options(parser: argparse.ArgumentParser) -> None:
    """--workers, --scheduler and --connect-timeout: where a batch study's runs go (studies.batch)."""
    parser.add_argument("--workers", type=int, help="local worker processes (default: the number of cores)")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="run on an existing dask.distributed cluster, e.g. tcp://host:8786 (needs "
                             "mjtestbed[dask])")
    parser.add_argument("--connect-timeout", type=float, default=5.0, metavar="SECONDS",
                        help="give up on an unreachable --scheduler after this many seconds (default 5)")


def add_figure_options(parser: argparse.ArgumentParser) -> None:
    """--figure-format and --dpi: how the command's figures are written."""
    parser.add_argument("--figure-format", default="png", metavar="png|pdf|svg",
                        help="file format of the figures (default png)")
    parser.add_argument("--dpi", type=float, default=None,
                        help="resolution of the figures in dots per inch (default: 640 px wide)")


def figure_options(args) -> dict:
    """The keyword arguments of add_figure_options' options, for the api call."""
    return {"figure_format": args.figure_format, "dpi": args.dpi}


def add_run_options(parser: argparse.ArgumentParser, *, scheme: str = "one") -> None:
    """Options shared by the commands that run scenarios (run, sweep, envelope, compare): --plant, --scheme,
    --duration, --seed, --set (see resolve_scenario). scheme: "one" (--scheme NAME), "many" (repeatable) or "own"
    (none here: the command declares its own)."""
    parser.add_argument("--plant", help="plant kind (e.g. mujoco, analytic); default: the scenario's")
    if scheme == "many":
        parser.add_argument("--scheme", action="append", help="observer-controller scheme (repeatable); default: "
                                                              "the scenario's")
    elif scheme == "one":
        parser.add_argument("--scheme", help="observer-controller scheme; default: the scenario's")
    parser.add_argument("--duration", type=float, help="simulated seconds (default: the scenario's)")
    parser.add_argument("--seed", type=int, help="seed of every random stream (default: the scenario's)")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="PATH=VALUE",
                        help="override any scenario field, e.g. scheme_params.rho=0.02 or setup.initial_position=1,2,0 "
                             "(repeatable); a single number given to a vector field is used for every element")


def resolve_scenario(args, *, scheme: str | None = None):
    """The scenario args.scenario names (a registered name or a scenario file, FILE.toml) with --plant, `scheme`,
    --duration, --seed and --set applied, its plug-ins checked (ConfigError on bad input). For a file, args is
    updated in place: args.scenario becomes its base, args.overrides its settings followed by the command line's
    --set, and a list args.require (run) gets its requirements first; a falsify without --require takes the file's
    one requirement."""
    if api.is_scenario_file(args.scenario):
        f = api.read_scenario_file(args.scenario)
        args.scenario = f.base
        args.overrides = [*f.overrides, *args.overrides]
        for k in ("plant", "duration", "seed"):
            if getattr(args, k) is None:
                setattr(args, k, getattr(f, k))
        scheme = scheme if scheme is not None else f.scheme
        _take_requirements(args, f)
    return api.check_choices(api.scenario(args.scenario, plant=args.plant, scheme=scheme, duration=args.duration,
                                          seed=args.seed, overrides=args.overrides))


def _take_requirements(args, f) -> None:
    """The file's requirements into args.require (run: a list; falsify: one NAME or None)."""
    if not f.requirements:
        return
    current = getattr(args, "require", ())
    if isinstance(current, list):
        args.require = [*f.requirements, *current]
    elif hasattr(args, "require") and current is None:
        if len(f.requirements) > 1:
            raise ConfigError(f"{f.path}: [require] holds {len(f.requirements)} requirements; falsify breaks one: "
                              "name it with --require")
        args.require = f.requirements[0]
    elif not hasattr(args, "require"):
        print(f"warning: {f.path}: [require] is judged by run and falsify only; ignored here", file=sys.stderr)
