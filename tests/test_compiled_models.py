"""The compiled per-pair model matrices agree with the NumPy models."""

import numpy as np
import pytest

from isoscale import get_model


def random_cases(model, rng, count):
    names = model.design_names
    design = rng.uniform(0.0, 12.0, (count, len(names)))
    if "theta0" in names:
        design[:, names.index("theta0")] = rng.uniform(-180, 180, count)
    if "l4" in names:
        design[:, names.index("l4")] = 20.0
    if "link_mass" in names:
        design[:, 2:] = rng.uniform(1, 60, (count, 2))
    poses = np.column_stack(
        [rng.uniform(-8, 8, count), rng.uniform(-2, 18, count)]
        + ([rng.uniform(-180, 180, count)] if len(model.pose_names) == 3 else [])
    )
    return design, poses


@pytest.mark.parametrize(
    "name, options",
    [
        ("planar-3rpr", {}),
        ("planar-rrr", {"branch": "up"}),
        ("planar-rrr", {"branch": "down"}),
        ("planar-rpr", {}),
        ("planar-rr", {"branch": "up"}),
        ("planar-rr", {"branch": "down"}),
    ],
)
def test_compiled_matrix_matches_numpy(name, options, rng):
    model = get_model(name, **options)
    function, encoded = model.compiled()
    design, poses = random_cases(model, rng, 400)
    expected, valid = model.design_matrix(design, poses)
    assert 0 < valid.sum() < valid.size or name in ("planar-3rpr", "planar-rpr")
    out = np.empty(model.matrix_shape)
    for k in range(len(design)):
        ok = function(design[k], poses[k], encoded, out)
        assert ok == valid[k]
        if ok:
            np.testing.assert_allclose(out, expected[k], rtol=1e-10, atol=1e-10 * np.abs(expected[k]).max())
