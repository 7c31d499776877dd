"""The reports of `mjtestbed reproduce`: reproduce.json, report.md and a self-contained report.html (figures inline
as base64 PNG), all rendered from the same reproduce.json object and the registered holes."""

from __future__ import annotations

import base64
import html
from pathlib import Path

from mjtestbed.experiments import readings, registry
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
HEADER = ("#", "setup", "scheme", "reading", "plant", "status", "ours vs paper", "ours/paper", "verdict")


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


def table(entry: dict) -> list[list[str]]:
    """The result table's rows (plain-text cells, HEADER's columns) of one paper's reproduce.json entry."""
    out = []
    for i, r in enumerate(entry["rows"]):
        ours = {k: v for k, v in r["metrics"].items() if k not in ("simulated_s", "wall_time_s")}
        keys = list(ours) + [k for k in r["paper_values"] if k not in ours]
        paper = r["paper_values"]
        vs = "; ".join(f"{k} {_fmt(ours.get(k))}" + (f" vs {_fmt(paper[k])}" if k in paper else "") for k in keys)
        ratio = "; ".join(f"{k} {_fmt(v)}" for k, v in r["ratio"].items() if v is not None)
        status = r["reason"] or r["status"]
        verdict = r["verdict"] + (f"; {r['baseline']['text']}" if r.get("baseline") else "")
        out.append([str(i), r["setup"], str(r["options"].get("scheme", "")), r["reading"], r["plant"], status,
                    vs or "-", ratio or "-", verdict])
    return out


def _evidence(f: dict) -> str:
    if f.get("falsify"):                       # a search (reproduce --falsify): its directory and counterexample
        return f"counterexample {f['counterexample']}" if f.get("counterexample") else f"search {f['falsify']}"
    n = len(f["evidence"])
    return f"row{'s' if n > 1 else ''} " + ", ".join(map(str, f["evidence"])) if n else "no rows"


def markdown(doc: dict) -> str:
    lines = ["# Reproduction report", "", "Each paper's setups under each reading of its text, on every plant that "
             "serves them (`mjtestbed reproduce`). " + VERDICTS, ""]
    for paper, entry in doc["papers"].items():
        lines += [f"## {paper}", "", entry["citation"], "", "### Readings", "", readings_markdown(paper), "",
                  "### Results", "", "| " + " | ".join(HEADER) + " |", "|" + "---|" * len(HEADER)]
        lines += ["| " + " | ".join(c.replace("|", "\\|").replace("\n", " ") for c in cells) + " |"
                  for cells in table(entry)]
        lines += ["", "### Findings", ""]
        lines += [f"{i + 1}. {f['claim']} ({_evidence(f)})" for i, f in enumerate(entry["findings"])] or ["(none)"]
        lines.append("")
        if entry.get("envelope"):
            lines += ["### Envelope", ""] + attachment_markdown(entry["envelope"], entry["envelope"]["dir"])
    return "\n".join(lines)


def _figures(entry: dict, out: Path) -> list[str]:
    figs = []
    for i, r in enumerate(entry["rows"]):
        png = out / r["run_dir"] / "tracking.png"
        if r["run_dir"] and png.is_file():
            figs.append(_inline(png, f"row {i}: {r['setup']}, {r['reading']}, {r['plant']}: {r['verdict']}"))
    return figs


def _inline(png: Path, caption: str) -> str:
    data = base64.b64encode(png.read_bytes()).decode("ascii")
    caption = html.escape(caption)
    return f'<figure><img alt="{caption}" src="data:image/png;base64,{data}"><figcaption>{caption}</figcaption></figure>'


def html_report(doc: dict, out: Path) -> str:
    e = html.escape
    parts = ["<!DOCTYPE html><html><head><meta charset='utf-8'><title>Reproduction report</title><style>"
             "body{font-family:sans-serif;max-width:1400px;margin:auto;padding:1em}table{border-collapse:collapse;"
             "font-size:13px}td,th{border:1px solid #ccc;padding:3px 6px;vertical-align:top}"
             "img{max-width:100%}figure{margin:1em 0}</style></head><body>",
             "<h1>Reproduction report</h1>", f"<p>{e(VERDICTS)}</p>"]
    for paper, entry in doc["papers"].items():
        parts += [f"<h2>{e(paper)}</h2>", f"<p>{e(entry['citation'])}</p>", "<h3>Readings</h3><ul>"]
        for hole, rs in hole_items(paper):
            parts.append(f"<li><b>{e(hole.name)}</b>: {e(hole.question)} Default <code>{e(hole.default)}</code>; "
                         f"decided by: {e(hole.decided_by)}<ul>")
            for r, default, sets in rs:
                opts = " ".join(f"<code>--set {e(s)}</code>" for s in sets) or "(no options)"
                parts.append(f"<li><code>{e(r.name)}</code>{' (default)' if default else ''}: {opts}. "
                             f"{e(r.equation)}: {e(_quoted(r.quote))} {e(r.argument)}</li>")
            parts.append("</ul></li>")
        parts += ["</ul><h3>Results</h3><table><tr>" + "".join(f"<th>{e(h)}</th>" for h in HEADER) + "</tr>"]
        parts += ["<tr>" + "".join(f"<td>{e(c)}</td>" for c in cells) + "</tr>" for cells in table(entry)]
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
    """reproduce.json, report.md and report.html into out, each written atomically."""
    from mjtestbed.experiments.results import write_json, write_text

    write_json(out / "reproduce.json", doc)
    write_text(out / "report.md", markdown(doc))
    write_text(out / "report.html", html_report(doc, out))
