"""The progress display: one live line on a terminal, plain lines every few seconds elsewhere."""

import fcntl
import io
import os
import struct
import subprocess
import sys
import termios
import time
from pathlib import Path

import pytest
from terminal import Terminal, screen
from test_culling import fig5a_problem

from isoscale.optimizers import cell_culling, cull, exhaustive_search
from isoscale.optimizers.progress import Progress, percent

SMALL = Path(__file__).parent / "studies" / "small.toml"


class Clock:
    """A clock the test moves by hand."""

    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


def display(stream, **options):
    clock = Clock()
    return Progress(True, stream, clock=clock, **options), clock


def test_a_terminal_shows_one_live_line_with_elapsed_time_eta_and_the_incumbent():
    term = Terminal()
    progress, clock = display(term)
    progress.update("culling: 10.0 % of designs decided, 900 survivors", fraction=0.1, best=0.1234)
    clock.now = 3.0
    progress.update("culling: 40.0 % of designs decided, 90 survivors", fraction=0.4, best=0.15)
    # 0.3 of the work in 3 s: the 0.6 left takes 6 s more
    assert screen(term.getvalue()) == [
        "culling: 40.0 % of designs decided, 90 survivors | best GII 0.1500 | 00:03 elapsed, ETA 00:06"
    ]
    clock.now = 64.0
    progress.update("culling: 100.0 % of designs decided, 0 survivors", fraction=1.0, best=0.1585)
    progress.close()
    # the last state stays, without an ETA once done, and the cursor is on the next line
    assert screen(term.getvalue()) == [
        "culling: 100.0 % of designs decided, 0 survivors | best GII 0.1585 | 01:04 elapsed",
        "",
    ]


def test_a_shorter_line_leaves_no_stale_text_on_a_terminal():
    term = Terminal()
    progress, clock = display(term)
    progress.update("culling: 1,000/11,520,000 scanned, 999 survivors, 0.011 % of brute force")
    clock.now = 1.0
    progress.update("survivors")
    assert screen(term.getvalue()) == ["survivors | 00:01 elapsed"]


def test_the_live_line_is_redrawn_at_most_every_interval():
    term = Terminal()
    progress, clock = display(term, interval=0.5)
    shown = []
    for now, text in [(0.0, "a"), (0.1, "b"), (0.4, "c"), (0.6, "d"), (0.8, "e")]:
        clock.now = now
        progress.update(text)
        shown.append(screen(term.getvalue())[0].split(" | ")[0])
    assert shown == ["a", "a", "a", "d", "d"]
    progress.close()  # the state not drawn yet is drawn last: never a stale line
    assert screen(term.getvalue()) == ["e | 00:00 elapsed", ""]


def test_a_plain_stream_gets_a_line_every_few_seconds_without_carriage_returns():
    log = io.StringIO()
    progress, clock = display(log, plain_interval=5.0)
    for k in range(25):  # 12 s
        clock.now = 0.5 * k
        progress.update(f"culling: step {k}", fraction=k / 40, best=0.1)
    progress.close()
    text = log.getvalue()
    assert "\r" not in text
    # at 5 s and 10 s each the state of that moment, and the last state at the end
    assert text.splitlines() == [
        "culling: step 10 | best GII 0.1000 | 00:05 elapsed, ETA 00:15",
        "culling: step 20 | best GII 0.1000 | 00:10 elapsed, ETA 00:10",
        "culling: step 24 | best GII 0.1000 | 00:12 elapsed, ETA 00:08",
    ]


def test_a_short_run_writes_no_line_to_a_plain_stream():
    log = io.StringIO()
    progress, clock = display(log, plain_interval=5.0)
    for k in range(8):
        clock.now = 0.5 * k
        progress.update(f"step {k}")
    progress.close()
    assert log.getvalue() == ""


def test_a_note_is_a_whole_line_above_the_live_line():
    term = Terminal()
    progress, clock = display(term)
    progress.update("culling: 10.0 % of designs decided")
    progress.note("compiling the 3-RPR kernels on first use, about 20 s; cached afterwards")
    assert screen(term.getvalue()) == [
        "compiling the 3-RPR kernels on first use, about 20 s; cached afterwards",
        "culling: 10.0 % of designs decided | 00:00 elapsed",
    ]
    clock.now = 2.0
    progress.update("culling: 20.0 % of designs decided")
    assert screen(term.getvalue())[1:] == ["culling: 20.0 % of designs decided | 00:02 elapsed"]


def test_a_note_before_any_line_and_on_a_plain_stream_is_written_at_once():
    for stream in (Terminal(), io.StringIO()):
        progress, _ = display(stream)
        progress.note("compiling the kernels")
        assert stream.getvalue() == "compiling the kernels\n"


