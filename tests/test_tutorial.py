"""The tutorial's five-bar (docs/your-own-mechanism.md, examples/fivebar.py) works as the tutorial says."""

import json
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest
from test_readme import fenced_blocks

from isoscale.cli.main import main
from isoscale.testing import check_model

EXAMPLES = Path(__file__).parents[1] / "examples"
TUTORIAL = Path(__file__).parents[1] / "docs" / "your-own-mechanism.md"
sys.path.insert(0, str(EXAMPLES))
import fivebar  # noqa: E402


@pytest.fixture
def cases(rng):
    designs = np.column_stack([rng.uniform(2, 8, (25, 4)), rng.uniform(0, 6, 25)])
    poses = np.column_stack([rng.uniform(-3, 3, 40), rng.uniform(2, 9, 40)])
    return designs, poses


@pytest.mark.slow
@pytest.mark.parametrize("model", [fivebar.FiveBar(), fivebar.CompiledFiveBar()])
def test_both_versions_pass_check_model(model, cases):
    check_model(model, *cases)


def test_the_jacobian_is_the_derivative_of_the_inverse_kinematics(cases):
    model, h = fivebar.FiveBar(), 1e-6
    designs, poses = cases
    matrix, valid = model.design_matrix(designs[:, None, :], poses[None])
    assert valid.mean() > 0.5
    steps = []
    for e in np.eye(2):
        plus, _ = model.inverse_kinematics(designs[:, None, :], poses[None] + h * e)
        minus, _ = model.inverse_kinematics(designs[:, None, :], poses[None] - h * e)
        steps.append((plus - minus) / (2 * h))
    finite = np.stack(steps, axis=-1)  # (designs, poses, joints, coordinates)
    np.testing.assert_allclose(matrix[valid], finite[valid], rtol=1e-5, atol=1e-7)


def forget_module(monkeypatch, name):
    """Let a test import module ``name`` afresh; whatever ``sys.modules`` held comes back after it."""
    monkeypatch.setitem(sys.modules, name, None)
    del sys.modules[name]


@pytest.mark.slow
def test_the_study_file_beside_its_module_optimises_and_draws(tmp_path, capsys, monkeypatch):
    out, pictures = tmp_path / "fivebar.json", tmp_path / "pictures"
    assert (
        main(
            [
                "optimize",
                str(EXAMPLES / "fivebar.toml"),
                "--quiet",
                "--json",
                str(out),
                "--plot",
                str(pictures),
            ]
        )
        == 0
    )
    best = json.loads(out.read_text())["best"]
    assert best["params"] == {"a1": 4.0, "a2": 4.0, "b1": 7.0, "b2": 7.0, "d": 4.0}
    assert best["gii"] == pytest.approx(0.5750, abs=5e-5) and best["on_boundary"] == []
    assert sorted(p.name for p in pictures.iterdir()) == ["ellipses.png", "isotropy.png", "mechanism.png"]
    # the NumPy version of the same study: the same optimum
    numpy_study = tmp_path / "numpy.toml"
    numpy_study.write_text(
        (EXAMPLES / "fivebar.toml").read_text().replace("fivebar:make_compiled", "fivebar:make")
    )
    (tmp_path / "fivebar.py").write_text((EXAMPLES / "fivebar.py").read_text())
    forget_module(monkeypatch, "fivebar")  # this test module imported examples/fivebar.py by name
    assert main(["optimize", str(numpy_study), "--quiet", "--json", str(out)]) == 0
    assert json.loads(out.read_text())["best"]["params"] == best["params"]
    assert sys.modules["fivebar"].__file__ == str(tmp_path / "fivebar.py")


def test_validate_names_the_module_it_would_run_and_imports_it_when_asked(capsys):
    assert main(["validate", str(EXAMPLES / "fivebar.toml")]) == 0
    out = capsys.readouterr().out
    assert f"would run    {EXAMPLES / 'fivebar.py'}" in out and "validate --import" in out
    assert main(["validate", "--import", str(EXAMPLES / "fivebar.toml")]) == 0
    assert "designs      266,175 (a1[13], a2[13], b1[15], b2[15], d[7])" in capsys.readouterr().out


