"""The reports of `mjtestbed reproduce`: reproduce.json, report.md and a self-contained report.html (figures inline
in base64), all rendered from the same reproduce.json object and the registered holes."""

from __future__ import annotations

import base64
import html
import math
import textwrap
from pathlib import Path

from mjtestbed.experiments import readings, registry
from mjtestbed.studies.draws import rate_text
from mjtestbed.studies.envelope import attachment_markdown

VERDICTS = ("Verdict per row: `diverges (t=...)` when the run stopped before its end; otherwise by the worst factor "
            "max(r, 1/r) of r = ours/paper over the figures the paper prints: `within 2x`, `within 10x`, "
            "`not reproduced`; `no paper figure` when the paper prints none for the row; `error` when the run raised. "
            "A row with random draws (sensor noise, random initial weights, a drawn model perturbation) runs on "
            "20 seeds: its verdict is its worst draw's (a row meets a class only if every draw does), followed by "
            "the count of each class and the pass rate of the vehicle's requirements with its 95 % Wilson "
            "interval; its figures are medians over the finished draws. A row of the paper's scheme also gives "
            "the pass rate of the vehicle's strongest baseline on the same setup and seeds, under the same "
            "requirements.")
HEADER = ("#", "setup", "scheme", "reading", "plant", "status", "figures: ours, paper [unit], ours/paper", "verdict")
SUMMARY = ("setup", "plant", "verdict", "deciding figure", "unit", "ours", "paper", "ours/paper [1]",
           "requirements over the seeds")
RATIOS = "ratios-{paper}.png"           # the ours/paper figure of a paper, next to the report (its suffix: the format)


def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:.3g}"
    return "-" if v is None else str(v)


def hole_items(paper: str) -> list[tuple[readings.Hole, list[tuple[readings.Reading, bool, list[str]]]]]:
    """[(hole, [(reading, is default, its --set strings)])] of the paper (empty when it has no holes)."""
    if not registry.has_holes(paper):
        return []
    return [(h, [(r, r.name == h.default, readings.as_overrides(r.options)) for r in h.readings])
            for h in registry.holes(paper).values()]


def _quoted(text: str) -> str:
    return text if text.startswith(('"', "\u201c")) else f'"{text}"'


def readings_markdown(paper: str) -> str:
    """The paper's holes and readings as a Markdown list (also what `mjtestbed readings` prints)."""
    lines = []
    items = hole_items(paper)
    for hole, rs in items:
        lines.append(f"- **{hole.name}**: {hole.question} Default `{hole.default}`; decided by: {hole.decided_by}")
        for r, default, sets in rs:
            opts = " ".join(f"`--set {s}`" for s in sets) or "(no options: the setup as registered)"
            lines.append(f"  - `{r.name}`{' (default)' if default else ''}: {opts}. {r.equation}: {_quoted(r.quote)} "
                         f"{r.argument}")
    if not items:
        lines.append("(no holes registered)")
    return "\n".join(lines)


def papers_readings_markdown(paper: str | None = None) -> str:
    """`mjtestbed readings [PAPER]`: per paper (the one given, else every paper with holes) a section with its
    citation and readings_markdown; "" when no paper has readings. ConfigError names the known papers."""
    papers = [paper] if paper else [p for p in registry.papers() if registry.has_holes(p)]
    texts = []
    for p in papers:
        registry.holes(p)                         # ConfigError naming the known papers
        cite = registry.reproduction(p).citation if p in registry.plan_papers() else ""
        texts.append(f"## {p}\n\n" + (f"{cite}\n\n" if cite else "") + readings_markdown(p))
    return "\n\n".join(texts)


def _unit(paper: str, key: str) -> str:
    return registry.reproduction(paper).figure_unit(key) if paper in registry.plan_papers() else "?"


