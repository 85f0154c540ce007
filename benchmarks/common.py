"""Shared helpers of the benchmark scripts: timing, time-limited runs, machine info, tables.

Timing model
------------
* ``median_time(fn, repeats)`` calls ``fn`` several times and reports the median (and all
  values). With ``timeout`` each call runs in a forked child process, so that a run that
  takes too long can be stopped; the child inherits the parent's compiled numba code, so
  warm the kernels up in the parent (one short ``simulate`` call) before timing.
* The first call of a numba kernel in a process compiles it or loads it from the on-disk
  cache; :func:`first_call_times` measures that in fresh interpreter processes.
"""

from __future__ import annotations

import csv
import datetime as _dt
import json
import math
import multiprocessing
import os
import platform
import statistics
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence

ROOT = Path(__file__).resolve().parent.parent
RESULTS = Path(__file__).resolve().parent / "results"
REFERENCE = Path(__file__).resolve().parent / "reference"


# --------------------------------------------------------------------------- running


class RunTimeout(RuntimeError):
    """A time-limited run did not finish within its budget."""


class RunFailed(RuntimeError):
    """A run raised (e.g. ``SimulationDiverged``); the message holds the cause."""


def _child(conn, fn):
    try:
        conn.send(("ok", fn()))
    except BaseException as exc:  # noqa: BLE001 - everything is reported to the parent
        conn.send(("failed", f"{type(exc).__name__}: {exc}"))
    finally:
        conn.close()


def run_with_timeout(fn: Callable[[], Any], timeout: float | None) -> Any:
    """``fn()`` in a forked child, killed after ``timeout`` s (``None``: run in-process).

    The return value must be picklable. Raises :class:`RunTimeout` or :class:`RunFailed`.
    """
    if timeout is None:
        try:
            return fn()
        except Exception as exc:  # noqa: BLE001
            raise RunFailed(f"{type(exc).__name__}: {exc}") from exc
    sys.stdout.flush()  # nothing buffered may be written twice (by parent and child)
    sys.stderr.flush()
    ctx = multiprocessing.get_context("fork")
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_child, args=(child, fn), daemon=True)
    proc.start()
    child.close()
    try:
        if not parent.poll(timeout):
            raise RunTimeout(f"did not finish in {timeout:g} s")
        try:
            status, value = parent.recv()
        except EOFError:
            raise RunFailed(f"child process died (exit code {proc.exitcode})") from None
    finally:
        if proc.is_alive():
            proc.kill()
        proc.join()
        parent.close()
    if status != "ok":
        raise RunFailed(value)
    return value


@dataclass
class Timing:
    """Outcome of :func:`median_time`."""

    median: float  # median of the measured times [s] (nan when no run finished)
    times: list[float] = field(default_factory=list)
    result: Any = None  # return value of the last successful call
    status: str = "ok"  # "ok", "failed" or "timeout"
    message: str = ""

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def runs(self) -> int:
        return len(self.times)


def median_time(
    fn: Callable[[], Any],
    repeats: int = 5,
    *,
    measure: Callable[[Any], float] | None = None,
    timeout: float | None = None,
    long_run: float | None = None,
    min_repeats: int = 3,
) -> Timing:
    """Median over ``repeats`` calls of ``fn``.

    ``measure(result)`` extracts the time to use from the return value (e.g. the solver's
    steady-state wall time); without it the call is timed with ``perf_counter``. With
    ``timeout`` (s) each call runs in a forked child and is stopped after that long; a
    failed or timed-out call ends the series (status ``failed``/``timeout``). Once
    ``min_repeats`` calls are done, calls longer than ``long_run`` s end the series early
    (to bound the cost of slow configurations; the number of runs is in ``Timing.runs``).
    """
    timing = Timing(median=math.nan)
    for i in range(repeats):
        start = time.perf_counter()
        try:
            result = run_with_timeout(fn, timeout)
        except RunTimeout as exc:
            timing.status, timing.message = "timeout", str(exc)
            break
        except RunFailed as exc:
            timing.status, timing.message = "failed", str(exc)
            break
        elapsed = time.perf_counter() - start
        timing.times.append(measure(result) if measure is not None else elapsed)
        timing.result = result
        if long_run is not None and i + 1 >= min_repeats and elapsed > long_run:
            break
    if timing.times and timing.ok:
        timing.median = statistics.median(timing.times)
    return timing


# --------------------------------------------------------------------------- first call

_FIRST_CALL = r"""
import json, sys, time
t0 = time.perf_counter()
from cilia_gym import build_scene
from cilia_gym.simulate import simulate
t1 = time.perf_counter()
scene = build_scene(sys.argv[1], json.loads(sys.argv[2]))
t2 = time.perf_counter()
r = simulate(scene, t_final=float(sys.argv[3]), dt_out=float(sys.argv[3]), method=sys.argv[4],
             rtol=float(sys.argv[5]), atol=float(sys.argv[6]))
t3 = time.perf_counter()
print(json.dumps({"import_s": t1 - t0, "build_s": t2 - t1, "compile_s": r.compile_s,
                  "simulate_s": t3 - t2, "integrate_s": r.stats.wall_s}))
"""