def tutorial_block(language, containing):
    """The tutorial's one ``language`` block that contains ``containing``."""
    (block,) = [b for b in fenced_blocks(TUTORIAL) if b.language == language and containing in b.code]
    return block.code


def install_as_pip_would(project, site):
    """The tutorial's plugin project installed into ``site``: its module and a dist-info folder."""
    meta = project["project"]
    info = site / f"{meta['name'].replace('-', '_')}-{meta['version']}.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text(
        f"Metadata-Version: 2.1\nName: {meta['name']}\nVersion: {meta['version']}\n"
    )
    points = "".join(
        f"[{group}]\n" + "".join(f"{name} = {value}\n" for name, value in entries.items())
        for group, entries in meta["entry-points"].items()
    )
    (info / "entry_points.txt").write_text(points)
    for module in project["tool"]["setuptools"]["py-modules"]:
        (site / f"{module}.py").write_text((EXAMPLES / f"{module}.py").read_text())


@pytest.mark.slow
@pytest.mark.parametrize("name", ["fivebar", "fivebar:make_compiled"])
def test_the_installed_plugin_serves_a_study_in_any_folder(name, tmp_path, monkeypatch, capsys):
    # the tutorial's pyproject.toml, as pip would install it (importlib.metadata reads the
    # dist-info on sys.path as it reads any installed package's)
    site, folder = tmp_path / "site-packages", tmp_path / "anywhere"
    install_as_pip_would(tomllib.loads(tutorial_block("toml", '"isoscale.models"')), site)
    monkeypatch.syspath_prepend(str(site))
    forget_module(monkeypatch, "fivebar")
    folder.mkdir()  # no fivebar.py beside this study
    mechanism = tutorial_block("toml", 'model = "fivebar"')
    assert mechanism.startswith('[mechanism]\nmodel = "fivebar"')
    study = folder / "fivebar.toml"
    study.write_text(
        (EXAMPLES / "fivebar.toml").read_text().replace('"fivebar:make_compiled"', f'"{name}"', 1)
    )
    out = tmp_path / "fivebar.json"
    assert main(["optimize", str(study), "--quiet", "--json", str(out)]) == 0
    best = json.loads(out.read_text())["best"]
    assert best["params"] == {"a1": 4.0, "a2": 4.0, "b1": 7.0, "b2": 7.0, "d": 4.0}
    assert best["gii"] == pytest.approx(0.5750, abs=5e-5)
    assert sys.modules["fivebar"].__file__ == str(site / "fivebar.py")  # the installed copy ran
    capsys.readouterr()
    assert main(["validate", str(study)]) == 0
    assert f"imports      module fivebar ({site / 'fivebar.py'}) for {name}" in capsys.readouterr().out


def test_isoscale_models_lists_the_installed_plugins_and_shows_one(tmp_path, monkeypatch, capsys):
    site = tmp_path / "site-packages"
    install_as_pip_would(tomllib.loads(tutorial_block("toml", '"isoscale.models"')), site)
    monkeypatch.syspath_prepend(str(site))
    forget_module(monkeypatch, "fivebar")
    assert main(["models"]) == 0
    printed = capsys.readouterr().out
    assert "planar-3rpr: " in printed  # the built-in models first
    listed = printed.split("installed models (packages registering isoscale.models;", 1)[1]
    assert "  fivebar              fivebar:make_compiled (package isoscale-fivebar)\n" in listed
    assert "  fivebar-numpy        fivebar:make (package isoscale-fivebar)\n" in listed
    assert "fivebar" not in sys.modules  # listed from the package's metadata, nothing imported
    assert main(["models", "fivebar-numpy"]) == 0
    shown = capsys.readouterr().out
    assert shown.startswith("fivebar: ")
    assert (
        "  design parameters    a1 (length, m), a2 (length, m), b1 (length, m), b2 (length, m), d (length, m)\n"
        in (shown)
    )
    assert sys.modules["fivebar"].__file__ == str(site / "fivebar.py")  # the installed copy
