"""The warm command's fixed cost: wall time of ``isoscale optimize`` against the search it runs.

Each example is run once to fill the caches (Numba's, the generated entry modules', Pint's),
then ``--runs`` times in fresh subprocesses. A run's ``stats`` (its ``--json`` result) say how
long the search took (``search_seconds``) and how long loading the compiled kernels took
(``load_seconds``); the rest of the wall time is the process's start: Python, imports, reading the
study. Prints, per source tree and example, the medians of the wall time, ``search_seconds``,
``load_seconds``, of ``wall - search`` (the fixed cost; the target is at most 0.5 s) and of the
fixed cost above the floor (what any command pays that runs a compiled parallel kernel over
arrays: the interpreter, NumPy, Numba and its first load of a cached function, leaving without
the interpreter's teardown as isoscale's command does), then the floor's
parts and the largest imports of one warm command (``python -X importtime``).

Several ``--src`` trees (e.g. the code before and after a change) and the floor are measured
alternately, run by run, so that the load of a shared machine falls on all alike.

``--instructions`` counts instead the instructions each warm command executes, with valgrind's
callgrind: a count that the load of a shared machine does not change (a few minutes a command).
Numba's threads are 1 and its target CPU ``generic`` there (valgrind's CPU is not the host's, and
the caches are filled for it first, in folders of their own); the instructions of the compiled
code (Numba's functions, libm, Numba's helpers) are the search's, the rest the fixed cost.

Usage::

    python benchmarks/bench_warm_run.py                          # fig5a and rpr, this tree
    python benchmarks/bench_warm_run.py --src /tmp/old/src --src src --runs 5
    python benchmarks/bench_warm_run.py fig5a --src /tmp/old/src --src src --instructions
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from common import machine  # this script's folder is on the path

ROOT = Path(__file__).resolve().parent.parent
_IMPORT_LINE = re.compile(r"import time:\s*(\d+) \|\s*(\d+) \|( *)(\S+)")

# The floor of any command that runs a compiled parallel kernel over arrays: Python, NumPy,
# Numba's import and its first load of a cached function (Numba's target context and LLVM start
# there; typing an array argument imports numpy.ma, a parallel loop starts Numba's threads). It
# leaves as isoscale's command does (_isoscale_entry.exit_promptly), without the interpreter's
# teardown, which would add a quarter of a second of freeing objects.
_FLOOR = """
import json, time
start = time.perf_counter()
import numpy
numpy_done = time.perf_counter()
import numba
numba_done = time.perf_counter()

@numba.njit(cache=True, parallel=True)
def one(x):
    for i in numba.prange(x.size):
        x[i] += 1.0

one(numpy.zeros(4))
loaded = time.perf_counter()
print(json.dumps({"numpy": numpy_done - start, "numba": numba_done - numpy_done, "load": loaded - numba_done}))
import atexit, os, sys
atexit._run_exitfuncs()
sys.stdout.flush()
os._exit(0)
"""


def _command(example: str, out: Path) -> list[str]:
    return [sys.executable, "-m", "isoscale", "optimize", str(ROOT / "examples" / f"{example}.toml"),
            "--quiet", "--json", str(out)]  # fmt: skip


def _environment(src: Path) -> dict[str, str]:
    # An installed package has its bytecode compiled at install; without .pyc files every run
    # would compile isoscale's sources again (about 0.15 s here).
    environment = {key: value for key, value in os.environ.items() if key != "PYTHONDONTWRITEBYTECODE"}
    return environment | {"PYTHONPATH": str(src)}


def run_once(src: Path, example: str) -> dict[str, float]:
    """One warm command in a fresh process: its wall and CPU time and its result's ``stats`` seconds.

    (CPU time, user and system, varies less than wall time on a shared machine: the same search
    does the same work, so a difference in CPU time between two trees is work cut.)
    """
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / "result.json"
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.perf_counter()
        subprocess.run(_command(example, out), env=_environment(src), check=True, stdout=subprocess.DEVNULL)
        wall = time.perf_counter() - start
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        stats = json.loads(out.read_text())["stats"]
    cpu = after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime
    return {"wall": wall, "cpu": cpu, "search": stats["search_seconds"], "load": stats["load_seconds"]}


def import_times(src: Path, example: str, top: int = 12) -> list[tuple[str, float, float]]:
    """``(module, cumulative s, self s)`` of the ``top`` slowest imports at the top of the tree.

    Only the imports made directly by the command (the tree's first level, such as ``numba`` or
    ``pint``) are listed: their cumulative time includes what they import.
    """
    with tempfile.TemporaryDirectory() as folder:
        command = _command(example, Path(folder) / "result.json")
        command[1:1] = ["-X", "importtime"]
        done = subprocess.run(command, env=_environment(src), check=True, capture_output=True, text=True)
    rows = []
    for line in done.stderr.splitlines():
        match = _IMPORT_LINE.match(line)
        if match and len(match.group(3)) <= 1:  # one space: imported by the command itself
            rows.append((match.group(4), int(match.group(2)) / 1e6, int(match.group(1)) / 1e6))
    return sorted(rows, key=lambda row: -row[1])[:top]


def floor_once(folder: Path) -> dict[str, float]:
    """The floor's parts in a fresh process, with the wall time of the whole process."""
    script = folder / "floor.py"  # a file: Numba caches only functions defined in one
    script.write_text(_FLOOR)
    start = time.perf_counter()
    done = subprocess.run([sys.executable, str(script)], check=True, capture_output=True, text=True)
    return json.loads(done.stdout) | {"wall": time.perf_counter() - start}


