"""``artery-dae scenes``: the built-in scenes, one line each."""

from __future__ import annotations

import argparse

from ..scenes.scene import BUILTIN, load_scene


def add_parser(sub) -> argparse.ArgumentParser:
    """``scenes``: no options."""
    return sub.add_parser("scenes", help="list the built-in scenes, one line each",
                   description="List the built-in physiological scenes (run one with "
                   "artery-dae run --scene NAME): name and title, one line each.")


def command() -> int:
    width = max(map(len, BUILTIN))
    for name in BUILTIN:
        print(f"{name:<{width}}  {load_scene(name).title}")
    return 0
