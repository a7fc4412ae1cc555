"""The `moladis` command: one entry point, each concern registers its own sub-commands.

Sub-command modules are imported lazily so `moladis process` does not pay for FastAPI's import.
"""

from __future__ import annotations

import argparse
import importlib
import sys

# module path -> the sub-commands it provides; each module has `register(subparsers)`.
_COMMAND_MODULES: dict[str, tuple[str, ...]] = {
    "moladis.kinematics.cli": ("simulate", "process", "bench"),
    "moladis.detect.cli": ("detect",),
    "moladis.app.cli": ("serve", "users", "demo"),
}


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = argparse.ArgumentParser(prog="moladis", description=__doc__)
    subparsers = parser.add_subparsers(dest="command", required=True)
    wanted = argv[0] if argv else None
    for module_name, commands in _COMMAND_MODULES.items():
        if wanted is not None and wanted not in commands and not wanted.startswith("-"):
            continue
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError as exc:
            if exc.name and module_name.startswith(exc.name):
                continue  # that concern is not built yet
            raise
        module.register(subparsers)
    args = parser.parse_args(argv)
    return int(args.func(args) or 0)


if __name__ == "__main__":
    sys.exit(main())
