"""Requirements: named properties of a run, judged by a signed margin (STL robustness) over its timeseries.

A `Requirement` is a formula in the small grammar below, a unit and a source. `evaluate(requirement, ts, meta)` reads
the recorded arrays (runner.Recorder.arrays(), or results.load_timeseries) and gives an `Outcome`: the margin in the
requirement's unit (negative: violated), the time of the first violation (None when it holds) and pass/fail.

The grammar (parsed by hand, never evaluated as Python; whitespace is free, keywords are lower case)::

    requirement := item ('and' item)*                       margin: the smallest of the items'
    item        := temporal | interval | '(' requirement ')'
    temporal    := ('always' | 'eventually') window? operand
    window      := '[' NUMBER ',' (NUMBER | 'inf') ']'      seconds after the sample judged; none: the whole run
    operand     := temporal | bound | '(' formula ')'
    formula     := operand ('and' operand)*
    bound       := expr ('<=' | '<' | '>=' | '>') expr
    interval    := 'min_interval' '(' SIGNAL ')' ('>=' | '>') expr     expr: constants only; margin in s
    expr        := term (('+' | '-') term)*
    term        := unary (('*' | '/') unary)*
    unary       := '-' unary | atom
    atom        := NUMBER | 'pi' | 't' | SIGNAL | '|' expr '|' | '(' expr ')'
                 | ('abs' | 'exp' | 'sqrt') '(' expr ')' | ('min' | 'max') '(' expr (',' expr)+ ')'
    SIGNAL      := GROUP '/' NAME ('[' INT (',' INT)* ']')?  (no space around '/'; GROUP: x y u r d pose sig)

`x/z` is the state named z (the names of a group are in the timeseries' metadata), `sig/e[0]` column 0 of the scheme
signal e; `t` is time in s. A bound must sit under always or eventually (a bare one would be judged at t = 0 only):
`always[0,10] |a| < 1 and |b| < 2` is refused; write `always[0,10] (|a| < 1 and |b| < 2)`.

Examples::

    always[10,40] |x/x - r/r_x| <= 0.05
    eventually[0,5] |sig/e[0]| < 0.1
    always |x/z - r/r_z| <= (1.0 - 0.05) * exp(-0.5 * t) + 0.05         a prescribed-performance funnel
    min_interval(sig/events[2]) >= 0.001                                 minimum inter-event time (Zeno-freeness)
    always[0,inf] |u/u_l| <= 40 and always[0,30] (eventually[0,5] |sig/e[0]| < 0.1)

Semantics: rtamt's discrete-time offline semantics, judged at the first sample. The robustness of `e <= c` (and of
`e < c`) is c - e, of `e >= c` (and `e > c`) is e - c; `and` takes the minimum; `always[a,b] f` at sample i is the
minimum of f over the samples k with t_i + a <= t_k <= t_i + b, `eventually[a,b] f` the maximum. A window that runs
past the run's end is cut at the last sample (as rtamt does); a window wholly past it is empty: always holds on it
(+inf) and eventually fails (-inf). Windows are in seconds of t (rtamt counts sampling periods; the two agree on a
uniform grid). Pass/fail is the boolean semantics (a strict bound fails at margin 0). A sample where a bound's value is not a
number (NaN, or inf - inf) fails that bound with robustness -inf; an infinite value is compared as such.
`min_interval(s)` is the smallest gap between consecutive samples where s is non-zero (+inf with fewer than two; a
non-finite sample of s fails it with -inf). Recorded times are k dt up to rounding: a sample within a millionth of
the mean step of a window's edge counts as on it, and a gap that close to the bound as equal to it.

First violation: for a bound, the sample judged; for always, the first violation of its operand in the window; for
eventually, the end of its window (cut at the run's end): the time by which it had not held; for and, the earliest
of its failed items; for min_interval, the second event of the first gap below the bound (or the first non-finite
sample of the signal).

Public: Requirement, Outcome, parse (a formula's syntax tree and signals), evaluate, available_signals,
bound_traces (each bound's two sides over time, for figures); for runs:
parse_require ('NAME[UNIT]=FORMULA'), within_limits (inputs within actuator limits), judge (every requirement of
a run, as metrics.json has them) and verdict.
"""