def test_a_disabled_display_writes_nothing_and_imports_no_tqdm():
    code = (
        "import contextlib, io, sys\n"
        "from isoscale.cli.main import main\n"
        "from isoscale.optimizers.progress import Progress\n"
        "stream = io.StringIO()\n"
        "progress = Progress(False, stream)\n"
        "progress.update('culling', fraction=0.5, best=0.1); progress.note('compiling'); progress.close()\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        f"    code = main(['optimize', {str(SMALL)!r}, '--quiet'])\n"
        "print(repr(stream.getvalue()), code, 'tqdm' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["''", "0", "False"]


def test_the_time_left_is_told_only_where_it_can_be_estimated():
    term = Terminal()
    progress, clock = display(term, interval=0)
    progress.update("no fraction")
    clock.now = 5.0
    progress.update("no fraction")
    assert "ETA" not in screen(term.getvalue())[0]
    progress.update("first", fraction=0.2)
    clock.now = 5.5
    progress.update("half a second in", fraction=0.3)
    assert "ETA" not in screen(term.getvalue())[0]
    with progress.stage("pre-pass"):
        clock.now = 6.0
        progress.update("culling", fraction=0.5)
        clock.now = 8.0
        progress.update("culling", fraction=0.9)
        # the stage is a phase of its own: 0.4 in 2 s, 0.1 left
        assert screen(term.getvalue())[0] == "pre-pass: culling | 00:08 elapsed, ETA 00:00"
    clock.now = 9.0
    progress.update("culling", fraction=0.1)
    clock.now = 13.0
    progress.update("culling", fraction=0.3)
    assert screen(term.getvalue())[0] == "culling | 00:13 elapsed, ETA 00:14"


def test_a_display_closed_goes_on_with_a_new_line():
    term = Terminal()
    progress, clock = display(term)
    for k in (1, 2):
        with progress.stage(f"step {k} of 2"):
            clock.now += 1
            progress.update("culling: 100.0 % of designs decided", fraction=1.0)
            progress.close()
    assert screen(term.getvalue()) == [
        "step 1 of 2: culling: 100.0 % of designs decided | 00:01 elapsed",
        "step 2 of 2: culling: 100.0 % of designs decided | 00:02 elapsed",
        "",
    ]


def _pty(columns=None):
    master, slave = os.openpty()
    if columns is not None:
        fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, columns, 0, 0))
    return master, slave


@pytest.mark.parametrize("columns, width", [(40, 39), (None, None)])
def test_a_real_terminal_line_is_cut_to_its_width(columns, width):
    # one column less than the terminal's, which would wrap; a pseudo-terminal of size 0 x 0
    # (as under `script` or some CI runners) shows the whole line rather than nothing
    master, slave = _pty(columns)
    try:
        with open(slave, "w", closefd=False) as stream:
            progress = Progress(True, stream)
            progress.update("x" * 100)
            progress.close()
        output = os.read(master, 1 << 16).decode()
    finally:
        os.close(slave)
        os.close(master)
    [line] = [line for line in screen(output) if line]
    assert line == ("x" * 100 + " | 00:00 elapsed")[:width]


@pytest.mark.parametrize(
    "fraction, text", [(0.0, "0.0 %"), (0.12345, "12.3 %"), (0.99999, "99.9 %"), (1.0, "100.0 %")]
)
def test_percent_says_100_only_when_all_is_done(fraction, text):
    assert percent(fraction) == text


def drawn(text):
    """Every state drawn on a terminal, in order (the texts between carriage returns; a state
    drawn again, as tqdm does when it closes the line, once)."""
    states = [part.rstrip() for part in text.replace("\n", "\r").split("\r") if part.strip()]
    return [s for k, s in enumerate(states) if k == 0 or s != states[k - 1]]


def test_polling_shows_a_call_in_progress_and_its_end():
    term = Terminal()
    progress = Progress(True, term, interval=0.01)
    polls = []

    def poll():
        polls.append(len(polls))
        progress.update(f"poll {polls[-1]}")

    with progress.polling(poll):
        time.sleep(0.3)  # releases the GIL, as a parallel Numba loop does
    assert len(polls) >= 3
    progress.close()  # the poll after the call is the last state
    assert drawn(term.getvalue())[-1].startswith(f"poll {polls[-1]} | ")
    quiet = Progress(False)
    with quiet.polling(lambda: pytest.fail("a disabled display polls")):
        time.sleep(0.05)


def test_cells_show_the_fraction_decided_and_make_the_same_evaluations():
    problem = fig5a_problem(step=1)  # 36,000 designs: a pre-pass, then cells prune most
    plain = cell_culling(problem)
    term = Terminal()
    shown = cell_culling(problem, progress=Progress(True, term, interval=0))
    assert (shown.index, shown.fun, shown.nfev, shown.interval_evaluations) == (
        plain.index,
        plain.fun,
        plain.nfev,
        plain.interval_evaluations,
    )
    states = drawn(term.getvalue())
    cells = [s for s in states if s.startswith("cells: ")]
    assert cells and all(" % of designs decided, " in s and " survivors | best GII " in s for s in cells)
    decided = [float(s.split("cells: ")[1].split(" %")[0]) for s in cells]
    assert decided == sorted(decided) and 90 < decided[-1] < 100
    assert states[-1].startswith(
        f"culling: 100.0 % of designs decided, 0 survivors | best GII {plain.fun:.4f}"
    )


def test_exhaustive_search_shows_the_designs_done():
    problem = fig5a_problem(step=3)
    term = Terminal()
    result = exhaustive_search(problem, chunk_size=500, progress=Progress(True, term, interval=0))
    states = drawn(term.getvalue())
    assert states[0].startswith(f"exhaustive: 21.7 % of designs (500/{problem.size:,}) | best GII ")
    assert states[-1].startswith(
        f"exhaustive: 100.0 % of designs ({problem.size:,}/{problem.size:,}) | best GII {result.fun:.4f} | "
    )


def test_a_run_by_blocks_shows_the_blocks_done(tmp_path):
    problem = fig5a_problem(step=3)
    term = Terminal()
    result = cull(
        problem, checkpoint=tmp_path / "ck.json", block_size=1000, progress=Progress(True, term, interval=0)
    )
    states = drawn(term.getvalue())
    assert [s.split(",")[0] for s in states if s.startswith("culling: blocks")] == [
        "culling: blocks 1/3",
        "culling: blocks 2/3",
        "culling: blocks 3/3",
    ]
    assert f"best GII {result.fun:.4f}" in states[-1]


def test_no_stderr_is_no_display(monkeypatch):
    monkeypatch.setattr(sys, "stderr", None)  # as under pythonw
    progress = Progress(True)
    progress.update("culling", fraction=0.5)
    progress.note("compiling")
    progress.close()
    assert not progress.enabled
