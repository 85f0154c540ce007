"""Run a benchmark set's standard suite: ``python -m benchmarks perf|validation|studies``.

Each entry of the set's ``SUITE`` runs as ``python -m benchmarks.<set>.<name> <args>`` in its
own process, one after the other (timings must not share the machine); the run stops at the
first benchmark that fails, naming it.
"""

from __future__ import annotations

import argparse
import importlib
import subprocess
import sys

SETS = ("perf", "validation", "studies")


def main() -> None:
    parser = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__.split("\n")[0])
    parser.add_argument("set", choices=SETS)
    args = parser.parse_args()
    suite = importlib.import_module(f"benchmarks.{args.set}").SUITE
    if not suite:
        print(f"benchmarks.{args.set} has no standard suite; run its modules one by one (see docs/)")
    for name, arguments in suite:
        command = [sys.executable, "-m", f"benchmarks.{args.set}.{name}", *arguments]
        print("$", " ".join(command[1:]), flush=True)
        if subprocess.run(command).returncode != 0:
            sys.exit(f"benchmarks.{args.set}.{name} failed; the rest of the suite did not run")


if __name__ == "__main__":
    main()