from __future__ import annotations

import functools
import math
import re
from dataclasses import dataclass, field

import numpy as np

from mjtestbed.errors import ConfigError

GROUPS = ("x", "y", "u", "r", "d", "pose", "sig")
FUNCTIONS = {"abs": np.abs, "exp": np.exp, "sqrt": np.sqrt, "min": np.minimum, "max": np.maximum}
COMPARISONS = ("<=", "<", ">=", ">")
MAX_LENGTH = 2000      # characters of a formula
MAX_DEPTH = 40         # nesting of parentheses, bars and operators

_TOKEN = re.compile(r"""
    (?P<space>\s+)
  | (?P<signal>(?:x|y|u|r|d|pose|sig)/[A-Za-z_][A-Za-z0-9_]*)
  | (?P<number>(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)
  | (?P<name>[A-Za-z_][A-Za-z0-9_]*)
  | (?P<op><=|>=|[<>+\-*/|(),\[\]])
""", re.VERBOSE)


# ---------------------------------------------------------------- syntax tree

@dataclass(frozen=True)
class Num:
    value: float


@dataclass(frozen=True)
class Time:
    pass


@dataclass(frozen=True)
class Signal:
    group: str
    name: str
    index: tuple[int, ...]
    col: int                    # 1-based column in the formula (for error messages)

    @property
    def text(self) -> str:
        return f"{self.group}/{self.name}" + (f"[{','.join(map(str, self.index))}]" if self.index else "")


@dataclass(frozen=True)
class Neg:
    arg: object


@dataclass(frozen=True)
class BinOp:
    op: str                     # + - * /
    left: object
    right: object


@dataclass(frozen=True)
class Call:
    fn: str                     # a key of FUNCTIONS
    args: tuple


@dataclass(frozen=True)
class Bound:
    left: object
    op: str                     # one of COMPARISONS
    right: object


@dataclass(frozen=True)
class And:
    items: tuple


@dataclass(frozen=True)
class Temporal:
    kind: str                   # "always" or "eventually"
    a: float                    # window [a, b] in s after the sample judged
    b: float
    arg: object


@dataclass(frozen=True)
class MinInterval:
    signal: Signal
    op: str                     # ">=" or ">"
    bound: float                # s


@dataclass(frozen=True)
class Formula:
    """A parsed formula: its text, the syntax tree and the signals it reads (as written, e.g. 'sig/e[0]')."""

    text: str
    root: object
    signals: tuple[str, ...]


# ---------------------------------------------------------------- parser

def _tokens(text: str) -> list[tuple[str, str, int]]:
    """[(kind, text, 1-based column)] ending with ('end', '', len + 1), or with ('bad', character, column) at the
    first character outside the grammar (the parser refuses it when it gets there)."""
    out, i = [], 0
    while i < len(text):
        m = _TOKEN.match(text, i)
        if m is None:
            return out + [("bad", text[i], i + 1)]
        if m.lastgroup != "space":
            out.append((m.lastgroup, m.group(), i + 1))
        i = m.end()
    return out + [("end", "", len(text) + 1)]


