"""The generator of cached entry modules (isoscale.codegen): its text, its checks, failures, cleanup.

A toy template (one function, one constant) keeps the compiles to a few seconds.
"""

import importlib
import inspect
import logging
import os
import sys
import textwrap
import time
from types import SimpleNamespace

import numpy as np
import pytest

from isoscale import codegen

TOY = """
from numba import njit, prange

from isoscale.codegen import EntryTemplate


@njit(inline="always")
def _half(x):
    return 0.5 * x


def scaled(
    kernel,
    factor,
    values,
    out,
):
    for i in prange(values.size):
        out[i] = kernel(values[i]) * factor[0] + _half(values[i])


def scaled_flat(kernel, factor, values, out):  # the same, its header on one line
    for i in prange(values.size):
        out[i] = kernel(values[i]) * factor[0] + _half(values[i])


SCALED = EntryTemplate(scaled, functions=("kernel",), constants=("factor",), prefix="isoscale_toy")
FLAT = EntryTemplate(scaled_flat, functions=("kernel",), constants=("factor",), prefix="isoscale_toy")
"""

KERNEL = """
from numba import njit


@njit
def triple(x):
    return 3.0 * x
"""

TWICE = ((2,),)  # the toy's constant: out = 3 x * 2 + x / 2


@pytest.fixture
def toy(tmp_path, monkeypatch):
    source, folder = tmp_path / "source", tmp_path / "cache"
    source.mkdir()
    folder.mkdir()
    (source / "codegen_toy.py").write_text(TOY)
    (source / "codegen_kernel.py").write_text(KERNEL)
    monkeypatch.syspath_prepend(str(source))
    monkeypatch.setattr(codegen, "_generated_folder", lambda: folder)
    monkeypatch.setattr(codegen, "_ENTRIES", {})
    monkeypatch.setattr(codegen, "_REPORTED", set())
    module = importlib.import_module("codegen_toy")
    kernel = importlib.import_module("codegen_kernel").triple
    yield SimpleNamespace(template=module.SCALED, flat=module.FLAT, kernel=kernel, folder=folder)
    for name in list(sys.modules):  # the toy's modules and its generated entries
        if name.startswith(("codegen_toy", "codegen_kernel", "isoscale_toy_")):
            del sys.modules[name]


def _reload(path):
    """Forget the loaded entry of ``path``, as a new process would."""
    codegen._ENTRIES.clear()
    sys.modules.pop(path.stem, None)


def test_templates_render_the_same_text_twice(toy):
    names = [("codegen_kernel", "triple")]
    text = codegen.render(toy.template, names, TWICE, "0" * 16)
    assert text == codegen.render(toy.template, names, TWICE, "0" * 16)
    # one import list, derived from the globals the function reads
    assert "\nfrom codegen_toy import _half, prange\n" in text
    assert "\nfrom codegen_kernel import triple as kernel\nfactor = (2,)\n" in text
    assert "\ndef scaled(\n    values,\n    out,\n):\n" in text
    # the header's layout is not read: a one-line header is cut at the same parameter
    flat = codegen.render(toy.flat, names, TWICE, "0" * 16)
    assert "\ndef scaled_flat(\n    values, out):  # the same, its header on one line\n" in flat
    for generated in (text, flat):
        compile(generated, "generated", "exec")


def test_the_passes_templates_render_the_same_text_twice():
    from isoscale._certification_kernels import POSE_CELLS
    from isoscale.optimizers._cell_search import CELL_SEARCH
    from isoscale.optimizers._fused import FUSED

    one = [("isoscale.models._kernels", "planar_3rpr")]
    two = [*one, ("isoscale.models._enclosures", "planar_3rpr")]
    for template, names, constants in (
        (FUSED, one, ((3, 3, 0),)),
        (CELL_SEARCH, two, ()),
        (POSE_CELLS, two, ()),
    ):
        text = codegen.render(template, names, constants, "0" * 16)
        assert text == codegen.render(template, names, constants, "0" * 16)
        assert f"\ndef {template.function.__name__}(\n    options," in text
        compile(text, template.prefix, "exec")


def test_a_templates_source_is_inspects(toy):
    # (read from its code object's lines, not by tokenizing: for these, inspect's very text)
    from isoscale._certification_kernels import POSE_CELLS
    from isoscale.optimizers._cell_search import CELL_SEARCH
    from isoscale.optimizers._fused import FUSED

    for template in (FUSED, CELL_SEARCH, POSE_CELLS, toy.template, toy.flat):
        source, definition = codegen._definition(template.function)
        assert source == textwrap.dedent(inspect.getsource(template.function))
        assert definition.name == template.function.__name__


