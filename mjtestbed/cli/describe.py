"""`mjtestbed describe VEHICLE`: what a vehicle's schemes and plants exchange, without running anything."""

from __future__ import annotations

import textwrap

from mjtestbed import api
from mjtestbed.cli.options import add_command

_GROUPS = (("states", "states x"), ("outputs", "outputs y (what a scheme measures)"),
           ("inputs", "inputs u (what a scheme returns)"), ("references", "references r(t) (what a scheme is handed)"),
           ("disturbances", "disturbances d(t) (what the plant applies)"))


def register(subparsers) -> None:
    d = add_command(subparsers, "describe", help="show a vehicle's states, outputs, inputs, references, standard "
                    "signals and nominal model (builds and runs nothing)",
                    epilog="""examples:
  mjtestbed describe quadrotor
  mjtestbed describe uuv""")
    d.add_argument("vehicle", metavar="VEHICLE", help="a vehicle's name (`mjtestbed list` shows them)")
    d.set_defaults(func=cmd_describe)


def _wrap(text: str, indent: str) -> str:
    return textwrap.fill(text, 116, initial_indent=indent, subsequent_indent=indent)


def cmd_describe(args) -> int:
    info = api.describe(args.vehicle)
    print(f"{info['vehicle']}" + (f" (papers: {', '.join(info['papers'])})" if info["papers"] else ""))
    for key, title in _GROUPS:
        group = info["interface"][key]
        if group is None:
            print(f"\n{title}: {'none' if key == 'disturbances' else 'not declared'}")
            continue
        print(f"\n{title}, {len(group['channels'])}:")
        print(_wrap(f"frame: {group['frame']}", "  "))
        if group["note"]:
            print(_wrap(f"note: {group['note']}", "  "))
        width = max(len(c["name"]) for c in group["channels"])
        for i, c in enumerate(group["channels"]):
            print(f"  {i:>2}  {c['name']:<{width}}  {c['unit']}")
    print("\nstandard signals:" + ("" if info["signals"] else " none declared"))
    for s in info["signals"]:
        print(f"  {s}")
    nominal = info["nominal"]
    if nominal is None:
        print("\nnominal model: none (its schemes are given no model)")
        return 0
    print(f"\nnominal model: {nominal['class']}" + (f": {nominal['doc']}" if nominal["doc"] else ""))
    print(_wrap("the only model a scheme sees; set it with --set nominal.FIELD=VALUE, the true plant with "
                "--set plant_params.FIELD=VALUE (their difference is model error)", "  "))
    width = max(len(f["name"]) for f in nominal["fields"])
    print(f"  {'field':<{width}}  {'default of the class':<40}  unit, source (a scenario's nominal: its config.json)")
    for f in nominal["fields"]:
        default = repr(f["default"]) if not isinstance(f["default"], list) else repr(tuple(f["default"]))
        if len(default) > 40:
            default = default[:37] + "..."
        print(f"  {f['name']:<{width}}  {default:<40}  {f['note']}".rstrip())
    return 0