class _Parser:
    """Recursive descent over the grammar in the module docstring."""

    def __init__(self, text: str):
        self.text = text
        self.toks = _tokens(text)
        self.i = 0
        self.depth = 0
        self.signals: list[str] = []

    # -- helpers
    def peek(self) -> tuple[str, str, int]:
        tok = self.toks[min(self.i, len(self.toks) - 1)]
        if tok[0] == "bad":
            hint = " (comparisons are <=, <, >=, >)" if tok[1] in "=!" else ""
            raise ConfigError(f"{self.text!r}, column {tok[2]}: unexpected character {tok[1]!r}{hint}")
        return tok

    def fail(self, expected: str, tok=None):
        kind, val, col = tok or self.peek()
        got = "the end of the formula" if kind == "end" else repr(val)
        raise ConfigError(f"{self.text!r}, column {col}: expected {expected}, got {got}")

    def take(self, value: str, expected: str | None = None) -> tuple[str, str, int]:
        tok = self.peek()
        if tok[1] != value or tok[0] == "signal":
            self.fail(expected or repr(value))
        self.i += 1
        return tok

    def at(self, *values: str) -> bool:
        kind, val, _ = self.peek()
        return kind in ("op", "name") and val in values

    def enter(self):
        self.depth += 1
        if self.depth > MAX_DEPTH:
            raise ConfigError(f"{self.text!r}, column {self.peek()[2]}: nested deeper than {MAX_DEPTH} levels")

    def attempt(self, *parsers):
        """The first parser that succeeds from here; if none does, the error of the one that got furthest."""
        start, depth, signals, errors = self.i, self.depth, len(self.signals), []
        for parse in parsers:
            try:
                return parse()
            except ConfigError as e:
                errors.append((self.i, e))
                self.i, self.depth = start, depth
                del self.signals[signals:]
        raise max(errors, key=lambda pe: pe[0])[1]

    # -- formulas
    def requirement(self) -> Formula:
        root = self.conjunction(self.item)
        if self.peek()[0] != "end":
            self.fail("'and' or the end of the formula")
        return Formula(self.text, root, tuple(dict.fromkeys(self.signals)))

    def conjunction(self, part):
        items = [part()]
        while self.at("and"):
            self.i += 1
            items.append(part())
        return items[0] if len(items) == 1 else And(tuple(items))

    def item(self):
        if self.at("always", "eventually"):
            return self.temporal()
        if self.at("min_interval"):
            return self.interval()
        if self.at("("):
            return self.parenthesised(lambda: self.conjunction(self.item))
        self.fail("always, eventually, min_interval or '(' (a bound must say when it holds: "
                  "always[a,b] ... or eventually[a,b] ...)")

    def parenthesised(self, inner):
        self.enter()
        self.take("(")
        node = inner()
        self.take(")", "')' or 'and'")
        self.depth -= 1
        return node

    def temporal(self):
        kind = self.peek()[1]
        self.i += 1
        a, b = 0.0, math.inf
        if self.at("["):
            self.i += 1
            a = self.window_number(allow_inf=False)
            self.take(",", "',' between the window's bounds")
            b_tok = self.peek()
            b = self.window_number(allow_inf=True)
            self.take("]", "']' closing the window")
            if b < a:
                raise ConfigError(f"{self.text!r}, column {b_tok[2]}: window end {b:g} is before its start {a:g}")
        self.enter()
        arg = self.operand()
        self.depth -= 1
        return Temporal(kind, a, b, arg)

    def window_number(self, *, allow_inf: bool) -> float:
        kind, val, _ = self.peek()
        if kind == "number" or (allow_inf and kind == "name" and val == "inf"):
            self.i += 1
            return float(val)
        self.fail("a window bound in s (a number >= 0" + (", or inf)" if allow_inf else ")"))

    def operand(self):
        """What a temporal operator applies to: another temporal, a bound, or a parenthesised formula."""
        if self.at("always", "eventually"):
            return self.temporal()
        if self.at("("):
            return self.attempt(self.bound, lambda: self.parenthesised(lambda: self.conjunction(self.operand)))
        return self.bound()

    def bound(self) -> Bound:
        left = self.expr()
        kind, op, _ = self.peek()
        if kind != "op" or op not in COMPARISONS:
            self.fail("an operator or a comparison (<=, <, >=, >)")
        self.i += 1
        return Bound(left, op, self.expr())

    def interval(self) -> MinInterval:
        self.i += 1
        self.take("(", "'(' after min_interval")
        if self.peek()[0] != "signal":
            self.fail("a signal (group/name or group/name[i]) in min_interval(...)")
        sig = self.signal()
        self.take(")", "')' closing min_interval(...)")
        kind, op, col = self.peek()
        if op not in (">=", ">") or kind != "op":
            self.fail("'>=' or '>' after min_interval(...) (a lower bound on the time between events)")
        self.i += 1
        start = self.peek()
        n_signals = len(self.signals)
        rhs = self.expr()
        if len(self.signals) > n_signals or _uses_time(rhs):
            self.fail("a constant (numbers only) as the bound of min_interval(...)", start)
        with np.errstate(all="ignore"):
            value = float(_value(rhs, None, 0, 1))
        return MinInterval(sig, op, value)

    # -- expressions
    def expr(self):
        self.enter()
        node = self.term()
        while self.at("+", "-"):
            op = self.peek()[1]
            self.i += 1
            node = BinOp(op, node, self.term())
        self.depth -= 1
        return node

    def term(self):
        node = self.unary()
        while self.at("*", "/"):
            op = self.peek()[1]
            self.i += 1
            node = BinOp(op, node, self.unary())
        return node

    def unary(self):
        if self.at("-"):
            self.i += 1
            self.enter()
            node = Neg(self.unary())
            self.depth -= 1
            return node
        return self.atom()

    def atom(self):
        kind, val, col = self.peek()
        if kind == "number":
            self.i += 1
            return Num(float(val))
        if kind == "signal":
            return self.signal()
        if kind == "op" and val == "|":
            self.i += 1
            node = self.expr()
            self.take("|", "'|' closing |...|")
            return Call("abs", (node,))
        if kind == "op" and val == "(":
            return self.parenthesised(self.expr)
        if kind == "name" and val == "t":
            self.i += 1
            return Time()
        if kind == "name" and val == "pi":
            self.i += 1
            return Num(math.pi)
        if kind == "name" and val in FUNCTIONS:
            return self.call()
        if kind == "name":
            raise ConfigError(f"{self.text!r}, column {col}: unknown name {val!r}; expected a signal (group/name, "
                              f"groups {', '.join(GROUPS)}), t, pi, a number or a function "
                              f"({', '.join(FUNCTIONS)})")
        self.fail("a number, a signal (group/name), t, |...|, a function or '('")

    def call(self) -> Call:
        fn = self.peek()[1]
        self.i += 1
        self.take("(", f"'(' after {fn}")
        args = [self.expr()]
        if fn in ("min", "max"):
            self.take(",", f"',' and a second argument of {fn}(...)")
            args.append(self.expr())
            while self.at(","):
                self.i += 1
                args.append(self.expr())
        self.take(")", f"')' closing {fn}(...)")
        return Call(fn, tuple(args))

    def signal(self) -> Signal:
        _, val, col = self.peek()
        self.i += 1
        group, name = val.split("/", 1)
        index = []
        if self.at("[") and self.peek()[2] == col + len(val):
            self.i += 1
            while True:
                kind, num, _ = self.peek()
                if kind != "number" or not num.isdigit():
                    self.fail(f"a column index (0, 1, ...) of {val}")
                index.append(int(num))
                self.i += 1
                if not self.at(","):
                    break
                self.i += 1
            self.take("]", f"']' closing the index of {val}")
        sig = Signal(group, name, tuple(index), col)
        self.signals.append(sig.text)
        return sig


