"""The paper's examples: one table of published values, the study files, the reproduction.

- :mod:`.published`: ``published.toml`` (the one table of published values),
  the shipped study files ``studies/NAME.toml`` and :func:`paper_design`, a
  published design at the settings of its study;
- :mod:`.reproduce`: :func:`reproduce` optimises every example and compares
  it with the table;
- :mod:`.report`: the report of a reproduction (results.json, REPORT.md,
  report.html and the figures).
"""

from .published import (
    PaperDesign,
    PublishedCurve,
    PublishedDesign,
    paper_design,
    published_curves,
    published_designs,
    study_data,
    study_path,
)
from .reproduce import EXAMPLES, Check, ExampleResult, reproduce

__all__ = [
    "EXAMPLES",
    "Check",
    "ExampleResult",
    "PaperDesign",
    "PublishedCurve",
    "PublishedDesign",
    "paper_design",
    "published_curves",
    "published_designs",
    "reproduce",
    "study_data",
    "study_path",
]
