"""`isoscale reproduce --quick`: every example of the paper, from optimisation, in the test suite."""

import json
import sys

import pytest
from terminal import Terminal, screen

from isoscale.cli.main import main
from isoscale.reproduction import EXAMPLES, published_curves, published_designs, study_data

PUBLISHED = published_designs()
CURVES = published_curves()


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    folder = tmp_path_factory.mktemp("reproduction")
    assert main(["reproduce", "all", "--quick", "--out", str(folder)]) == 0
    return folder, json.loads((folder / "results.json").read_text())


@pytest.mark.slow
def test_every_example_ran(report):
    _, document = report
    assert [e["name"] for e in document["examples"]] == list(EXAMPLES)
    assert document["mode"] == "quick"


@pytest.mark.slow
def test_every_check_is_within_tolerance(report):
    _, document = report
    failed = [
        (e["name"], c["what"], c["published"], c["reproduced"])
        for e in document["examples"]
        for c in e["checks"]
        if not c["passed"]
    ]
    assert failed == []


@pytest.mark.slow
@pytest.mark.parametrize("name", ["fig5a", "fig5b", "fig5c", "fig5d", "eq42", "rpr"])
def test_published_gii_from_optimisation(report, name):
    _, document = report
    example = next(e for e in document["examples"] if e["name"] == name)
    (row,) = example["rows"]
    assert row["published"]["gii"] == PUBLISHED[name].gii
    assert row["reproduced"]["gii"] == pytest.approx(PUBLISHED[name].gii, abs=0.005)
    # found by search over a grid, not by evaluating the published design
    assert row["designs"] > 10_000 and 0 < row["evaluations"] < row["brute_force_evaluations"]


@pytest.mark.slow
def test_table1_rows(report):
    _, document = report
    (example,) = [e for e in document["examples"] if e["name"] == "table1"]
    found = [
        (r["reproduced"]["params"]["l1"], r["reproduced"]["params"]["l2"], r["reproduced"]["gii"])
        for r in example["rows"]
    ]
    names = ("table1-uniform", "table1-light-i", "table1-light-j")
    for (l1, l2, gii), published in zip(found, (PUBLISHED[name] for name in names), strict=True):
        p1, p2 = published.params["l1"], published.params["l2"]
        assert abs(l1 - p1) <= 0.1 + 1e-9 and abs(l2 - p2) <= 0.1 + 1e-9
        assert gii == pytest.approx(published.gii, abs=0.005)


@pytest.mark.slow
def test_curves(report):
    _, document = report
    sweeps = {e["name"]: e["sweep"]["points"] for e in document["examples"] if e["sweep"]}
    fig7 = [p["gii"] for p in sweeps["fig7"]]
    fig8 = [p["gii"] for p in sweeps["fig8"]]
    assert sweeps["fig7"][0]["value"] == CURVES["fig7"]["low_value"]
    assert max(fig7) == pytest.approx(CURVES["fig7"]["peak_gii"], abs=0.005)
    assert fig7[0] == pytest.approx(CURVES["fig7"]["low_gii"], abs=0.003)
    assert fig8[0] / fig7[0] >= 0.85 * CURVES["fig8"]["gain_over_fig7"]
    assert min(fig8) >= CURVES["fig8"]["min_gii"] - 0.03 and max(fig8) <= CURVES["fig8"]["max_gii"] + 0.03
    for point in sweeps["fig4"]:  # the platform grows with tau_k/f: mean radius about tau_k/f / 1.27
        radius = sum(point["params"][k] for k in ("l1", "l2", "l3")) / 3
        assert radius == pytest.approx(point["value"] / CURVES["fig4"]["radius_ratio"], rel=0.25)


@pytest.mark.slow
def test_report_files(report):
    folder, document = report
    markdown = (folder / "REPORT.md").read_text()
    page = (folder / "report.html").read_text()
    assert "**48 of 48 checks within tolerance**" in markdown
    # a check reported but not counted is amber when it disagrees with the paper, never green
    (fig4,) = [e for e in document["examples"] if e["name"] == "fig4"]
    (check,) = [c for c in fig4["checks"] if c["informational"]]
    (peak,) = [line for line in markdown.splitlines() if line.startswith("| where the GII peaks")]
    if check["agrees"]:
        assert "✅ reported, not counted" in peak
    else:
        assert "⚠ reported, not counted; differs from the paper" in peak and "✅" not in peak
    for example in document["examples"]:
        assert f"## {example['name']}" in markdown
        for figure in example["figures"]:
            assert (folder / figure).stat().st_size > 10_000
            assert f"]({figure})" in markdown
    assert page.count("data:image/png;base64,") == sum(len(e["figures"]) for e in document["examples"])
    assert "src='fig" not in page  # self-contained


def test_study_files_ship_with_the_package():
    for example in EXAMPLES.values():
        for target in example.targets:
            assert study_data(target.name)["mechanism"]["model"]
        if example.sweep:
            assert study_data(example.sweep.study)["task"]["max"]


@pytest.mark.slow
def test_the_reports_time_is_the_consoles(tmp_path, capsys, monkeypatch):
    # REPORT.md once summed the examples' times (367 s) where the console timed the whole run,
    # figures included (386 s). A slow figure makes the two measurements differ by 2 s.
    import re
    import time

    from isoscale.reproduction.report import ReportWriter

    def slow_figure(self, result):
        time.sleep(2.0)
        return []

    monkeypatch.setattr(ReportWriter, "_draw", slow_figure)
    assert main(["reproduce", "eq42", "--quick", "--out", str(tmp_path)]) == 0
    printed = capsys.readouterr().out
    (console,) = re.findall(r"checks within tolerance in (\d+) s", printed)
    (example,) = re.findall(r"eq42 .* (\d+\.\d) s  ok", printed)
    document = json.loads((tmp_path / "results.json").read_text())
    markdown = (tmp_path / "REPORT.md").read_text()
    page = (tmp_path / "report.html").read_text()
    seconds = document["examples"][0]["seconds"]
    assert f"{document['seconds']:.0f}" == console and f"{seconds:.1f}" == example
    assert document["seconds"] >= seconds + document["figure_seconds"] >= seconds + 2.0
    (summary,) = re.findall(r"(\d+) s in all \((\d+) s for the examples, (\d+) s for the figures\)", markdown)
    assert summary == (console, f"{seconds:.0f}", f"{document['figure_seconds']:.0f}")
    assert f"{console} s in all (" in page


def test_unknown_example_is_a_usage_error(capsys, tmp_path):
    assert main(["reproduce", "fig6", "--out", str(tmp_path)]) == 2
    assert "did you mean" in capsys.readouterr().err


@pytest.mark.slow
def test_a_reproduced_sweep_shows_step_k_of_n(tmp_path, monkeypatch):
    monkeypatch.setattr(sys, "stderr", Terminal())
    assert main(["reproduce", "fig7", "--quick", "--progress", "--out", str(tmp_path)]) == 0
    # each step's last line stays, the next step on a line of its own
    steps = [line.split(": ")[0] for line in screen(sys.stderr.getvalue()) if line.startswith("fig7 step ")]
    assert steps == [f"fig7 step {k} of 7" for k in range(1, 8)]