def first_call_times(scene: str, overrides: Sequence[str] = (), *, method: str = "radau", t_final: float = 0.01,
                     rtol: float = 1e-4, atol: float = 1e-7, processes: int = 1, timeout: float = 900.0) -> list[dict]:
    """Import, build and first-call (numba compile or cache load, ``result.compile_s``)
    times of a short ``simulate`` in ``processes`` fresh interpreters, one after the other
    (the first may compile and write the cache, later ones load it)."""
    out = []
    for _ in range(processes):
        start = time.perf_counter()
        try:
            proc = subprocess.run(
                [sys.executable, "-c", _FIRST_CALL, scene, json.dumps(list(overrides)), repr(t_final), method,
                 repr(rtol), repr(atol)],
                cwd=ROOT, capture_output=True, text=True, timeout=timeout,
            )
        except subprocess.TimeoutExpired:
            out.append({"error": f"did not finish in {timeout:g} s"})
            continue
        total = time.perf_counter() - start
        if proc.returncode != 0:
            out.append({"error": proc.stderr.strip().splitlines()[-1] if proc.stderr.strip() else "failed"})
            continue
        row = json.loads(proc.stdout.strip().splitlines()[-1])
        row["process_s"] = total
        out.append(row)
    return out


# --------------------------------------------------------------------------- reporting


def machine_info() -> dict[str, str]:
    """nproc, CPU model, load average, date and library versions (for the result files)."""
    import numba
    import numpy
    import scipy

    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    # the CPUs this process may run on (`nproc` itself would report OMP_NUM_THREADS if set)
    nproc = str(len(os.sched_getaffinity(0)))
    return {
        "date": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M:%S UTC"),
        "nproc": nproc,
        "cpu": cpu,
        "load average (1/5/15 min) at start": load_average(),
        "python": platform.python_version(),
        "numpy / scipy / numba": f"{numpy.__version__} / {scipy.__version__} / {numba.__version__}",
        "platform": platform.platform(),
    }


def load_average() -> str:
    """1/5/15-minute load average (other jobs on the machine disturb the timings)."""
    return ", ".join(f"{x:.2f}" for x in os.getloadavg())


def command_line() -> str:
    """The command that produced a result file (as run from the project root)."""
    module = ".".join(Path(sys.argv[0]).resolve().relative_to(ROOT).with_suffix("").parts)
    interpreter = Path(sys.executable).absolute()
    # the venv's interpreter as typed (.venv or the Ray extra's .venv-ray), not its resolved target
    python = str(interpreter.relative_to(ROOT)) if interpreter.is_relative_to(ROOT) else ".venv/bin/python"
    return " ".join([python, "-m", module, *sys.argv[1:]])


def header(title: str, info: dict[str, str], command: str) -> list[str]:
    """Title, command and machine info (plus the load average now, at the end of the run)."""
    lines = [f"# {title}", "", f"Command: `{command}`", ""]
    lines += [f"- {key}: {value}" for key, value in info.items()]
    lines += [f"- load average (1/5/15 min) at end: {load_average()}"]
    return lines + [""]


def write_report(name: str, title: str, info: dict[str, str], lines: list[str]) -> Path:
    """``benchmarks/results/<name>.md``: the :func:`header` (title, this command, machine) and ``lines``."""
    path = RESULTS / f"{name}.md"
    path.write_text("\n".join(header(title, info, command_line()) + lines) + "\n")
    return path


def fmt(value: Any, digits: int = 3) -> str:
    """Compact cell text: floats with ``digits`` significant digits, None/nan as blank."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return ""
        if 1e3 <= abs(value) < 1e7:
            return f"{value:.0f}"
        return f"{value:.{digits}g}"
    return str(value)


def markdown_table(rows: Iterable[dict], columns: Sequence[tuple[str, str]]) -> list[str]:
    """``columns`` are (key, heading) pairs; missing keys give blank cells."""
    lines = ["| " + " | ".join(h for _, h in columns) + " |", "|" + "---|" * len(columns)]
    for row in rows:
        lines.append("| " + " | ".join(fmt(row.get(k)) for k, _ in columns) + " |")
    return lines


def write_csv(rows: Sequence[dict], path: Path) -> None:
    """All keys of all rows as columns (in first-seen order)."""
    keys: list[str] = []
    for row in rows:
        keys += [k for k in row if k not in keys]
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=keys)
        writer.writeheader()
        for row in rows:
            writer.writerow({k: row.get(k, "") for k in keys})


def solver_stats(result) -> dict:
    """Solver statistics of a ``SimulationResult`` as plain numbers (None if not reported)."""
    s = result.stats
    known = s.steps >= 0  # scipy reports neither accepted/rejected steps nor linear solves
    return {
        "steps": int(s.steps) if known else None,
        "rejected": int(s.rejected) if known else None,
        "rhs_evals": int(s.rhs_evals),
        "jac_evals": int(s.jac_evals),
        "factorizations": int(s.factorizations),
        "linear_solves": int(s.linear_solves) if known else None,
        "contact_switches": int(s.contact_switches),
        "wall_s": float(s.wall_s),
        "compile_s": float(result.compile_s),
    }


def log(message: str) -> None:
    print(message, flush=True)


def apply_defaults(parser, args, quick: dict, full: dict):
    """Fill unset options from the quick or full preset and check --repeats."""
    for key, value in (quick if args.quick else full).items():
        if getattr(args, key, None) is None:
            setattr(args, key, value)
    if args.repeats < 3:
        parser.error("--repeats: at least 3 runs are needed for a median")
    return args


def announce_machine() -> dict[str, str]:
    """Machine facts, logged once at the start of a benchmark and kept for its report."""
    info = machine_info()
    log("\n".join(f"{k}: {v}" for k, v in info.items()))
    return info
