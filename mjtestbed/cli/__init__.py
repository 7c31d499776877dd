"""The `mjtestbed` command line: one module per command (its options and what it prints), each calling
mjtestbed.api; options.py holds what they share. See docs/architecture.md."""

from __future__ import annotations

import argparse
import atexit
import os
import signal
import sys
import threading

from mjtestbed.cli import (
    compare,
    crosscheck,
    describe,
    envelope,
    export,
    falsify,
    listing,
    readings,
    render,
    reproduce,
    requirements,
    run,
    sweep,
)
from mjtestbed.errors import INTERRUPTED, ConfigError, Interrupted, UserCodeError

DESCRIPTION = """Run observer-based robust and adaptive controllers from four papers in closed loop
against MuJoCo and analytic plants (quadrotor, torpedo UUV, flexible hypersonic vehicle,
near-space vehicle) and write run directories with metrics, timeseries, plots and videos.

exit codes: 0 ok (run: every requirement passes), 1 a run diverged or a requirement (or a check)
failed, 2 bad input, 3 (run) an exception in a scheme or plant, 130 interrupted."""

TOP_EPILOG = """examples:
  mjtestbed list
  mjtestbed run quadrotor-tuned --duration 10 --out runs/quad
  mjtestbed run quadrotor --help"""

# The commands in the order `mjtestbed --help` lists them; each module's register(subparsers) adds its parser(s)
# with func(args) -> exit code.
COMMANDS = (listing, describe, run, requirements, compare, export, sweep, crosscheck, render, readings, reproduce,
            envelope, falsify)


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse exits with 2 already; keep its message format
        self.print_usage(sys.stderr)
        self.exit(2, f"error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="mjtestbed", description=DESCRIPTION, epilog=TOP_EPILOG,
                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser, metavar="COMMAND")
    for command in COMMANDS:
        command.register(sub)
    return p


def _terminate(signum, frame):
    INTERRUPTED.set()               # kept, should the raise land where it is swallowed (errors.check_interrupt)
    raise KeyboardInterrupt


def main(argv: list[str] | None = None) -> int:
    """Exit codes: 0 ok, 1 diverged or a failed requirement or check, 2 bad input, 3 (run) an exception in a scheme
    or plant, 130 interrupted (SIGINT or SIGTERM)."""
    args = build_parser().parse_args(argv)
    INTERRUPTED.clear()
    previous = {s: signal.signal(s, _terminate) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        return args.func(args)
    except ConfigError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except UserCodeError as e:      # a scheme's or plant's factory raised: one line, no traceback
        print(f"error: {e}", file=sys.stderr)
        return 3
    except Interrupted as e:
        print(str(e), file=sys.stderr)
        return 130
    except KeyboardInterrupt:
        print("interrupted; nothing written", file=sys.stderr)
        return 130
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)


def console() -> None:
    """The `mjtestbed` command: main()'s exit code as the process's. It leaves through os._exit once its output is
    flushed and the exit handlers have run (when no other thread is left): every file it wrote is complete and
    closed by then, and the interpreter's own teardown (about 0.4 s of freeing compiled kernels and modules) does
    nothing a finished command needs. That also keeps an interrupted command's code 130: after main() has caught
    the KeyboardInterrupt that SIGINT or SIGTERM raised, the interpreter's own exit sometimes still ended the
    process by SIGINT (about one signal in six landing in the first second of a run)."""
    try:
        rc = main()
        sys.stdout.flush()
    except BrokenPipeError:               # the reader left (`mjtestbed list | head`): not an error of ours
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        rc = 0
    if rc == 130 or threading.active_count() == 1:
        sys.stdout.flush()
        sys.stderr.flush()
        atexit._run_exitfuncs()
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(rc)
    sys.exit(rc)
