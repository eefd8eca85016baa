"""The README's Python examples run as printed, and its Quick start is what `.ci/run` expects."""

from __future__ import annotations

import re
from pathlib import Path
from typing import NamedTuple

import pytest

README = Path(__file__).parents[1] / "README.md"


class Block(NamedTuple):
    """A fenced code block: the line of its opening fence, its language and its section."""

    line: int
    language: str
    section: str
    code: str


def fenced_blocks(path: Path = README) -> list[Block]:
    """Every fenced block of a Markdown file, with the `## ` section it is under."""
    blocks: list[Block] = []
    section = ""
    fence: tuple[int, str] | None = None  # (line, language) of the open fence
    body: list[str] = []
    lines = path.read_text(encoding="utf-8").splitlines()
    for number, line in enumerate(lines, start=1):
        stripped = line.strip()
        if fence is None and stripped.startswith("```"):
            fence, body = (number, stripped[3:].strip()), []
        elif fence is not None and stripped == "```":
            blocks.append(Block(fence[0], fence[1], section, "\n".join(body)))
            fence = None
        elif fence is not None:
            body.append(line)
        elif line.startswith("## "):
            section = line[3:].strip()
    return blocks


PYTHON_BLOCKS = [block for block in fenced_blocks() if block.language == "python"]
PYTHON_IDS = [f"block{i}-line{b.line}" for i, b in enumerate(PYTHON_BLOCKS, start=1)]
# A block that starts a Dask cluster (worker processes that load the kernels anew) is slow.
PYTHON_PARAMS = [
    pytest.param(b, marks=pytest.mark.slow) if "LocalCluster" in b.code else b for b in PYTHON_BLOCKS
]


@pytest.mark.parametrize("block", PYTHON_PARAMS, ids=PYTHON_IDS)
def test_python_block_runs(block: Block, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The block runs in a fresh namespace, in an empty folder (nothing lands in the repo)."""
    monkeypatch.chdir(tmp_path)
    # Padding with blank lines makes a traceback point at the README's own line numbers.
    code = compile("\n" * block.line + block.code, str(README), "exec")
    exec(code, {"__name__": "__main__"})


def test_quick_start_is_what_ci_runs() -> None:
    """`.ci/run` takes exactly two commands from this block: reproduce, then the test suite.

    The first must install the bare package (no extras) and write the report to the default
    `isoscale-reproduction/` folder, which `.ci/run` checks.
    """
    blocks = [b for b in fenced_blocks() if (b.section, b.language) == ("Quick start", "bash")]
    assert blocks, "no ```bash block under '## Quick start'"
    lines = (line.strip() for line in blocks[0].code.splitlines())
    commands = [line for line in lines if line and not line.startswith("#")]
    assert len(commands) == 2, commands
    reproduce, tests = commands
    assert reproduce.startswith("pip install . && isoscale reproduce "), reproduce
    assert "--out" not in reproduce, reproduce
    assert re.fullmatch(r"""pip install (["']?)\.\[test\]\1 && python -m pytest\b.*""", tests), tests
