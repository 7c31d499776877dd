"""Errors that carry a message meant for the user, and the validators that raise them."""

import math
import threading
import traceback

INTERRUPTED = threading.Event()     # set by the command line's SIGINT/SIGTERM handler (cli.main)


def check_interrupt() -> None:
    """KeyboardInterrupt if an interrupt was requested (INTERRUPTED). The handler raises one itself, but Python
    ignores an exception raised inside a ctypes callback (llvmlite hands numba its cached kernels through such
    callbacks), so a signal landing there could be lost; the loops call this between chunks, and a run once it has
    simulated, so that such a signal still stops the run."""
    if INTERRUPTED.is_set():
        raise KeyboardInterrupt


class ConfigError(ValueError):
    """Bad input: names the field, what was given and what is allowed. The CLI exits with code 2."""


def check_positive(owner: str, **values) -> None:
    """ConfigError unless every value is a finite number > 0 (booleans are not numbers here)."""
    for name, v in values.items():
        if isinstance(v, bool) or not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ConfigError(f"{owner}.{name}: must be positive and finite, got {v!r}")


def check_finite(owner: str, **values) -> None:
    """ConfigError unless every value (number or sequence of numbers) is finite."""
    for name, v in values.items():
        seq = v if isinstance(v, (tuple, list)) else (v,)
        if not all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in seq):
            raise ConfigError(f"{owner}.{name}: must be finite numbers, got {v!r}")


class Interrupted(Exception):
    """The user stopped a command (SIGINT/SIGTERM); the message says what was kept. The CLI exits with code 130."""


class UserCodeError(Exception):
    """A scheme's or plant's factory raised before the run (the message: one line, `in_one_line` of the exception;
    the exception itself is __cause__). The CLI exits with code 3, as for a run that ends in an exception."""


def in_one_line(e: BaseException) -> str:
    """'Type: message (file:line)': the exception, its message on one line and where it was raised (the innermost
    frame of its traceback)."""
    frames = traceback.extract_tb(e.__traceback__)
    where = f" ({frames[-1].filename}:{frames[-1].lineno})" if frames else ""
    message = "; ".join(line.strip() for line in str(e).splitlines() if line.strip())
    return f"{type(e).__name__}{': ' + message if message else ''}{where}"