@functools.lru_cache(maxsize=1024)
def parse(text: str) -> Formula:
    """The formula parsed; ConfigError naming the column and what was expected there."""
    if not isinstance(text, str) or not text.strip():
        raise ConfigError(f"a requirement formula must be non-empty text, got {text!r}")
    if len(text) > MAX_LENGTH:
        raise ConfigError(f"a formula of {len(text)} characters: at most {MAX_LENGTH}")
    return _Parser(text).requirement()


def _uses_time(node) -> bool:
    if isinstance(node, Time):
        return True
    if isinstance(node, Neg):
        return _uses_time(node.arg)
    if isinstance(node, BinOp):
        return _uses_time(node.left) or _uses_time(node.right)
    if isinstance(node, Call):
        return any(_uses_time(a) for a in node.args)
    return False


# ---------------------------------------------------------------- requirements and their outcome

@dataclass(frozen=True)
class Requirement:
    """A named property of a run: formula (the grammar above), the unit of its margin, and its source (the
    theorem or equation it comes from, or where a stated bound comes from). Parsed when made: ConfigError naming the
    requirement and the column."""

    name: str
    formula: str
    unit: str
    source: str
    parsed: Formula = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        try:
            object.__setattr__(self, "parsed", parse(self.formula))
        except ConfigError as e:
            raise ConfigError(f"requirement {self.name}: {e}") from None


