"""The paper's published values stand in one place, published.toml, and everything reads them.

- the README's published columns are the table's values;
- the README's accuracy table is what `isoscale paper-design` computes;
- no other file of the project writes a published GII down again;
- a value changed in the table changes what `reproduce` and `paper-design` compare with.
"""

import io
import re
import tokenize
from pathlib import Path

import pytest

from isoscale.cli.main import main
from isoscale.reproduction import EXAMPLES, paper_design, published, published_curves, published_designs
from isoscale.reproduction.reproduce import _optimum

ROOT = Path(__file__).parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")
DESIGNS = published_designs()
CURVES = published_curves()


def readme_table(heading: str) -> dict[str, list[str]]:
    """The first Markdown table after ``heading``: its rows by first cell."""
    section = README.split(heading, 1)[1]
    rows = {}
    for line in section.splitlines():
        if line.startswith("|"):
            cells = [cell.strip() for cell in line.strip("|").split("|")]
            rows[cells[0]] = cells[1:]
        elif rows:
            break
    return rows


def test_the_table_holds_every_example():
    targets = {t.name for e in EXAMPLES.values() for t in e.targets}
    sweeps = {e.name for e in EXAMPLES.values() if e.sweep is not None}
    assert targets == set(DESIGNS) and sweeps == set(CURVES)


@pytest.mark.parametrize("name", [*DESIGNS, *CURVES])
def test_readme_reproduction_table_shows_the_published_values(name):
    entry = DESIGNS.get(name) or CURVES[name]
    rows = readme_table("## Reproducing the paper")
    assert entry.label in rows, f"README has no row {entry.label!r}"
    assert rows[entry.label][0] == entry.summary()


@pytest.mark.parametrize("name", list(DESIGNS))
def test_readme_accuracy_table_is_what_paper_design_computes(name):
    row = readme_table("## Accuracy and the published numbers")[DESIGNS[name].label]
    assert row[0] == f"{DESIGNS[name].gii:g}"
    assert row[1] == f"{paper_design(name).evaluate().gii:.4f}"


def _number_literals(path: Path) -> set[float]:
    text = path.read_text(encoding="utf-8")
    if path.suffix == ".py":
        tokens = tokenize.generate_tokens(io.StringIO(text).readline)
        found = {tok.string for tok in tokens if tok.type == tokenize.NUMBER}
        found |= set(
            re.findall(
                r"\d+\.\d+",
                "".join(
                    tok.string
                    for tok in tokenize.generate_tokens(io.StringIO(text).readline)
                    if tok.type in (tokenize.STRING, tokenize.COMMENT)
                ),
            )
        )
    else:
        found = set(re.findall(r"\d+\.\d+", text))
    return {float(literal) for literal in found if "." in literal and "e" not in literal.lower()}


def test_no_published_gii_is_written_down_twice():
    # The distinctive three-decimal GIIs (0.22 or 0.006 are too common to search for).
    giis = {d.gii for d in DESIGNS.values()} | {CURVES["fig7"]["peak_gii"]}
    giis = {g for g in giis if len(f"{g:g}") == 5}
    assert len(giis) >= 7
    table = ROOT / "src" / "isoscale" / "reproduction" / "published.toml"
    files = [
        p
        for folder in ("src", "tests", "benchmarks", "examples")
        for p in (ROOT / folder).rglob("*")
        if p.suffix in (".py", ".toml") and p != table
    ]
    copies = {str(p.relative_to(ROOT)): sorted(_number_literals(p) & giis) for p in files}
    assert {path: found for path, found in copies.items() if found} == {}


def test_a_value_changed_in_the_table_changes_every_reader(monkeypatch, capsys):
    table = published._table()
    changed = {
        **table,
        "designs": {**table["designs"], "table1-uniform": {**table["designs"]["table1-uniform"], "gii": 0.5}},
    }
    monkeypatch.setattr(published, "_table", lambda: changed)
    example = EXAMPLES["table1"]
    row, checks = _optimum(example, example.targets[0], quick=True, progress=False)
    assert row["published"]["gii"] == 0.5
    assert checks[0].published == "0.5" and not checks[0].passed  # the reproduced 0.0956 is now far off
    assert main(["paper-design", "table1-uniform"]) == 0
    assert "(published 0.5)" in capsys.readouterr().out
