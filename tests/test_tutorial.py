"""The tutorial's five-bar (docs/your-own-mechanism.md, examples/fivebar.py) works as the tutorial says."""

import json
import sys
from pathlib import Path

import numpy as np
import pytest

from isoscale.cli.main import main
from isoscale.testing import check_model

EXAMPLES = Path(__file__).parents[1] / "examples"
sys.path.insert(0, str(EXAMPLES))
import fivebar  # noqa: E402


@pytest.fixture
def cases(rng):
    designs = np.column_stack([rng.uniform(2, 8, (25, 4)), rng.uniform(0, 6, 25)])
    poses = np.column_stack([rng.uniform(-3, 3, 40), rng.uniform(2, 9, 40)])
    return designs, poses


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


def test_the_study_file_beside_its_module_optimises_and_draws(tmp_path, capsys):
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
    assert main(["optimize", str(numpy_study), "--quiet", "--json", str(out)]) == 0
    assert json.loads(out.read_text())["best"]["params"] == best["params"]