@dataclass(frozen=True)
class Outcome:
    """A requirement judged on a run: margin in the requirement's unit (robustness; negative: violated; +-inf for
    an empty window or a non-finite sample), first_violation_s (None when it holds) and passed."""

    name: str
    margin: float
    unit: str
    first_violation_s: float | None
    passed: bool

    def as_dict(self) -> dict:
        """{'margin', 'unit', 'first_violation_s', 'pass'} (for metrics.json)."""
        return {"margin": self.margin, "unit": self.unit, "first_violation_s": self.first_violation_s,
                "pass": self.passed}


def evaluate(requirement: Requirement, ts: dict, meta: dict | None = None) -> Outcome:
    """Judge the requirement on a run's timeseries ts (runner.Recorder.arrays() or results.load_timeseries; 't' (n,),
    groups (n, k), 'sig/<name>' (n, ...)) with meta naming each group's columns (results.signal_meta, or the 'meta'
    of timeseries.npz). ConfigError for a run without samples or a signal it lacks (naming the available ones)."""
    t = np.asarray(ts.get("t", ()), dtype=float)
    if t.ndim != 1 or t.size == 0:
        raise ConfigError(f"requirement {requirement.name}: the run has no samples to judge")
    if t.size > 1 and not np.all(np.diff(t) > 0):
        raise ConfigError(f"requirement {requirement.name}: the run's times t are not increasing")
    try:
        run = _Run(t, {s: _resolve(s, ts, meta or {}) for s in _signals(requirement.parsed.root)})
    except ConfigError as e:
        raise ConfigError(f"requirement {requirement.name}: {requirement.formula!r}, {e}") from None
    with np.errstate(all="ignore"):
        rho, sat = run.judge(requirement.parsed.root, 0, 1)
        margin, passed = float(rho[0]), bool(sat[0])
        first = None if passed else run.first_violation(requirement.parsed.root, 0)
    return Outcome(requirement.name, margin, requirement.unit, first, passed)


def available_signals(ts: dict, meta: dict | None = None) -> list[str]:
    """The signals a formula can read in ts: 't', 'x/NAME'..., 'sig/NAME' or 'sig/NAME[0..k-1]'."""
    meta = meta or {}
    out = ["t"] if "t" in ts else []
    for group in GROUPS[:-1]:
        if group in ts:
            out += [f"{group}/{n}" for n in _names(group, ts, meta)]
    for key in sorted(k for k in ts if k.startswith("sig/")):
        shape = np.shape(ts[key])[1:]
        out.append(key + "".join(f"[0..{k - 1}]" for k in shape))
    return out


def bound_traces(requirement: Requirement, ts: dict, meta: dict | None = None) -> list[dict]:
    """What a figure draws of a judged run: each bound of the formula as {'text': 'lhs <= rhs', 't' (n,) s,
    'value' (n,) its left side, 'bound' (n,) its right side, 'window': (a, b) s of the temporal operators over it
    (the outermost's; None: none)}, in the requirement's unit. min_interval items are left out."""
    t = np.asarray(ts["t"], dtype=float)
    run = _Run(t, {s: _resolve(s, ts, meta or {}) for s in _signals(requirement.parsed.root)})
    out = []

    def walk(node, window):
        if isinstance(node, Bound):
            with np.errstate(all="ignore"):
                left, right = (np.broadcast_to(np.asarray(_value(side, run, 0, t.size), dtype=float), t.shape)
                               for side in (node.left, node.right))
            out.append({"text": f"{_text(node.left)} {node.op} {_text(node.right)}", "t": t, "value": left,
                        "bound": right, "op": node.op, "window": window})
        elif isinstance(node, And):
            for item in node.items:
                walk(item, window)
        elif isinstance(node, Temporal):
            walk(node.arg, window or (node.a, node.b))

    walk(requirement.parsed.root, None)
    return out


