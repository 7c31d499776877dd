"""`mjtestbed requirements [PAPER|SCENARIO]`: what runs are judged by, per vehicle, without running anything."""

from __future__ import annotations

from mjtestbed import api
from mjtestbed.cli.options import add_command


def register(subparsers) -> None:
    r = add_command(subparsers, "requirements", help="list the requirements each vehicle's runs are judged by",
                    epilog="""examples:
  mjtestbed requirements
  mjtestbed requirements uuv
  mjtestbed requirements quadrotor-actuated""")
    r.add_argument("name", nargs="?", metavar="PAPER|SCENARIO",
                   help="a vehicle (paper) or a scenario (default: every vehicle, from its first scenario)")
    r.set_defaults(func=cmd_requirements)


def cmd_requirements(args) -> int:
    for vehicle, entry in api.requirements(args.name).items():
        print(f"{vehicle} (made from scenario {entry['scenario']})")
        for req in entry["requirements"]:
            print(f"  {req.name} [{req.unit}]\n    formula: {req.formula}\n    source: {req.source}")
        if not entry["requirements"]:
            print("  (none)")
        claim = entry["claim"]
        if claim is not None:
            print(f"  main claim (falsify): {claim.requirement} on {claim.scenario}" +
                  (f" - {claim.source}" if claim.source else ""))
            print("    within the space its proof assumes:")
            for a in claim.assumptions:
                print(f"      {a.path} in [{a.lo:g}, {a.hi:g}]: {a.equation}")
        print()
    return 0