def figure_rows(paper: str, r: dict) -> list[tuple[str, str, str, str, str]]:
    """(figure, unit, ours, paper, ours/paper) of one reproduce.json row, the compared figures first, then ours
    without a paper value; numbers as text ('-' where missing)."""
    ours = {k: v for k, v in r["metrics"].items() if k not in ("simulated_s", "wall_time_s")}
    pv = r["paper_values"]
    keys = [k for k in ours if k in pv] + [k for k in pv if k not in ours] + [k for k in ours if k not in pv]
    return [(k, _unit(paper, k), _fmt(ours.get(k)), _fmt(pv.get(k)), _fmt(r["ratio"].get(k))) for k in keys]


def _figures_text(rows) -> str:
    """One line per figure: 'name: ours vs paper unit (ours/paper r)'."""
    return "\n".join(f"{k}: {o}" + (f" vs {p}" if p != "-" else "") + f" {u}" + (f" (x{q})" if q != "-" else "")
                      for k, u, o, p, q in rows) or "-"


def table(entry: dict, paper: str = "") -> list[list[str]]:
    """The result table's rows (plain-text cells, HEADER's columns) of one paper's reproduce.json entry; the
    figures cell has one line per figure (figure_rows)."""
    out = []
    for i, r in enumerate(entry["rows"]):
        status = r["reason"] or r["status"]
        verdict = r["verdict"] + (f"; {r['baseline']['text']}" if r.get("baseline") else "")
        out.append([str(i), r["setup"], str(r["options"].get("scheme", "")), r["reading"], r["plant"], status,
                    _figures_text(figure_rows(paper, r)), verdict])
    return out


def deciding_figure(r: dict) -> str | None:
    """The compared figure with the worst factor max(q, 1/q) of q = ours/paper (the one that set a within-2x,
    within-10x or not-reproduced verdict); None where no figure decided it (diverges, error, no paper figure)."""
    from mjtestbed.studies.reproduce import _factor

    if r["class"].split(" (")[0] not in ("within 2x", "within 10x", "not reproduced"):
        return None
    pv = {k: v for k, v in r["paper_values"].items() if isinstance(v, (int, float))}
    return max(pv, key=lambda k: _factor(r["metrics"].get(k), pv[k]), default=None)


def summary(entry: dict, paper: str = "") -> list[list[str]]:
    """One row (SUMMARY's columns) per paper setup: its first row under the default reading (else its first row):
    verdict, the figure that decided it with ours, paper, ratio and unit, and the requirements' pass rate over the
    seeds with its 95 % Wilson interval."""
    first: dict[str, dict] = {}
    for r in entry["rows"]:
        if r["setup"] not in first or (r["reading"] == "default" and first[r["setup"]]["reading"] != "default"):
            first[r["setup"]] = r
    out = []
    for setup, r in first.items():
        k = deciding_figure(r)
        fig = ([k, _unit(paper, k), _fmt(r["metrics"].get(k)), _fmt(r["paper_values"].get(k)),
                _fmt(r["ratio"].get(k))] if k else ["-"] * 5)
        out.append([setup, r["plant"], r["class"]] + fig + [rate_text(r)])
    return out


def ratio_figure(paper: str, entry: dict, out: Path) -> str | None:
    """RATIOS: ours/paper of every compared figure of every row on a log axis, the 2x and 10x bands shaded; the
    file name, or None when no row has a ratio."""
    from mjtestbed.render.plots import WIDTH_IN, plt, save_figure

    keys = list(dict.fromkeys(k for r in entry["rows"] for k, q in r["ratio"].items() if q))
    if not keys:
        return None
    fig, ax = plt.subplots(figsize=(WIDTH_IN, 2.2 + 0.22 * len(keys)))
    ax.axvspan(0.1, 10, color="0.92", lw=0, label="within 10x")
    ax.axvspan(0.5, 2, color="#cfe8cf", lw=0, label="within 2x")
    ax.axvline(1.0, color="0.4", lw=0.8)
    for j, k in enumerate(keys):
        q = [r["ratio"][k] for r in entry["rows"] if (r["ratio"].get(k) or 0) > 0]
        ax.plot(q, [j] * len(q), "o", ms=4, color="C0", alpha=0.5, mec="none",
                label="a row's ours/paper" if j == 0 else None)
    ax.set_xscale("log")
    labels = [k if k.endswith((f"({_unit(paper, k)})", "%")) else f"{k} [{_unit(paper, k)}]" for k in keys]
    ax.set_yticks(range(len(keys)), labels, fontsize=8)
    ax.set_ylabel("compared figure [its unit]")
    ax.set_ylim(len(keys) - 0.5, -0.5)
    ax.set_xlabel("ours / paper [1] (log scale)")
    schemes = ", ".join(dict.fromkeys(r["options"]["scheme"] for r in entry["rows"] if r["options"].get("scheme")))
    ax.set_title(textwrap.fill(f"{paper} / {schemes}: ours/paper of every compared figure, {len(entry['rows'])} "
                               "rows", 90), fontsize=9)
    ax.legend(fontsize=8, loc="best")
    return save_figure(fig, out / RATIOS.format(paper=paper)).name