def _text(node) -> str:
    """An expression written back in the grammar (for labels)."""
    if isinstance(node, Num):
        return f"{node.value:.6g}"
    if isinstance(node, Time):
        return "t"
    if isinstance(node, Signal):
        return node.text
    if isinstance(node, Neg):
        return f"-{_text(node.arg)}"
    if isinstance(node, BinOp):
        return f"({_text(node.left)} {node.op} {_text(node.right)})"
    if node.fn == "abs" and len(node.args) == 1:
        return f"|{_text(node.args[0])}|"
    return f"{node.fn}({', '.join(_text(a) for a in node.args)})"


# ---------------------------------------------------------------- evaluation

def _signals(node) -> list[Signal]:
    if isinstance(node, Signal):
        return [node]
    if isinstance(node, MinInterval):
        return [node.signal]
    children = {Neg: lambda n: (n.arg,), BinOp: lambda n: (n.left, n.right), Call: lambda n: n.args,
                Bound: lambda n: (n.left, n.right), And: lambda n: n.items, Temporal: lambda n: (n.arg,)}
    get = children.get(type(node))
    return [s for c in get(node) for s in _signals(c)] if get else []


def _names(group: str, ts: dict, meta: dict) -> list[str]:
    names = (meta.get(group) or {}).get("names") if isinstance(meta.get(group), dict) else None
    if names is None and group == "pose":
        names = ("px", "py", "pz", "qw", "qx", "qy", "qz")
    return list(names or ())


def _resolve(sig: Signal, ts: dict, meta: dict) -> np.ndarray:
    """The (n,) float column a signal names; ConfigError naming what is available."""
    where = f"column {sig.col}: "
    if sig.group != "sig":
        if sig.group not in ts:
            raise ConfigError(f"{where}unknown signal {sig.text}: the run has no group {sig.group} "
                              f"(signals: {', '.join(available_signals(ts, meta))})")
        names = _names(sig.group, ts, meta)
        if sig.name not in names:
            raise ConfigError(f"{where}unknown signal {sig.text}: group {sig.group} has "
                              f"{', '.join(names) if names else 'no named columns'}")
        if sig.index:
            raise ConfigError(f"{where}{sig.group}/{sig.name} is one column: it takes no index")
        a = np.asarray(ts[sig.group], dtype=float)
        if a.ndim != 2 or a.shape[1] != len(names):
            raise ConfigError(f"{where}{sig.text}: group {sig.group} has {len(names)} names but an array of "
                              f"shape {a.shape}")
        return a[:, names.index(sig.name)]
    key = f"sig/{sig.name}"
    if key not in ts:
        have = [s for s in available_signals(ts, meta) if s.startswith("sig/")]
        raise ConfigError(f"{where}unknown signal {sig.text}: the scheme records "
                          f"{', '.join(have) if have else 'no signals'}")
    a = np.asarray(ts[key])
    shape = a.shape[1:]
    if len(sig.index) != len(shape) or any(not 0 <= i < k for i, k in zip(sig.index, shape)):
        want = "no index" if not shape else "an index " + "".join(f"[0..{k - 1}]" for k in shape)
        raise ConfigError(f"{where}{sig.text}: the scheme's {key} has shape {shape}: it takes {want}")
    return a[(slice(None),) + sig.index].astype(float)


def _value(node, run: _Run | None, i0: int, i1: int):
    """An expression's value on samples i0..i1-1: an array (i1 - i0,) or a scalar."""
    if isinstance(node, Num):
        return node.value
    if isinstance(node, Time):
        return run.t[i0:i1]
    if isinstance(node, Signal):
        return run.columns[node][i0:i1]
    if isinstance(node, Neg):
        return -_value(node.arg, run, i0, i1)
    if isinstance(node, BinOp):
        a, b = _value(node.left, run, i0, i1), _value(node.right, run, i0, i1)
        return a + b if node.op == "+" else a - b if node.op == "-" else a * b if node.op == "*" else \
            np.divide(a, b)
    fn = FUNCTIONS[node.fn]
    values = [_value(a, run, i0, i1) for a in node.args]
    out = fn(values[0]) if len(values) == 1 else values[0]
    for v in values[1:]:
        out = fn(out, v)
    return out


