"""Fuzzing: mutated study files end with exit 0, 2 or 3, a one-paragraph message, no traceback.

Each example mutates the small study (deletes a key, replaces a value with one of many
types and sizes, nests it, adds a key), writes it as TOML and runs ``isoscale validate``;
a valid one that is small enough is also optimised. Time per example is bounded by
Hypothesis' deadline, memory by the process's peak resident set.
"""

from __future__ import annotations

import copy
import json
import math
import resource
import sys
import tempfile
import tomllib
from pathlib import Path
from typing import Any

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from isoscale.cli.main import main
from isoscale.studies import StudyError, load_study

SMALL = Path(__file__).parent / "studies" / "small.toml"
# With a constraint, so that mutations reach constraints.where too (non-finite sides among them).
BASE = tomllib.loads(SMALL.read_text(encoding="utf-8")) | {"constraints": {"where": ["l1 + l2 <= 15"]}}


def toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return (
            "nan"
            if math.isnan(value)
            else ("inf" if value > 0 else "-inf")
            if math.isinf(value)
            else repr(value)
        )
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    return "{" + ", ".join(f"{json.dumps(k)} = {toml_value(v)}" for k, v in value.items()) + "}"


def toml_document(data: dict[str, Any]) -> str:
    lines = [f"{json.dumps(k)} = {toml_value(v)}" for k, v in data.items() if not isinstance(v, dict)]
    for key, table in data.items():
        if isinstance(table, dict):
            lines.append(f"[{json.dumps(key)}]")
            lines += [f"{json.dumps(k)} = {toml_value(v)}" for k, v in table.items()]
    return "\n".join(lines) + "\n"


def paths(node: Any, prefix: tuple = ()) -> list[tuple]:
    found = [prefix] if prefix else []
    if isinstance(node, dict):
        for key, child in node.items():
            found += paths(child, (*prefix, key))
    elif isinstance(node, list):
        for index, child in enumerate(node):
            found += paths(child, (*prefix, index))
    return found


ALL_PATHS = paths(BASE)

scalars = st.one_of(
    st.integers(min_value=-(10**30), max_value=10**30),
    st.sampled_from([0, 1, -1, 10**400, -(10**400), 2**63, 10_000_000_000]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([1e-300, 1e300, 1e-10, 0.1, 5e7]),
    st.text(max_size=20),
    st.sampled_from(
        [
            "5 N",
            "50 N*cm",
            "1e999 m",
            "cm",
            "os:system",
            "antigravity:x",  # standard-library modules whose import runs code: refused unimported
            "this:s",
            "planar-rrr",
            "log",
            "x",
            "l1 <= 1",
            "1 / (l1 - l1) <= 5",
            "l1*1e200*1e200 <= 5",
            "1 / (l1 - 0.1) <= 1000",
            "10**10**8 cm",
            "2**2000 cm",
            "5 N*cm**(10**10)",
            "1e308 km",
            "1.7e308",
            "-1.7e308",
            "30 Nm",
            "5 kgf-cm",
            "5 kg*cm",
            "5 N m",
            "5 lb",
        ]
    ),
    # Hostile strings: echoed cut to 200 characters, control characters escaped.
    st.sampled_from(["x" * 100_000, "\x1b[2J\r" * 100]),
    st.sampled_from([1.7e308, -1.7e308, 5e-324]),
    st.booleans(),
)
values = st.recursive(
    scalars,
    lambda inner: st.one_of(
        st.lists(inner, max_size=4), st.dictionaries(st.text(max_size=6), inner, max_size=3)
    ),
    max_leaves=8,
)


def nested(value: Any, depth: int) -> Any:
    for _ in range(depth):
        value = [value]
    return value


@st.composite
def mutated_studies(draw) -> dict[str, Any]:
    data = copy.deepcopy(BASE)
    for _ in range(draw(st.integers(1, 3))):
        path = draw(st.sampled_from(ALL_PATHS))
        parent: Any = data
        try:
            for step in path[:-1]:
                parent = parent[step]
            parent[path[-1]]
        except (KeyError, IndexError, TypeError):
            continue  # an earlier mutation removed it
        action = draw(st.sampled_from(["delete", "replace", "nest", "add"]))
        if action == "delete":
            del parent[path[-1]]
        elif action == "replace":
            parent[path[-1]] = draw(values)
        elif action == "nest":
            parent[path[-1]] = nested(parent[path[-1]], draw(st.sampled_from([1, 3, 40])))
        elif isinstance(parent, dict):
            parent[draw(st.text(min_size=1, max_size=8))] = draw(values)
    return data


def _small_enough(path: Path) -> bool:
    try:
        problem = load_study(path).problem()
    except StudyError:
        return False
    return problem.size <= 5_000 and problem.workspace.size <= 1_000


@settings(
    max_examples=int(__import__("os").environ.get("FUZZ_EXAMPLES", 150)),
    deadline=10_000,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(mutated_studies())
def test_mutated_study_files_exit_cleanly(capsys, data):
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "mutated.toml"
        path.write_text(toml_document(data), encoding="utf-8")
        codes = [main(["validate", str(path)])]
        if codes[0] == 0 and _small_enough(path):
            codes.append(main(["optimize", str(path), "--quiet"]))
        err = capsys.readouterr().err
        assert codes[0] in (0, 2) and all(code in (0, 2, 3) for code in codes[1:]), (codes, err)
        assert "Traceback" not in err and "unexpected error" not in err, err
        if codes[0] == 2:
            assert str(path) in err and err.count("\n") == 1, err  # one paragraph naming the file
            assert len(err) < 2000 and "\x1b" not in err, err  # values cut, escapes shown
    peak_bytes = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    assert peak_bytes < 3 * 2**30
    assert "antigravity" not in sys.modules and "this" not in sys.modules  # a model name imports nothing