def test_a_template_names_its_bound_parameters_first():
    def entry(options, kernel, out):
        pass

    with pytest.raises(ValueError, match="first parameters must be kernel"):
        codegen.EntryTemplate(entry, functions=("kernel",), prefix="isoscale_bad")


def test_a_tampered_cached_file_is_detected_and_rewritten_not_run(toy, caplog):
    entry, cached = codegen.entry_for(toy.template, toy.kernel, constants=TWICE)
    assert cached
    (path,) = toy.folder.glob("isoscale_toy_codegen_kernel_triple_2_*.py")
    text = path.read_text()
    path.write_text(text + "\nraise RuntimeError('the tampered file ran')\n")
    _reload(path)
    # Asking whether a run would compile writes nothing: the file is not the expected one.
    asked, cached = codegen.entry_for(toy.template, toy.kernel, constants=TWICE, create=False)
    assert asked is toy.template.uncached and not cached
    assert "tampered" in path.read_text()
    with caplog.at_level(logging.INFO, logger="isoscale.codegen"):
        again, cached = codegen.entry_for(toy.template, toy.kernel, constants=TWICE)
    assert cached and again is not toy.template.uncached  # (had it run, it would have fallen back)
    assert path.read_text() == text
    assert [r.levelno for r in caplog.records] == [logging.INFO]  # noted, not a failure
    values, out = np.arange(4.0), np.empty(4)
    again(values, out)
    np.testing.assert_allclose(out, 6.5 * values)


@pytest.mark.parametrize("broken", ["write", "folder"])
def test_a_failure_is_logged_once_with_its_reason(broken, toy, monkeypatch, caplog):
    if broken == "write":

        def write_atomic(path, data):
            raise OSError(28, "No space left on device")

        monkeypatch.setattr(codegen, "write_atomic", write_atomic)
        reason = "No space left on device"
    else:
        monkeypatch.setattr(codegen, "_generated_folder", lambda: None)
        reason = "no writable cache folder"
    with caplog.at_level(logging.WARNING, logger="isoscale.codegen"):
        for _ in range(3):
            entry, cached = codegen.entry_for(toy.template, toy.kernel, constants=TWICE)
            assert entry is toy.template.uncached and not cached
    (record,) = caplog.records
    assert record.levelno == logging.WARNING
    message = record.getMessage()
    assert reason in message and "isoscale_toy_codegen_kernel_triple_2" in message
    assert "falling back to compiling it in every process" in message
    assert list(toy.folder.iterdir()) == []
    if broken == "write":  # the fallback gives the same values
        values, out = np.arange(4.0), np.empty(4)
        entry(toy.kernel, (2,), values, out)
        np.testing.assert_allclose(out, 6.5 * values)


def test_stale_files_are_removed(toy):
    codegen.entry_for(toy.template, toy.kernel, constants=((5,),))  # another constant's entry
    codegen.entry_for(toy.template, toy.kernel, constants=TWICE)
    (path,) = toy.folder.glob("isoscale_toy_codegen_kernel_triple_2_*.py")
    (other,) = toy.folder.glob("isoscale_toy_codegen_kernel_triple_5_*.py")
    stem = path.stem[: -len("_0123456789abcdef")]
    stale, recent = toy.folder / f"{stem}_{'0' * 16}.py", toy.folder / f"{stem}_{'1' * 16}.py"
    caches = toy.folder / "__pycache__"
    caches.mkdir(exist_ok=True)
    stale_caches = [
        caches / f"{stale.stem}.scaled-12.py311.nbi",
        caches / f"{stale.stem}.scaled-12.py311.1.nbc",
    ]
    unrelated = toy.folder / "notes.py"
    for file in (stale, recent, unrelated, *stale_caches):
        file.write_text("# an older isoscale's entry\n")
    old = time.time() - 2 * codegen.STALE_AFTER
    for file in (stale, other, unrelated, *stale_caches):
        os.utime(file, (old, old))
    path.unlink()  # a new entry is written: its stale files go
    _reload(path)
    entry, cached = codegen.entry_for(toy.template, toy.kernel, constants=TWICE)
    assert cached and path.exists()
    assert not stale.exists() and not any(file.exists() for file in stale_caches)
    # a recent file of another hash (another checkout in use), other entries, other files stay
    assert recent.exists() and other.exists() and unrelated.exists()