class _Run:
    """The time base and resolved columns of one judged run."""

    def __init__(self, t: np.ndarray, columns: dict):
        self.t = t
        self.columns = columns
        n = t.size
        # window edges are matched to samples up to a millionth of a mean step (t is k * dt up to rounding)
        self.tol = 1e-6 * (t[-1] - t[0]) / (n - 1) if n > 1 else 0.0

    def window(self, node: Temporal, i0: int, i1: int) -> tuple[np.ndarray, np.ndarray]:
        """[lo, hi) sample ranges of the windows of samples i0..i1-1."""
        t = self.t[i0:i1]
        lo = np.searchsorted(self.t, t + node.a - self.tol, side="left")
        hi = (np.full(t.shape, self.t.size) if math.isinf(node.b)
              else np.searchsorted(self.t, t + node.b + self.tol, side="right"))
        return lo, np.maximum(hi, lo)

    def judge(self, node, i0: int, i1: int) -> tuple[np.ndarray, np.ndarray]:
        """(robustness, satisfied) of a formula at samples i0..i1-1, each (i1 - i0,)."""
        m = i1 - i0
        if isinstance(node, Bound):
            a, b = _value(node.left, self, i0, i1), _value(node.right, self, i0, i1)
            rho = np.broadcast_to(np.asarray(b - a if node.op in ("<=", "<") else a - b, dtype=float), (m,))
            rho = np.where(np.isnan(rho), -np.inf, rho)
            return rho, (rho > 0) if node.op in ("<", ">") else (rho >= 0)
        if isinstance(node, And):
            parts = [self.judge(item, i0, i1) for item in node.items]
            return (np.minimum.reduce([p[0] for p in parts]), np.logical_and.reduce([p[1] for p in parts]))
        if isinstance(node, Temporal):
            lo, hi = self.window(node, i0, i1)
            c0, c1 = int(lo[0]), int(hi[-1])
            if c1 <= c0:                                   # every window is past the run's end
                empty = node.kind == "always"
                return np.full(m, np.inf if empty else -np.inf), np.full(m, empty)
            rho, sat = self.judge(node.arg, c0, c1)
            if node.kind == "always":
                return _window_min(rho, lo - c0, hi - c0), _window_min(sat, lo - c0, hi - c0) > 0
            return -_window_min(-rho, lo - c0, hi - c0), -_window_min(-sat.astype(float), lo - c0, hi - c0) > 0
        if isinstance(node, MinInterval):
            margin, _ = self.interval(node)
            return np.full(m, margin), np.full(m, margin > 0 if node.op == ">" else margin >= 0)
        raise TypeError(f"not a formula node: {node!r}")

    def interval(self, node: MinInterval) -> tuple[float, float | None]:
        """(margin in s, time of the first violation or None) of min_interval(s) >= bound."""
        v = self.columns[node.signal]
        bad = ~np.isfinite(v)
        if bad.any():
            return -math.inf, float(self.t[np.argmax(bad)])
        times = self.t[v != 0]
        if times.size < 2:
            return math.inf, None
        gaps = np.diff(times)
        gaps[np.abs(gaps - node.bound) <= self.tol] = node.bound      # k dt up to rounding: equal to the bound
        short = gaps <= node.bound if node.op == ">" else gaps < node.bound
        return float(gaps.min() - node.bound), (float(times[1:][np.argmax(short)]) if short.any() else None)

    def first_violation(self, node, i: int) -> float | None:
        """The time at which a formula that fails at sample i is first seen violated (module docstring)."""
        if isinstance(node, Bound):
            return float(self.t[i])
        if isinstance(node, And):
            times = [self.first_violation(item, i) for item in node.items if not self.judge(item, i, i + 1)[1][0]]
            times = [x for x in times if x is not None]
            return min(times) if times else None
        if isinstance(node, MinInterval):
            return self.interval(node)[1]
        lo, hi = (int(v[0]) for v in self.window(node, i, i + 1))
        if node.kind == "eventually" or hi <= lo:
            return float(self.t[hi - 1] if hi > lo else self.t[-1])
        _, sat = self.judge(node.arg, lo, hi)
        return self.first_violation(node.arg, lo + int(np.argmin(sat)))


