"""Checks shared by the tests of printed and written tables: every cell holding a number has a unit, either in its
column's header ('survival [%]'), in a 'unit' column of its row, or in the cell itself ('0.3 m', '60 %')."""

from __future__ import annotations

import re

NUMBER = re.compile(r"^[-+]?(\d|\.\d|inf\b|nan\b)")
HEADER_UNIT = re.compile(r"\[[^\]]+\]")
CELL_UNIT = re.compile(r"\d\s*(%|[A-Za-z(][A-Za-z0-9/^() ]*$)")


def markdown_tables(md: str) -> list[tuple[list[str], list[list[str]]]]:
    """[(header, rows)] of the pipe tables in a markdown text (an escaped \\| stays in its cell)."""
    tables, block = [], []
    for line in md.splitlines() + [""]:
        if line.startswith("|"):
            block.append([c.strip().replace("\\|", "|") for c in re.split(r"(?<!\\)\|", line.strip()[1:-1])])
        elif block:
            tables.append((block[0], [r for r in block[1:] if not all(set(c) <= set("-: ") for c in r)]))
            block = []
    return tables


def html_tables(text: str) -> list[tuple[list[str], list[list[str]]]]:
    """[(header, rows)] of the innermost <table>s of an HTML text (those holding no table), cells as plain text."""
    import html

    def cells(row: str) -> list[str]:
        return [html.unescape(re.sub(r"<[^>]+>", "", c)).strip()
                for c in re.findall(r"<t[hd]>(.*?)</t[hd]>", row, flags=re.S)]

    found = []
    for table in re.findall(r"<table>((?:(?!<table>).)*?)</table>", text, flags=re.S):
        rows = [cells(r) for r in re.findall(r"<tr>(.*?)</tr>", table, flags=re.S)]
        if rows:
            found.append((rows[0], rows[1:]))
    return found


def unitless_cells(header: list[str], rows: list[list[str]], exempt=()) -> list[tuple[str, str]]:
    """(column, cell) of every numeric cell without a unit; columns named in exempt are skipped."""
    unit_col = header.index("unit") if "unit" in header else None
    bad = []
    for row in rows:
        for h, cell in zip(header, row):
            if h in exempt or h == "unit" or not NUMBER.match(cell):
                continue
            if not (HEADER_UNIT.search(h) or (unit_col is not None and row[unit_col] not in ("", "-"))
                    or CELL_UNIT.search(cell)):
                bad.append((h, cell))
    return bad


def printed_cells_without_unit(text: str) -> list[str]:
    """Rows of `run`'s printed metric tables (blocks headed tracking, estimation, standard, events) whose numbers
    have no unit: a 'unit' column in the header needs a unit word second in each row, otherwise every header
    column needs its [unit]."""
    bad = []
    for block in text.split("\n\n"):
        head, *rows = block.splitlines() or [""]
        if not head.split() or head.split()[0] not in ("tracking", "estimation", "standard", "events"):
            continue
        for row in rows:
            words = row.split()
            if "unit" in head.split():
                if len(words) < 2 or NUMBER.match(words[1]):
                    bad.append(row)
            elif len(HEADER_UNIT.findall(head)) < sum(bool(NUMBER.match(w)) for w in words):
                bad.append(row)
    return bad
