"""``fuzzyrl fuzzy show FILE.fcl [--out DIR]``: print the rules, draw the pictures.

Wire into the main CLI with ``add_parser(subparsers)``; the parsed arguments go to
:func:`run`, which returns the process exit code (0 ok, 2 on a user error).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from fuzzyrl.errors import FuzzyRLError

__all__ = ["add_parser", "run"]


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Register the ``fuzzy`` command (with ``show``) on an argparse subparsers object."""
    p: argparse.ArgumentParser = subparsers.add_parser("fuzzy", help="fuzzy systems and FCL files")
    sub = p.add_subparsers(dest="fuzzy_command", required=True)
    show = sub.add_parser("show", help="print an FCL file's rules and draw its pictures")
    show.add_argument("file", help="an .fcl or .fll (fuzzylite) file, or the name of a builtin rule base")
    show.add_argument("--out", default=".", help="directory for the PNG pictures (default .)")
    p.set_defaults(func=run)
    return p


def run(args: argparse.Namespace) -> int:
    """Execute the parsed ``fuzzy`` command."""
    try:
        if args.fuzzy_command == "show":
            return _show(args.file, Path(args.out))
    except FuzzyRLError as exc:
        print(f"fuzzyrl fuzzy: {exc}", file=sys.stderr)
        return 2
    print(f"fuzzyrl fuzzy: unknown command {args.fuzzy_command!r}", file=sys.stderr)
    return 2


def _show(file: str, out: Path) -> int:
    import matplotlib

    matplotlib.use("Agg")

    from fuzzyrl.fuzzy.fll import read_system_file
    from fuzzyrl.fuzzy.library import builtin_path, list_builtin
    from fuzzyrl.fuzzy.plots import plot_surface, plot_variable

    source = builtin_path(file) if file in list_builtin() and not Path(file).exists() else file
    loaded = read_system_file(Path(source))
    systems = loaded if isinstance(loaded, dict) else {loaded.name: loaded}
    out.mkdir(parents=True, exist_ok=True)
    for system in systems.values():
        print(f"FUNCTION_BLOCK {system.name} ({type(system).__name__}, "
              f"and={system.and_method}, or={system.or_method})")
        print(f"  inputs:  {', '.join(system.input_names)}")
        print(f"  outputs: {', '.join(system.output_names)}")
        print(system.rules_text())
        for v in system.inputs + system.outputs:
            path = out / f"{system.name}_{v.name}.png"
            _draw(lambda v=v: plot_variable(v), path, f"variable {v.name!r} over ({v.low:g} .. {v.high:g})")
            print(f"wrote {path}")
        if len(system.inputs) >= 2:
            for o in system.output_names:
                path = out / f"{system.name}_surface_{o}.png"
                _draw(lambda o=o, s=system: plot_surface(s, output=o), path, f"the surface of {o!r}")
                print(f"wrote {path}")
    return 0


def _draw(make: Any, path: Path, what: str) -> None:
    """Draw and save one picture; a range matplotlib cannot draw is a one-line ConfigError.
    The PNG is written through a fresh temporary file renamed over ``path``, so a link planted
    at ``path`` is replaced, never written through."""
    import io

    import matplotlib.pyplot as plt

    from fuzzyrl.errors import ConfigError
    from fuzzyrl.persistence.savefile import atomic_write_bytes

    try:
        buf = io.BytesIO()
        make().savefig(buf, format="png", dpi=100)
        atomic_write_bytes(path, buf.getvalue())
    except (ValueError, OverflowError, ZeroDivisionError) as exc:
        raise ConfigError(f"cannot draw {what}: {' '.join(str(exc).split())[:200]}") from None
    finally:
        plt.close("all")