def _window_min(v: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """min(v[lo_j:hi_j]) for each j (+inf for an empty window); vectorised with a sparse table of minima over
    power-of-two spans (O(m log w) for m samples and the longest window w)."""
    v = np.asarray(v, dtype=float)
    width = hi - lo
    if lo.size == 1:
        return np.array([v[lo[0]:hi[0]].min() if width[0] > 0 else np.inf])
    out = np.full(lo.shape, np.inf)
    level, span = v, 1
    for k in range(int(width.max()).bit_length()):
        if k:
            level = np.minimum(level[:-span], level[span:])
            span *= 2
        pick = (width >= span) & (width < 2 * span)
        if pick.any():
            out[pick] = np.minimum(level[lo[pick]], level[hi[pick] - span])
    return out


# ---------------------------------------------------------------- building and judging a run's requirements

VERDICTS = ("pass", "fail", "diverged", "error")     # "error": an exception in a scheme or plant (runner)
_USER = re.compile(r"\s*(?P<name>[A-Za-z_][A-Za-z0-9_.\-]*)\s*(?:\[(?P<unit>[^\]=]*)\])?\s*=(?P<formula>.*)\Z", re.S)


def parse_require(text: str, source: str = "user") -> Requirement:
    """A requirement from 'NAME=FORMULA' or 'NAME[UNIT]=FORMULA' (`--require`); unit '-' when not given.
    ConfigError naming the requirement and the column of the formula."""
    m = _USER.match(text) if isinstance(text, str) else None
    if m is None:
        raise ConfigError(f"requirement {text!r}: expected NAME=FORMULA or NAME[UNIT]=FORMULA, e.g. "
                          "xerr[m]='always[10,40] |x/x - r/r_x| <= 0.05'")
    return Requirement(m["name"], m["formula"].strip(), (m["unit"] or "-").strip() or "-", source)


def within_limits(names, units, limits, source: str) -> tuple[Requirement, ...]:
    """'always lo <= u/NAME <= hi' for each input with finite limits (names, units: the plant's inputs; limits:
    [(lo, hi)] in input units, or None: no requirement). Margin in the input's unit."""
    out = []
    for name, unit, (lo, hi) in zip(names, units, limits or ()):
        parts = ([f"u/{name} >= {lo!r}"] if math.isfinite(lo) else []) + \
                ([f"u/{name} <= {hi!r}"] if math.isfinite(hi) else [])
        if parts:
            out.append(Requirement(f"input_{name}_within_limits", f"always ({' and '.join(parts)})", unit, source))
    return tuple(out)


def judge(requirements, ts: dict, meta: dict | None = None) -> dict:
    """{name: {'margin', 'unit', 'first_violation_s', 'pass', 'formula', 'source'}} of each requirement on a run.
    One over a signal the run lacks (a scheme's own signal that another scheme does not record) is not judged:
    margin and pass None, 'skipped' the reason."""
    out = {}
    for req in requirements:
        entry = {"formula": req.formula, "source": req.source}
        try:
            entry = {**evaluate(req, ts, meta).as_dict(), **entry}
        except ConfigError as e:
            entry = {"margin": None, "unit": req.unit, "first_violation_s": None, "pass": None, **entry,
                     "skipped": str(e)}
        out[req.name] = entry
    return out


def verdict(status: str, judged: dict) -> str:
    """'diverged' for a diverged run whatever its margins, else 'fail' when a judged requirement fails, else
    'pass' (a run with no judged requirement passes)."""
    if status == "diverged":
        return "diverged"
    if status == "error":
        return "error"
    return "fail" if any(e["pass"] is False for e in judged.values()) else "pass"