def _evidence(f: dict) -> str:
    if f.get("falsify"):                       # a search (reproduce --falsify): its directory and counterexample
        return f"counterexample {f['counterexample']}" if f.get("counterexample") else f"search {f['falsify']}"
    n = len(f["evidence"])
    return f"row{'s' if n > 1 else ''} " + ", ".join(map(str, f["evidence"])) if n else "no rows"


def markdown(doc: dict, ratios: dict | None = None) -> str:
    """report.md; ratios: {paper: its RATIOS file name, or None}."""
    lines = ["# Reproduction report", "", "Each paper's setups under each reading of its text, on every plant that "
             "serves them (`mjtestbed reproduce`). " + VERDICTS, ""]
    for paper, entry in doc["papers"].items():
        lines += [f"## {paper}", "", entry["citation"], "", "### Summary", "",
                  _md_table(SUMMARY, summary(entry, paper))]
        if (ratios or {}).get(paper):
            lines += ["", f"![ours/paper of every compared figure]({ratios[paper]})"]
        lines += ["", "### Readings", "", readings_markdown(paper), "", "### Results", "",
                  _md_table(HEADER, table(entry, paper))]
        lines += ["", "### Findings", ""]
        lines += [f"{i + 1}. {f['claim']} ({_evidence(f)})" for i, f in enumerate(entry["findings"])] or ["(none)"]
        lines.append("")
        if entry.get("envelope"):
            lines += ["### Envelope", ""] + attachment_markdown(entry["envelope"], entry["envelope"]["dir"])
    return "\n".join(lines)


