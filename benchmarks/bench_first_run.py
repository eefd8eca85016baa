"""Where the first run's seconds go: what compiles, for how long, and what a warm run costs.

Each command runs in a fresh subprocess with ``NUMBA_CACHE_DIR`` and ``XDG_CACHE_HOME`` pointed
at a new empty temporary folder (a fresh install's cold caches), then once more with the same
folders (warm). Numba's event API (``numba:compile``, emitted on a cache miss only) records every
compilation: the compiled functions, their specialisations (one per type signature) and the
seconds of each top-level compilation (nested ones are inside it). Prints one table row per
command: wall and CPU time cold and warm (CPU time varies less on a shared machine), compiling
seconds, functions and specialisations compiled, and the warm run's ``stats`` (loading and
searching seconds) where the command writes a JSON result.

Usage::

    python benchmarks/bench_first_run.py                   # reproduce --quick and every example
    python benchmarks/bench_first_run.py fig5a rpr         # some examples only
    python benchmarks/bench_first_run.py --detail fig5a    # and each compiled function's seconds
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from common import machine  # this script's folder is on the path

ROOT = Path(__file__).resolve().parent.parent

# Run inside the child: records the compile events, then runs the command line.
_CHILD = r"""
import json, sys, time
from numba.core import event

records, stack = [], []

class Recorder(event.Listener):
    def on_start(self, ev):
        stack.append(time.perf_counter())

    def on_end(self, ev):
        began = stack.pop()
        dispatcher = ev.data["dispatcher"]
        py_func = dispatcher.py_func
        records.append({
            "function": f"{py_func.__module__}:{py_func.__qualname__}",
            "signature": str(ev.data["args"]),
            "seconds": time.perf_counter() - began,
            "depth": len(stack),
        })

event.register("numba:compile", Recorder())
from isoscale.cli.main import main
try:
    code = main(sys.argv[2:])
finally:
    with open(sys.argv[1], "w") as f:
        json.dump(records, f)
sys.exit(code)
"""


def _commands(names: list[str]) -> list[tuple[str, list[str]]]:
    """``(label, arguments)`` of each command to measure."""
    commands = []
    if not names or "reproduce" in names:
        commands.append(("reproduce all --quick", ["reproduce", "all", "--quick", "--no-figures"]))
    for path in sorted((ROOT / "examples").glob("*.toml")):
        if not names or path.stem in names:
            commands.append((f"optimize {path.stem}", ["optimize", str(path), "--quiet"]))
    return commands


def _run(arguments: list[str], folder: Path, out: Path, source: Path) -> dict:
    """Run once in a subprocess with the caches in ``folder``: wall time, compile records, stats."""
    environment = os.environ | {
        "NUMBA_CACHE_DIR": str(folder / "numba"),
        "XDG_CACHE_HOME": str(folder / "xdg"),
        "PYTHONPATH": os.pathsep.join(filter(None, [str(source), os.environ.get("PYTHONPATH")])),
    }
    records_path, result_path = folder / "records.json", folder / "result.json"
    result_path.unlink(missing_ok=True)
    if arguments[0] == "optimize":
        arguments = [*arguments, "--json", str(result_path)]
    else:
        arguments = [*arguments, "--out", str(out)]
    start, cpu = time.perf_counter(), _children_cpu()
    completed = subprocess.run(
        [sys.executable, "-c", _CHILD, str(records_path), *arguments],
        env=environment,
        cwd=folder,
        capture_output=True,
        text=True,
    )
    wall, cpu = time.perf_counter() - start, _children_cpu() - cpu
    if completed.returncode not in (0, 3):
        sys.exit(f"{' '.join(arguments)} failed ({completed.returncode}):\n{completed.stderr[-2000:]}")
    stats = json.loads(result_path.read_text())["stats"] if result_path.exists() else {}
    return {"wall": wall, "cpu": cpu, "records": json.loads(records_path.read_text()), "stats": stats}


def _children_cpu() -> float:
    """CPU seconds of the finished subprocesses: on a shared machine less noisy than wall time."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _load() -> str:
    return "load {:.2f} {:.2f} {:.2f}".format(*os.getloadavg())


def measure(label: str, arguments: list[str], detail: bool, source: Path, warm_run: bool) -> None:
    with tempfile.TemporaryDirectory(prefix="isoscale-first-run-") as name:
        folder = Path(name)
        before = _load()
        cold = _run(arguments, folder, folder / "out", source)
        empty = {"wall": float("nan"), "cpu": float("nan"), "records": [], "stats": {}}
        warm = _run(arguments, folder, folder / "out", source) if warm_run else empty
    records = cold["records"]
    top = [r for r in records if r["depth"] == 0]
    compiling = sum(r["seconds"] for r in top)
    functions = {r["function"] for r in records}
    stats = warm["stats"]
    search = (
        f"{stats.get('load_seconds', float('nan')):.2f} + {stats.get('search_seconds', float('nan')):.2f}"
        f" ({stats['seconds']:.2f})"
        if stats
        else ""
    )
    print(
        f"| {label} | {cold['wall']:.1f} | {cold['cpu']:.1f} | {compiling:.1f} | {len(functions)} | "
        f"{len(records)} | {warm['wall']:.2f} | {warm['cpu']:.2f} | {search} | {len(warm['records'])} "
        f"| {before} |",
        flush=True,
    )
    if detail:
        for record in sorted(top, key=lambda r: -r["seconds"]):
            print(f"|   {record['function']} {record['signature'][:80]} | | {record['seconds']:.1f} |")
        signatures: dict[str, list[str]] = {}
        for record in records:
            signatures.setdefault(record["function"], []).append(record["signature"])
        for function, compiled in sorted(signatures.items()):
            print(f"|   {len(compiled)} x {function}: {'; '.join(s[:150] for s in compiled)}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("names", nargs="*", help="examples (file stems) and/or 'reproduce'; default all")
    parser.add_argument("--detail", action="store_true", help="each top-level compilation's seconds")
    parser.add_argument("--cold-only", action="store_true", help="no warm run")
    parser.add_argument(
        "--src",
        type=Path,
        default=ROOT / "src",
        help="the isoscale source folder to measure (default: this one)",
    )
    args = parser.parse_args()
    print(f"First run with empty caches, then warm, on {machine()}; isoscale from {args.src}\n")
    print(
        "| command | cold wall s | cold CPU s | compiling s | functions | specialisations | warm wall s "
        "| warm CPU s | warm load + search (stats.seconds) | warm compiles | uptime before |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|")
    for label, arguments in _commands(args.names):
        measure(label, arguments, args.detail, args.src.resolve(), not args.cold_only)


if __name__ == "__main__":
    main()