# The objects whose instructions are the search's: Numba's compiled code (no symbols: "???"),
# libm and Numba's C helpers.
_COMPILED_OBJECTS = re.compile(r"\[(\?\?\?|.*/libm\.so[^]]*|.*/_helperlib[^]]*)\]\s*$")
_COST_LINE = re.compile(r"\s*([\d,]+) \([^)]*\)\s+\S.*\[(.*)\]\s*$")


def instructions_once(command: list[str], env: dict[str, str], folder: Path) -> tuple[int, int]:
    """``(all, compiled code's)`` instructions of ``command`` under callgrind, run once before to
    fill its caches for valgrind's CPU."""
    env = env | {"NUMBA_NUM_THREADS": "1", "NUMBA_CPU_NAME": "generic"}
    env |= {"NUMBA_CACHE_DIR": str(folder / "numba"), "XDG_CACHE_HOME": str(folder / "xdg")}
    subprocess.run(command, env=env, check=True, stdout=subprocess.DEVNULL)
    out = folder / "callgrind.out"
    valgrind = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", *command]
    subprocess.run(valgrind, env=env, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    total = int(re.search(r"^summary: (\d+)$", out.read_text(), re.MULTILINE).group(1))
    listing = subprocess.run(
        ["callgrind_annotate", "--threshold=100", str(out)], check=True, capture_output=True, text=True
    ).stdout
    compiled = 0
    for line in listing.splitlines():
        match = _COST_LINE.match(line)
        if match and _COMPILED_OBJECTS.search(line):
            compiled += int(match.group(1).replace(",", ""))
    return total, compiled


def instructions_table(sources: list[Path], examples: list[str]) -> None:
    """Print the instructions of each tree's warm command and of the floor (one run each)."""
    with tempfile.TemporaryDirectory() as name:
        folder = Path(name)
        (folder / "floor").mkdir()
        script = folder / "floor" / "floor.py"
        script.write_text(_FLOOR)
        floor, _ = instructions_once([sys.executable, str(script)], dict(os.environ), folder / "floor")
        print("| tree | example | instructions | of the compiled code | the rest | above the floor |")
        print("|---|---|---:|---:|---:|---:|")
        for number, (src, example) in enumerate(itertools.product(sources, examples)):
            run = folder / str(number)
            run.mkdir()
            command = _command(example, run / "result.json")
            total, compiled = instructions_once(command, _environment(src), run)
            print(
                f"| {src} | {example} | {total / 1e9:.3f} G | {compiled / 1e9:.3f} G | "
                f"{(total - compiled) / 1e9:.3f} G | {(total - compiled - floor) / 1e9:.3f} G |"
            )
        print(f"\nfloor (the same as below, under callgrind): {floor / 1e9:.3f} G instructions")


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("examples", nargs="*", default=["fig5a", "rpr"], help="examples/<name>.toml")
    parser.add_argument("--src", type=Path, action="append", help="a source tree (default: this one's)")
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--instructions", action="store_true", help="count instructions (valgrind)")
    args = parser.parse_args()
    sources = [path.resolve() for path in args.src or [ROOT / "src"]]
    print(machine())
    if args.instructions:
        instructions_table(sources, args.examples)
        return
    print("(a shared machine: other work may run at the same time; trees are measured alternately)\n")
    runs: dict[tuple[Path, str], list[dict[str, float]]] = {
        (s, e): [] for s in sources for e in args.examples
    }
    floors = []
    with tempfile.TemporaryDirectory() as folder:
        floor_once(Path(folder))  # compiles and caches the one function
        for src in sources:
            for example in args.examples:
                run_once(src, example)  # fills the caches
        for _ in range(args.runs):  # (the floor too, in each round: the machine's load falls on all)
            floors.append(floor_once(Path(folder)))
            for example in args.examples:
                for src in sources:
                    runs[src, example].append(run_once(src, example))
    part = {key: statistics.median(row[key] for row in floors) for key in ("wall", "numpy", "numba", "load")}
    print(
        f"| tree | example | wall s | CPU s | search s | load s | wall - search s | above the floor s |"
        f"  (medians of {args.runs})"
    )
    print("|---|---|---:|---:|---:|---:|---:|---:|")
    for (src, example), rows in runs.items():
        median = {
            key: statistics.median(row[key] for row in rows) for key in ("wall", "cpu", "search", "load")
        }
        fixed = statistics.median(row["wall"] - row["search"] for row in rows)
        above = statistics.median(
            row["wall"] - row["search"] - floor["wall"] for row, floor in zip(rows, floors, strict=True)
        )
        print(
            f"| {src} | {example} | {median['wall']:.2f} | {median['cpu']:.2f} | {median['search']:.2f} | "
            f"{median['load']:.2f} | {fixed:.2f} | {above:.2f} |"
        )
    print(
        f"\nfloor (python, import numpy, import numba, first load of one cached parallel function), "
        f"medians of {args.runs}: {part['wall']:.2f} s wall = numpy {part['numpy']:.2f} + numba "
        f"{part['numba']:.2f} + first load {part['load']:.2f} + the interpreter's start and exit"
    )
    for src in sources:
        example = args.examples[0]
        print(f"\nlargest imports of `optimize {example}` ({src}), python -X importtime:")
        print("| module | cumulative s | self s |\n|---|---:|---:|")
        for module, cumulative, own in import_times(src, example):
            print(f"| {module} | {cumulative:.3f} | {own:.3f} |")


if __name__ == "__main__":
    main()