def _md_table(head, rows) -> str:
    """A pipe table; a cell's lines are joined by <br>."""
    def cell(c: str) -> str:
        return c.replace("|", "\\|").replace("\n", "<br>")

    return "\n".join(["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
                     + ["| " + " | ".join(cell(c) for c in cells) + " |" for cells in rows])


def _figures(entry: dict, out: Path) -> list[str]:
    figs = []
    for i, r in enumerate(entry["rows"]):
        found = [p for p in (out / r["run_dir"] / f"tracking.{f}" for f in _MIME) if r["run_dir"] and p.is_file()]
        if found:
            figs.append(_inline(found[0], f"row {i}: {r['setup']}, {r['reading']}, {r['plant']}: {r['verdict']}"))
    return figs


_MIME = {"png": "image/png", "svg": "image/svg+xml", "pdf": "application/pdf"}     # the figure formats


def _inline(path: Path, caption: str) -> str:
    """A figure inline: an image (PNG, SVG) or an embedded PDF, with its caption."""
    mime = _MIME[path.suffix[1:]]
    src = f"data:{mime};base64,{base64.b64encode(path.read_bytes()).decode('ascii')}"
    caption = html.escape(caption)
    shown = (f'<embed type="{mime}" src="{src}" width="100%" height="600">' if mime == _MIME["pdf"]
             else f'<img alt="{caption}" src="{src}">')
    return f"<figure>{shown}<figcaption>{caption}</figcaption></figure>"


def html_report(doc: dict, out: Path, ratios: dict | None = None) -> str:
    """report.html with the figures inline; ratios as for markdown."""
    e = html.escape
    parts = ["<!DOCTYPE html><html><head><meta charset='utf-8'><title>Reproduction report</title><style>"
             "body{font-family:sans-serif;max-width:1400px;margin:auto;padding:1em}table{border-collapse:collapse;"
             "font-size:13px}td,th{border:1px solid #ccc;padding:3px 6px;vertical-align:top}"
             "img{max-width:100%}figure{margin:1em 0}</style></head><body>",
             "<h1>Reproduction report</h1>", f"<p>{e(VERDICTS)}</p>"]
    for paper, entry in doc["papers"].items():
        parts += [f"<h2>{e(paper)}</h2>", f"<p>{e(entry['citation'])}</p>", "<h3>Summary</h3><table><tr>"
                  + "".join(f"<th>{e(h)}</th>" for h in SUMMARY) + "</tr>"]
        parts += ["<tr>" + "".join(f"<td>{e(c)}</td>" for c in cells) + "</tr>" for cells in summary(entry, paper)]
        parts.append("</table>")
        if (ratios or {}).get(paper):
            parts.append(_inline(out / ratios[paper], f"{paper}: ours/paper of every compared figure"))
        parts.append("<h3>Readings</h3><ul>")
        for hole, rs in hole_items(paper):
            parts.append(f"<li><b>{e(hole.name)}</b>: {e(hole.question)} Default <code>{e(hole.default)}</code>; "
                         f"decided by: {e(hole.decided_by)}<ul>")
            for r, default, sets in rs:
                opts = " ".join(f"<code>--set {e(s)}</code>" for s in sets) or "(no options)"
                parts.append(f"<li><code>{e(r.name)}</code>{' (default)' if default else ''}: {opts}. "
                             f"{e(r.equation)}: {e(_quoted(r.quote))} {e(r.argument)}</li>")
            parts.append("</ul></li>")
        parts += ["</ul><h3>Results</h3><table><tr>" + "".join(f"<th>{e(h)}</th>" for h in HEADER) + "</tr>"]
        for r, cells in zip(entry["rows"], table(entry, paper)):
            nested = ("<table><tr><th>figure</th><th>unit</th><th>ours</th><th>paper</th><th>ours/paper [1]</th></tr>"
                      + "".join("<tr>" + "".join(f"<td>{e(c)}</td>" for c in f) + "</tr>"
                                for f in figure_rows(paper, r)) + "</table>")
            parts.append("<tr>" + "".join(f"<td>{nested if j == 6 else e(c)}</td>" for j, c in enumerate(cells))
                         + "</tr>")
        parts += ["</table><h3>Findings</h3><ol>"]
        parts += [f"<li>{e(f['claim'])} ({e(_evidence(f))})</li>" for f in entry["findings"]]
        parts += ["</ol>"] + _figures(entry, out)
        if entry.get("envelope"):
            att = entry["envelope"]
            parts += ["<h3>Envelope</h3>", f"<pre>{e(chr(10).join(attachment_markdown(att)))}</pre>"]
            parts += [_inline(out / att["dir"] / f, f"{att['scenario']}: {f}") for f in att["figures"]
                      if (out / att["dir"] / f).is_file()]
    return "\n".join(parts + ["</body></html>"]) + "\n"


def write_reports(doc: dict, out: Path) -> None:
    """reproduce.json, report.md, report.html and each paper's RATIOS figure into out, each written atomically."""
    from mjtestbed.experiments.results import write_json, write_text

    ratios = {paper: ratio_figure(paper, entry, out) for paper, entry in doc["papers"].items()}
    write_json(out / "reproduce.json", doc)
    write_text(out / "report.md", markdown(doc, ratios))
    write_text(out / "report.html", html_report(doc, out, ratios))


def rewrite_reports(out: Path) -> dict:
    """report.md, report.html and the RATIOS figures of out rebuilt from its reproduce.json alone (nothing runs;
    the row figures inline where out still holds the runs); returns the reproduce.json object."""
    import json

    from mjtestbed.errors import ConfigError

    path = Path(out) / "reproduce.json"
    if not path.is_file():
        raise ConfigError(f"--report-only: {path} does not exist; run `mjtestbed reproduce` into that --out first")
    doc = json.loads(path.read_text())
    write_reports(doc, Path(out))
    return doc
