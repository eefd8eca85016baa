"""The reproduction report: results.json, REPORT.md, report.html and the figures.

Each file is written atomically and rewritten after every example, so an
interrupted run keeps what it finished.
"""

from __future__ import annotations

import base64
import contextlib
import datetime
import html
import os
import platform
import time
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np

from ..files import write_atomic, write_json
from ..formatting import format_values
from ..studies.study import parse_study
from .published import study_data
from .reproduce import EXAMPLES, ExampleResult

__all__ = ["ReportWriter"]

# Why a value may differ from the paper, by kind of check.
REASONS = {
    "GII": "the paper does not state its design or workspace grids; a coarser grid (as with --quick) "
    "or another sampling of the workspace moves the optimum's GII by a few thousandths",
    "param": "the GII is flat near the optimum: designs one or two grid steps apart differ by well "
    "under 0.001 in GII, so the grid and the workspace sampling decide which one wins",
    "curve": "the curve is sampled at the sweep values on the stated grids; the paper's own sampling "
    "is not stated",
}


def _reason(check) -> str:
    what = check.what.split(": ")[-1]
    if what == "GII":
        return REASONS["GII"]
    if ":" in check.what and what not in ("peak GII",):
        return REASONS["param"]
    return REASONS["curve"]


class ReportWriter:
    """Writes the reproduction's files into ``folder`` as results come in.

    Parameters
    ----------
    folder : Path
    quick : bool
        Whether the run used the quick grids (said in the report).
    figures : bool
        Draw the figures (needs matplotlib).
    """

    def __init__(self, folder: Path, quick: bool, figures: bool = True) -> None:
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        self.quick = quick
        self.figures = figures
        self.results: list[ExampleResult] = []
        self.started = datetime.datetime.now().astimezone()
        # The run's wall time from this writer's creation to the last example's figure: the one
        # measurement the report and the console both show (the examples' own times leave out
        # the figures, and their sum once said 367 s where the console said 386 s).
        self._clock = time.perf_counter()
        self.seconds = 0.0
        self.figure_seconds = 0.0

    def add(self, result: ExampleResult) -> None:
        """Record one example: draw its figure and rewrite every file."""
        if self.figures:
            start = time.perf_counter()
            result.figures = self._draw(result)
            self.figure_seconds += time.perf_counter() - start
        self.results.append(result)
        self.seconds = time.perf_counter() - self._clock
        self.write()

    # -- files -----------------------------------------------------------------------
    def write(self) -> None:
        document = {
            "paper": "Stocco, Salcudean and Sassani, On the Use of Scaling Matrices for Task-Specific "
            "Robot Design, IEEE Trans. Robotics and Automation, 1999",
            "mode": "quick" if self.quick else "full",
            "started": self.started.isoformat(timespec="seconds"),
            "machine": self._machine(),
            "seconds": self.seconds,
            "figure_seconds": self.figure_seconds,
            "examples": [result.to_dict() for result in self.results],
        }
        write_json(self.folder / "results.json", document)
        markdown = self.markdown()
        write_atomic(self.folder / "REPORT.md", markdown.encode())
        write_atomic(self.folder / "report.html", self.html().encode())

    def _machine(self) -> str:
        import numba

        return (
            f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
            f"NumPy {np.__version__}, Numba {numba.__version__}"
        )

    # -- content ---------------------------------------------------------------------
    def _rows(self, result: ExampleResult) -> list[tuple[str, str, str, str, str, str]]:
        """Each check as (what, published, reproduced, difference, status, note).

        The status is ``"ok"``, ``"differs"`` (a counted check outside its
        tolerance) or ``"reported"`` (a check reported but not counted, that
        disagrees with the paper: shown in amber, never in green).
        """
        rows = []
        for check in result.checks:
            difference = ""
            with contextlib.suppress(ValueError):
                difference = f"{float(check.reproduced) - float(check.published):+.4g}"
            if check.informational and not check.agrees:
                status, note = "reported", f"reported, not counted; differs from the paper: {check.note}"
            elif check.informational:
                status, note = "ok", f"reported, not counted: {check.note}"
            elif check.passed:
                status, note = "ok", check.note
            else:
                status, note = "differs", f"{check.note}. Likely reason: {_reason(check)}"
            rows.append((check.what, check.published, check.reproduced, difference, status, note))
        return rows

    def _summary(self) -> tuple[int, int, str]:
        """Checks passed, checks counted, and the time in all as the console says it."""
        checks = [c for r in self.results for c in r.checks if not c.informational]
        examples = sum(r.seconds for r in self.results)
        seconds = f"{self.seconds:.0f} s in all ({examples:.0f} s for the examples"
        seconds += f", {self.figure_seconds:.0f} s for the figures)" if self.figures else ")"
        return sum(c.passed for c in checks), len(checks), seconds

    @staticmethod
    def _counts(result: ExampleResult) -> tuple[int, int]:
        points = result.rows + (result.sweep["points"] if result.sweep else [])
        return (sum(p["evaluations"] for p in points), sum(p["brute_force_evaluations"] for p in points))

    def markdown(self) -> str:
        passed, total, seconds = self._summary()
        lines = [
            "# Reproduction of Stocco, Salcudean and Sassani (1999)",
            "",
            f"Run: `isoscale reproduce{' --quick' if self.quick else ''}` on {self._machine()}, "
            f"started {self.started:%Y-%m-%d %H:%M %Z}. Every value comes from optimisation over the "
            f"stated grid with the Culling algorithm; none is the published design evaluated.",
            "",
            f"**{passed} of {total} checks within tolerance**, {seconds}.",
            "",
            "| example | source | checks | seconds | matrix evaluations | brute force |",
            "|---|---|---:|---:|---:|---:|",
        ]
        for result in self.results:
            counted = [c for c in result.checks if not c.informational]
            ok = sum(c.passed for c in counted)
            used, brute = self._counts(result)
            lines.append(
                f"| [{result.name}](#{result.name}) | {result.source} | {ok} / {len(counted)}"
                f"{'' if result.passed else ' ❌'} | {result.seconds:.1f} | {used:,} | {brute:,} |"
            )
        for result in self.results:
            lines += ["", f"## {result.name}", "", f"{result.title} ({result.source}).", ""]
            lines += ["| quantity | published | reproduced | difference | status |", "|---|---|---|---|---|"]
            for what, published, reproduced, difference, status, note in self._rows(result):
                shown = {
                    "ok": f"✅ {note}",
                    "differs": f'<span style="color:red">❌ differs: {note}</span>',
                    "reported": f'<span style="color:#b36b00">⚠ {note}</span>',
                }[status]
                lines.append(f"| {what} | {published} | {reproduced} | {difference} | {shown} |")
            lines += ["", *self._grids_markdown(result)]
            for figure in result.figures:
                lines += ["", f"![{result.name}]({figure})"]
        return "\n".join(lines) + "\n"

    def _grids_markdown(self, result: ExampleResult) -> list[str]:
        def describe(grid):
            parts = []
            for name, axis in grid.items():
                step = (
                    f" step {axis['step']:g}" if "step" in axis else (" log" if axis.get("spacing") else "")
                )
                parts.append(f"{name} {axis['min']:g}..{axis['max']:g}{step} ({axis['num']})")
            return ", ".join(parts)

        lines = []
        for row in result.rows:
            lines.append(
                f"- {row['label']}: design {describe(row['grid']['design'])}; workspace "
                f"{describe(row['grid']['workspace'])}; {row['evaluations']:,} matrix evaluations "
                f"of {row['brute_force_evaluations']:,} ({100 * row['evaluations'] / row['brute_force_evaluations']:.3f} %), "
                f"{row['seconds']:.1f} s; found {_format(row['reproduced']['design'])}"
            )
        if result.sweep:
            first = result.sweep["points"][0]["grid"]
            values = ", ".join(f"{p['value']:g}" for p in result.sweep["points"])
            lines.append(
                f"- sweep of tau_k/f at {values} cm; design grid at tau_k/f = "
                f"{result.sweep['points'][0]['value']:g}: {describe(first['design'])}; workspace "
                f"{describe(first['workspace'])}"
            )
            lines += [
                "",
                "| tau_k/f [cm] | GII | optimum | evaluations | seconds |",
                "|---:|---:|---|---:|---:|",
            ]
            for point in result.sweep["points"]:
                lines.append(
                    f"| {point['value']:g} | {point['gii']:.4f} | {_format(point['params'])} | "
                    f"{point['evaluations']:,} | {point['seconds']:.1f} |"
                )
        return lines

    def html(self) -> str:
        passed, total, seconds = self._summary()
        parts = [
            "<!DOCTYPE html><html><head><meta charset='utf-8'>",
            "<title>isoscale: reproduction of Stocco, Salcudean and Sassani (1999)</title>",
            "<style>body{font-family:sans-serif;max-width:70em;margin:2em auto;padding:0 1em}"
            "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:.3em .6em;"
            "text-align:left}.bad{color:#c00;font-weight:bold}.ok{color:#070}.warn{color:#b36b00}img{max-width:100%}</style>",
            "</head><body>",
            "<h1>Reproduction of Stocco, Salcudean and Sassani (1999)</h1>",
            f"<p>Run: <code>isoscale reproduce{' --quick' if self.quick else ''}</code> on "
            f"{html.escape(self._machine())}. Every value comes from optimisation over the stated grid.</p>",
            f"<p><b>{passed} of {total} checks within tolerance</b>, {seconds}.</p>",
        ]
        for result in self.results:
            parts.append(
                f"<h2 id='{result.name}'>{result.name}: {html.escape(result.title)} "
                f"({html.escape(result.source)})</h2>"
            )
            parts.append(
                "<table><tr><th>quantity</th><th>published</th><th>reproduced</th>"
                "<th>difference</th><th>status</th></tr>"
            )
            for what, published, reproduced, difference, kind, note in self._rows(result):
                status = {
                    "ok": f"<span class='ok'>within tolerance: {html.escape(note)}</span>",
                    "differs": f"<span class='bad'>differs: {html.escape(note)}</span>",
                    "reported": f"<span class='warn'>{html.escape(note)}</span>",
                }[kind]
                parts.append(
                    f"<tr><td>{html.escape(what)}</td><td>{html.escape(published)}</td>"
                    f"<td>{html.escape(reproduced)}</td><td>{difference}</td><td>{status}</td></tr>"
                )
            parts.append("</table><ul>")
            for line in self._grids_markdown(result):
                if line.startswith("- "):
                    parts.append(f"<li>{html.escape(line[2:])}</li>")
            parts.append("</ul>")
            for figure in result.figures:
                data = base64.b64encode((self.folder / figure).read_bytes()).decode()
                parts.append(f"<p><img alt='{result.name}' src='data:image/png;base64,{data}'></p>")
        parts.append("</body></html>")
        return "\n".join(parts) + "\n"

    # -- figures -----------------------------------------------------------------------
    def _draw(self, result: ExampleResult) -> list[str]:
        """Draw the example's figure offscreen (no pyplot state) and save it; its file name."""
        from .. import plots

        with plots.offscreen():
            if result.sweep is not None:
                name, figure = self._draw_sweep(result)
            else:
                name, figure = f"{result.name}.png", self._draw_designs(result)
        plots.save_figure(figure, self.folder / name)
        return [name]

    def _draw_designs(self, result: ExampleResult) -> Any:
        """The reproduced mechanism of each target, side by side."""
        from .. import plots

        targets = EXAMPLES[result.name].targets
        figure, axes = plots.subplots(1, len(targets), figsize=(5 * len(targets) + 1.4, 4.8), squeeze=False)
        for ax, row, target in zip(axes[0], result.rows, targets, strict=True):
            study = parse_study(study_data(target.name), row["study"])
            label = result.name if len(targets) == 1 else row["label"]
            plots.plot_mechanism(
                study.model,
                _model_params(study, row),
                workspace=study.workspace_grid(),
                ax=ax,
                title=f"{label}: {_format(row['reproduced']['params'])}, GII {row['reproduced']['gii']:.4f}",
                units=study.units_by_name(),
            )
        return figure

    def _draw_sweep(self, result: ExampleResult) -> tuple[str, Any]:
        from .. import plots

        assert result.sweep is not None
        name = f"{result.name}.png"

        def curve(sweep: dict[str, Any]) -> tuple[list[float], list[SimpleNamespace]]:
            points = sweep["points"]
            return [p["value"] for p in points], [
                SimpleNamespace(fun=p["gii"], x=p["params"]) for p in points
            ]

        values, results = curve(result.sweep)
        plan = EXAMPLES[result.name].sweep
        assert plan is not None
        study = parse_study(study_data(plan.study), plan.study)
        axis: dict[str, Any] = {"name": "tau_k / f [cm]", "log": True, "units": study.units_by_name()}
        fig7 = next((r for r in self.results if r.name == "fig7"), None)
        if result.name == "fig4":
            axes = plots.plot_sweep(
                values, results, params=["l1", "l2", "l3", "theta0"], label="Fig. 4 optimum", **axis
            )
        elif result.name == "fig8" and fig7 is not None and fig7.sweep is not None:
            axes = plots.plot_sweep(
                *curve(fig7.sweep), params=["l1", "l2", "l3"], label="homogeneous actuators (Fig. 7)", **axis
            )
            axes = plots.plot_sweep(
                values, results, params=["l1", "l2", "l3"], ax=axes, label="free actuators (Fig. 8)", **axis
            )
            name = "fig7-fig8.png"
        else:
            label = "free actuators (Fig. 8)" if result.name == "fig8" else "homogeneous actuators (Fig. 7)"
            axes = plots.plot_sweep(values, results, params=["l1", "l2", "l3"], label=label, **axis)
        return name, plots.figure_of(axes)


def _model_params(study, row) -> dict[str, float]:
    """The model's parameters of a reproduced design (without free actuator sizes)."""
    design = row["reproduced"]["design"]
    return {name: design[name] for name in study.model.design_names}


def _format(values: dict[str, Any]) -> str:
    return format_values(values, ".4g", skip=("l4", "link_mass", "actuator_mass"))
