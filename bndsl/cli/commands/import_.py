"""`bnc import DOMAIN.pddl PROBLEM.pddl [-o OUT.bn]`: a PDDL planning problem as a network.

Errors in the PDDL are one line, `FILE:LINE:COL: error: MESSAGE`: exit 2 for a
requirement outside the supported STRIPS fragment, 1 for anything else that is wrong
with the input.
"""

from __future__ import annotations

import argparse
import sys


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("import", help="write a PDDL domain and problem (STRIPS) as a .bn network")
    parser.add_argument("domain", help="the PDDL domain file")
    parser.add_argument("problem", help="the PDDL problem file")
    parser.add_argument("-o", "--out", help="write the network here (default: standard output)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from bndsl.pddl_import import PddlError, import_pddl

    try:
        text = import_pddl(args.domain, args.problem)
    except PddlError as exc:
        print(exc, file=sys.stderr)
        return exc.status
    if args.out is None:
        sys.stdout.write(text)
        return 0
    try:
        with open(args.out, "w", encoding="utf-8") as handle:
            handle.write(text)
    except OSError as exc:
        print(f"bnc: error: cannot write {args.out}: {exc.strerror}", file=sys.stderr)
        return 1
    return 0
