"""``artery-dae modes``: the linear modes about the static state (no time integration)."""

from __future__ import annotations

import argparse
import json

from .case import args_spec
from .flags import HelpFormatter, add_spec_fields


def add_parser(sub) -> argparse.ArgumentParser:
    """``modes``: the physics and grid flags, --k and --json."""
    modes = sub.add_parser(
        "modes",
        help="linear modes about the static state (no time integration)",
        description="Lowest modes of the semi-discrete model linearised about the static "
        "membrane under p_ref: frequency St and decay rate of each, and St_star, "
        "decay_rate of the lowest oscillatory mode seen at x = L/2.",
        formatter_class=HelpFormatter,
    )
    add_spec_fields(modes, ("physics", "grid"))
    modes.add_argument("--k", type=int, default=24, help="number of eigenvalues computed")
    modes.add_argument("--json", action="store_true", help="print one JSON object")
    return modes


def command(args: argparse.Namespace) -> int:
    # Imported for this subcommand only (start-up time: the eigensolver loads
    # scipy.sparse.linalg); allowed in tests/test_imports.py's START_UP_IMPORTS.
    from ..modes import linear_modes, lowest_oscillatory_mode

    spec = args_spec(args)  # modes has the physics and grid flags only
    physics = spec.physics()
    found = linear_modes(physics, spec.grid(), k=args.k)
    low = lowest_oscillatory_mode(found)
    result = {"c": physics.c, "gamma": physics.gamma, "n": args.n, "layout": args.layout,
              "St_star": low.St, "decay_rate": low.decay_rate,
              "modes": [m.to_dict() for m in found]}
    if args.json:
        print(json.dumps(result))
    else:
        print(f"lowest oscillatory mode seen at x = L/2: St* = {low.St:.6g}, "
              f"decay rate = {low.decay_rate:.6g}")
        print("      St   decay rate   R(L/2) weight")
        for m in found:
            print(f"{m.St:8.4f}   {m.decay_rate:10.5g}   {m.R_mid_weight:6.3f}")
    return 0
