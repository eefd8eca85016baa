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


@pytest.mark.parametrize(
    "name, options",
    [
        ("planar-3rpr", {}),
        ("planar-rrr", {"branch": "down"}),
        ("planar-rpr", {}),
        ("planar-rr", {"branch": "up"}),
    ],
)
def test_every_built_in_model_passes_check_model(name, options, rng):
    from isoscale.testing import check_model

    model = get_model(name, **options)
    design, poses = random_cases(model, rng, 12)
    check_model(model, design, poses)


def test_check_model_names_the_first_entry_a_wrong_kernel_gets_wrong(rng):
    from numba import njit

    from isoscale.models import PlanarRRR
    from isoscale.models.planar_serial import kernel as _kernels
    from isoscale.testing import check_model

    @njit
    def transposed(design, pose, options, out):  # a kernel with a bug: J^T in place of J
        ok = _kernels.planar_rrr(design, pose, options, out)
        out[0, 1], out[1, 0] = out[1, 0], out[0, 1]
        return ok

    class Wrong(PlanarRRR):
        name = "wrong-rrr"

        def compiled(self):
            return transposed, np.array([-1.0])

    design, poses = random_cases(Wrong(), rng, 8)
    with pytest.raises(
        AssertionError,
        match=r"the compiled kernel differs from design_matrix at design \d+ .*"
        r"entry \[(0, 1|1, 0)\] is",
    ):
        check_model(Wrong(), design, poses)


def test_check_model_catches_a_batch_that_disagrees_with_one_pair(rng):
    from isoscale.models import PlanarRPR
    from isoscale.testing import check_model

    class Inconsistent(PlanarRPR):
        name = "inconsistent-rpr"

        def compiled(self):
            return None

        def _design_matrix(self, design, poses):
            matrix, valid = super()._design_matrix(design, poses)
            if matrix.ndim > 2:  # only in batches: a bug a test of one pair would miss
                matrix = matrix * 1.001
            return matrix, valid

    design, poses = random_cases(Inconsistent(), rng, 6)
    with pytest.raises(AssertionError, match="design_matrix of one pair differs from its batch"):
        check_model(Inconsistent(), design, poses)


def test_check_model_catches_a_kernel_that_leaves_entries_unwritten(rng):
    from numba import njit

    from isoscale.models import PlanarRRMass as PlanarRR
    from isoscale.testing import check_model

    @njit
    def diagonal_only(design, pose, options, out):  # forgets the off-diagonal entries
        full = np.empty((2, 2))
        ok = _kernels.planar_rr_mass(design, pose, options, full)
        out[0, 0], out[1, 1] = full[0, 0], full[1, 1]
        return ok

    from isoscale.models.planar_serial import kernel as _kernels

    class Partial(PlanarRR):
        name = "partial-rr"

        def compiled(self):
            return diagonal_only, super().compiled()[1]

    design, poses = random_cases(Partial(), rng, 6)
    with pytest.raises(AssertionError, match=r"the compiled kernel differs .* is nan"):
        check_model(Partial(), design, poses)


def test_check_model_needs_a_valid_pair():
    from isoscale.testing import check_model

    model = get_model("planar-rrr")
    with pytest.raises(AssertionError, match=r"no \(design, pose\) pair is valid"):
        check_model(model, [[1.0, 1.0, 1.0]], [[50.0, 50.0, 0.0]])  # far out of reach
