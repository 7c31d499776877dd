"""`mjtestbed list`: the scenarios grouped by vehicle, one line each (name, plants, schemes, a short description),
or with `--long` each one's full description and source; then the abbreviations those use."""

from __future__ import annotations

import re

from mjtestbed import api
from mjtestbed.cli.options import add_command

SHORT = 72          # characters of a description on the one-line listing


def register(subparsers) -> None:
    p = add_command(subparsers, "list", help="scenarios by vehicle with plants, schemes and descriptions",
                    epilog="examples:\n  mjtestbed list\n  mjtestbed list --long | grep -A2 '^uuv-s2'")
    p.add_argument("--long", action="store_true", help="each scenario's full description and source")
    p.set_defaults(func=cmd_list)


def cmd_list(args) -> int:
    text, schemes, groups = [], [], {}
    for name in api.scenario_names():
        s = api.scenario(name)
        groups.setdefault(s.vehicle, []).append((name, s))
        text += [s.description, s.source]
        schemes += s.schemes
    every = [s for rows in groups.values() for _, s in rows]
    width = [max(len(w) for w in words) for words in ([s.name for s in every], ["|".join(s.plants) for s in every],
                                                       ["|".join(s.schemes) for s in every])]
    for vehicle, rows in groups.items():
        if args.long:
            _print_long(rows)
            continue
        print(f"{vehicle}:")
        for name, s in rows:
            print(f"  {name:<{width[0]}}  {'|'.join(s.plants):<{width[1]}}  {'|'.join(s.schemes):<{width[2]}}  "
                  f"{short_description(s.description)}")
        print()
    used = abbreviations_in(" ".join(text), api.abbreviations(), schemes)
    if used:
        print(("\n" if args.long else "") + "abbreviations:")
        for abbr, meaning in used.items():
            print(f"  {abbr:<10} {meaning}")
    return 0


def _print_long(rows) -> None:
    for name, s in rows:
        plants = "|".join(p + "".join(f" (or {a})" for a, target in api.PLANT_ALIASES.items()
                                      if target == p and a not in s.plants) for p in s.plants)
        print(f"{name:<18} [{s.vehicle}; plants: {plants}; schemes: {'|'.join(s.schemes)}]")
        print(f"{'':<18} {s.description}")
        print(f"{'':<18} source: {s.source}")


def short_description(text: str, limit: int = SHORT) -> str:
    """text without its bracketed prose notes (a bracket holding a word of four letters or more; a vector such as
    [25, 100, 1e-4] stays), cut at a word boundary to at most limit characters ("..." marks a cut)."""
    text = re.sub(r"\s*\[(?=[^\]]*[A-Za-z]{4})[^\]]*\]", "", text).strip()
    if len(text) <= limit:
        return text
    return text[:limit - 3].rsplit(" ", 1)[0].rstrip(",;:") + "..."


def abbreviations_in(text: str, table: dict[str, str], names=()) -> dict[str, str]:
    """The entries of table ({abbreviation: meaning}) whose key occurs as a word (hyphen-joined parts count) in
    the prose text, case-sensitively for a key with capitals (English "etc." is not ETC), or in one of names
    (scheme names such as fuzzy-ado-tsm) in any case."""

    def found(key: str, s: str, flags: int) -> bool:
        return re.search(rf"(?<![A-Za-z0-9]){re.escape(key)}(?![A-Za-z0-9])", s, flags=flags) is not None

    joined = " ".join(names)
    return {k: v for k, v in table.items()
            if found(k, text, 0 if k.isupper() or not k.isalpha() else re.IGNORECASE)
            or found(k, joined, re.IGNORECASE)}
