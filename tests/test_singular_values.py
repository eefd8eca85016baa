"""Tests for isoscale.numerics.singular_values.extreme_singular_values."""

import os
import subprocess
import sys
from pathlib import Path

import mpmath
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import isoscale
from isoscale.numerics.singular_values import extreme_singular_values

# Required accuracy against the exact singular values of the float64 matrix.
SMAX_RTOL = 1e-12
SMIN_RTOL = 1e-7  # for condition numbers up to 1e8
SINGULAR_RTOL = 1e-14  # sigma_min / sigma_max of an exactly singular matrix
EPS = np.finfo(np.float64).eps


def _kernels():
    from isoscale.numerics import _svd_kernels

    return _svd_kernels


def _orthogonal(rng, n):
    q, r = np.linalg.qr(rng.standard_normal((n, n)))
    return q * np.sign(np.diag(r))


def _constructed(rng, s, n=None, m=None):
    """U diag(s) V^T (rounded to float64) with random orthogonal U, V."""
    n = len(s) if n is None else n
    m = len(s) if m is None else m
    d = np.zeros((n, m))
    d[: len(s), : len(s)] = np.diag(s)
    return _orthogonal(rng, n) @ d @ _orthogonal(rng, m).T


def _exact_extremes(a):
    """Smallest and largest singular value of the float64 matrix, 40 digits."""
    with mpmath.workdps(40):
        s = mpmath.svd_r(mpmath.matrix(a.tolist()), compute_uv=False)
        s = sorted(float(x) for x in s)
    return s[0], s[-1]


def _relative_errors(matrices):
    """Worst relative errors of (sigma_min, sigma_max) over a list of matrices."""
    smin, smax = extreme_singular_values(np.array(matrices))
    worst_min = worst_max = 0.0
    for a, lo, hi in zip(matrices, smin, smax, strict=True):
        ref_lo, ref_hi = _exact_extremes(a)
        worst_min = max(worst_min, abs(lo - ref_lo) / ref_lo)
        worst_max = max(worst_max, abs(hi - ref_hi) / ref_hi)
    return worst_min, worst_max


def _spectra(n, family, rng):
    """Singular value sets (descending) of the hard families, for n singular values."""
    inner = n - 2  # values between the largest and the smallest, when n > 2
    if family == "condition":
        return [
            (1.0, *np.sort(c ** -rng.uniform(size=max(inner, 0)))[::-1], 1.0 / c)[-n:]
            for c in np.logspace(0, 8, 17)
        ]
    if family == "close_small":  # the two smallest nearly equal
        out = []
        for t in (1e-8, 1e-6, 1e-4, 1e-2):
            for d in (1e-12, 1e-9, 1e-6, 1e-3):
                middle = np.sort(rng.uniform(t, 1.0, size=max(n - 3, 0)))[::-1]
                out.append((1.0, *middle, t * (1 + d), t)[-n:])
        return out
    if family == "close_large":  # the two largest nearly equal
        out = []
        for d in (1e-14, 1e-12, 1e-9, 1e-6, 1e-4, 1e-2):
            for t in (1e-8, 1e-3, 0.5):
                middle = np.sort(rng.uniform(t, 1 - d, size=max(n - 3, 0)))[::-1]
                out.append((1.0, 1 - d, *middle, t)[:n])
        return out
    if family == "all_equal":
        return [(c,) * n for c in (1.0, 3.7, 1 + 1e-12)]
    raise ValueError(family)


# Every square size, and the non-square shapes of redundant and 6-DOF mechanisms.
ACCURACY_SHAPES = [(n, n) for n in range(2, 8)] + [(7, 6), (6, 7), (6, 3), (3, 6), (5, 2), (2, 7), (7, 1)]


@pytest.mark.parametrize("shape", ACCURACY_SHAPES)
@pytest.mark.parametrize("family", ["condition", "close_small", "close_large", "all_equal"])
@pytest.mark.parametrize("scale", [1.0, 1e150, 1e-150])
def test_accuracy_against_mpmath(shape, family, scale):
    k = min(shape)
    rng = np.random.default_rng([*shape, len(family), int(np.log10(scale)) + 200])
    copies = 3 if max(shape) <= 3 else 1
    spectra = _spectra(k, family, rng)
    matrices = [scale * _constructed(rng, s, *shape) for s in spectra for _ in range(copies)]
    worst_min, worst_max = _relative_errors(matrices)
    assert worst_max <= SMAX_RTOL
    assert worst_min <= SMIN_RTOL


def test_accuracy_random_gaussian():
    rng = np.random.default_rng(2024)
    for n in range(2, 8):
        matrices = list(rng.standard_normal((100 if n <= 3 else 30, n, n)))
        worst_min, worst_max = _relative_errors(matrices)
        assert worst_max <= SMAX_RTOL
        assert worst_min <= SMIN_RTOL


def test_accuracy_fallback_batch():
    # s2 == s3 (or s1 == s2) exactly: every matrix takes the Ritz fallback,
    # inside a batch large enough for the vectorised loops.
    rng = np.random.default_rng(5)
    matrices = [
        _constructed(rng, s)
        for s in [(1.0, 1.0, 0.5), (2.0, 1e-7, 1e-7), (1.0, 1.0, 1e-8)]
        for _ in range(20)
    ]
    k = _kernels()
    assert all(k._extremes_3x3_closed(*a.ravel())[2] < k._S_MIN for a in matrices)
    worst_min, worst_max = _relative_errors(matrices)
    assert worst_max <= SMAX_RTOL
    assert worst_min <= SMIN_RTOL


@pytest.mark.parametrize("shape", [(8, 8), (9, 4), (3, 8)])
def test_accuracy_lapack_path(shape):
    rng = np.random.default_rng(list(shape))
    k = min(shape)
    matrices = [_constructed(rng, np.logspace(0, -c, k), *shape) for c in (0, 1, 2, 4)]
    worst_min, worst_max = _relative_errors(matrices)
    # LAPACK: sigma_min to ~eps * sigma_max absolute; cond <= 1e4 here.
    assert worst_max <= SMAX_RTOL
    assert worst_min <= 1e-11


@pytest.mark.parametrize("shape", [(1, 1), (1, 5), (4, 1), (2, 1, 3), (3, 6, 1)])
def test_vectors(shape):
    rng = np.random.default_rng(3)
    a = rng.standard_normal(shape)
    smin, smax = extreme_singular_values(a)
    expected = np.linalg.norm(a.reshape(*shape[:-2], -1), axis=-1)
    assert isinstance(smin, np.ndarray) and isinstance(smax, np.ndarray)
    assert smax.shape == shape[:-2]
    np.testing.assert_allclose(smax, expected, rtol=4 * EPS)
    np.testing.assert_array_equal(smin, smax)


@pytest.mark.parametrize("scale", [1e300, 1e-300, 1e-320])
def test_vectors_no_overflow(scale):
    a = scale * np.array([[3.0, 4.0]])
    smin, smax = extreme_singular_values(a)
    assert smax == pytest.approx(5 * scale, rel=1e-15 if scale > 1e-300 else 1e-2)
    assert smin == smax


@pytest.mark.parametrize("shape", [(2, 2), (3, 3), (4, 4), (1, 3)])
def test_zero_matrix(shape):
    smin, smax = extreme_singular_values(np.zeros((4, *shape)))
    np.testing.assert_array_equal(smin, 0.0)
    np.testing.assert_array_equal(smax, 0.0)


SINGULAR_3X3 = [
    [[1, 2, 3], [1, 2, 3], [4, 5, 6]],  # repeated row
    [[1, 1, 3], [2, 2, 5], [7, 7, 6]],  # repeated column
    [[0, 0, 0], [2, 3, 5], [7, 1, 6]],  # zero row
    [[1, 2, 3], [4, 5, 6], [7, 8, 9]],  # rank 2
    [[1, 2, 3], [2, 4, 6], [-3, -6, -9]],  # rank 1
    [[0.1, 0.2, 0.3], [0.4, 0.5, 0.6], [0.5, 0.7, 0.9]],  # rank 2 up to rounding
    [[1e150, 2e150, 0], [3e150, 6e150, 0], [0, 0, 5e150]],
    [[0, 0, 0], [0, 0, 0], [0, 0, 1e-150]],
]
SINGULAR_2X2 = [
    [[1, 2], [2, 4]],
    [[0, 0], [3, 4]],
    [[0.1, 0.3], [0.2, 0.6]],
    [[1e-150, 0], [0, 0]],
]


@pytest.mark.parametrize("a", SINGULAR_3X3 + SINGULAR_2X2)
def test_singular(a):
    smin, smax = extreme_singular_values(np.array(a, dtype=float))
    assert isinstance(smin, np.ndarray) and smin.shape == ()
    assert np.isfinite(smin) and smin >= 0.0
    assert smin <= SINGULAR_RTOL * smax
    assert smax == pytest.approx(np.linalg.svd(np.array(a, float), compute_uv=False)[0], rel=1e-13)


def test_scalar_routines_match_batch():
    k = _kernels()
    rng = np.random.default_rng(11)
    hard = [_constructed(rng, s) for s in [(1.0, 1.0, 0.5), (1.0, 1e-8, 1e-8)] * 4]
    for n, scalar in ((2, k.extremes_2x2), (3, k.extremes_3x3)):
        stack = rng.standard_normal((40, n, n))
        if n == 3:
            stack[::5] = hard
        for shape in [(40,), (5, 8), (2, 2, 10)]:
            a = stack.reshape(*shape, n, n)
            smin, smax = extreme_singular_values(a)
            assert smin.shape == smax.shape == shape
            expected = np.array([scalar(*m.ravel()) for m in stack]).reshape(*shape, 2)
            # Vectorised and scalar code may contract FMAs differently.
            np.testing.assert_allclose(smin, expected[..., 0], rtol=4 * EPS, atol=0)
            np.testing.assert_allclose(smax, expected[..., 1], rtol=4 * EPS, atol=0)


def test_scalar_routines_callable_from_njit():
    from numba import njit

    k = _kernels()
    extremes_2x2, extremes_3x3 = k.extremes_2x2, k.extremes_3x3

    @njit
    def condition_numbers(a2, a3):
        out = np.empty(2)
        lo, hi = extremes_2x2(a2[0, 0], a2[0, 1], a2[1, 0], a2[1, 1])
        out[0] = hi / lo
        lo, hi = extremes_3x3(
            a3[0, 0], a3[0, 1], a3[0, 2], a3[1, 0], a3[1, 1], a3[1, 2], a3[2, 0], a3[2, 1], a3[2, 2]
        )
        out[1] = hi / lo
        return out

    out = condition_numbers(np.diag([4.0, 2.0]), np.diag([1.0, 8.0, 2.0]))
    np.testing.assert_allclose(out, [2.0, 8.0], rtol=4 * EPS)


def test_output_shapes_and_input_conversion():
    smin, smax = extreme_singular_values([[3, 0], [0, -2]])  # ints, list
    assert smin.shape == smax.shape == ()
    assert smin.dtype == smax.dtype == np.float64
    assert (float(smin), float(smax)) == (2.0, 3.0)
    a = np.random.default_rng(0).standard_normal((4, 3, 5))
    for view in (a[:, :, 1:4], np.swapaxes(a[:, :, :3], -1, -2), a[:, :, :3].astype(np.float32)):
        smin, smax = extreme_singular_values(view)
        s = np.linalg.svd(view.astype(float), compute_uv=False)
        np.testing.assert_allclose(smax, s[:, 0], rtol=1e-14)
        assert np.all(np.abs(smin - s[:, -1]) <= 1e-14 * s[:, 0])


@pytest.mark.parametrize("shape", [(0, 3, 3), (2, 0, 2, 2), (0, 4, 5), (0, 1, 3)])
def test_empty_batch(shape):
    smin, smax = extreme_singular_values(np.zeros(shape))
    assert smin.shape == smax.shape == shape[:-2]


@pytest.mark.parametrize("bad", [np.array(1.0), np.ones(3), np.ones((3, 0)), np.ones((2, 0, 3))])
def test_bad_shape(bad):
    with pytest.raises(ValueError, match="matrices"):
        extreme_singular_values(bad)


@pytest.mark.parametrize("shape", [(2, 2), (3, 3), (1, 4), (4, 1), (4, 4), (2, 5)])
@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf])
def test_non_finite(shape, value):
    a = np.ones((2, 3, *shape))
    a[1, 2, -1, 0] = value
    with pytest.raises(ValueError, match=r"matrices contains non-finite.*\(1, 2\)"):
        extreme_singular_values(a)


@pytest.mark.parametrize("n", [2, 3])
@pytest.mark.parametrize("value", [np.nan, np.inf])
def test_non_finite_every_position(n, value):
    # Every entry position, among finite entries of mixed magnitude: the
    # kernels' max/min selects must not drop the NaN.
    magnitudes = 10.0 ** np.arange(n * n).reshape(n, n)
    base = np.random.default_rng(1).standard_normal((n, n)) * magnitudes
    stack = np.repeat(base[None], n * n, axis=0)
    stack.reshape(n * n, n * n)[np.arange(n * n), np.arange(n * n)] = value
    scalar = _kernels().extremes_2x2 if n == 2 else _kernels().extremes_3x3
    for k in range(n * n):
        with pytest.raises(ValueError, match=r"non-finite.*\(0,\)"):
            extreme_singular_values(stack[k : k + 1])
        smin, smax = scalar(*stack[k].ravel())
        assert np.isnan(smin) and np.isnan(smax)


def test_non_finite_with_huge_entries():
    # inf next to finite entries at the top of the range, and NaN entries
    # that max/min selects inside the kernels could drop.
    for n in (2, 3):
        a = np.full((n, n), 1e308)
        a[0, 0] = np.inf
        with pytest.raises(ValueError, match="matrices"):
            extreme_singular_values(a)
        a = np.zeros((n, n))
        a[-1, -1] = np.nan
        with pytest.raises(ValueError, match="matrices"):
            extreme_singular_values(a)


def test_huge_finite_entries_are_finite():
    # Largest entry above 2**1023: the power-of-two scaling is clamped there.
    for a in ([[1e308, 1e307], [0.0, 5e307]], [[1e308, 1e307, 0.0], [0.0, 5e307, 0.0], [1e306, 0.0, 2e307]]):
        a = np.array(a)
        smin, smax = extreme_singular_values(a)
        s = np.linalg.svd(a, compute_uv=False)
        assert smax == pytest.approx(s[0], rel=1e-14)
        assert smin == pytest.approx(s[-1], rel=1e-12)


@pytest.mark.parametrize("shape", [(2, 2), (3, 3), (1, 4), (4, 4)])
def test_overflowing_sigma_max_is_inf(shape):
    # Finite entries but sigma_max = 1e308 * sqrt(n * m) > 1.8e308: inf, no error.
    smin, smax = extreme_singular_values(np.full(shape, 1e308))
    assert smax == np.inf
    if min(shape) == 1:
        assert smin == np.inf
    else:  # rank 1
        assert 0.0 <= smin <= 1e-14 * 1e308


def test_complex_rejected():
    with pytest.raises(TypeError, match="matrices"):
        extreme_singular_values(np.eye(3) * 1j)


def test_import_does_not_import_numba():
    src = str(Path(isoscale.__file__).resolve().parents[1])
    code = (
        "import sys, isoscale.numerics.singular_values; assert 'numba' not in sys.modules, 'numba imported'"
    )
    env = {**os.environ, "PYTHONPATH": src}
    subprocess.run([sys.executable, "-c", code], check=True, env=env)


# --- property tests against LAPACK ------------------------------------------

_matrix_dims = st.integers(1, 7)
_batch_shapes = hnp.array_shapes(min_dims=0, max_dims=3, min_side=1, max_side=3)
_entries = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False)


def _assert_close_to_lapack(a, smin, smax):
    s = np.linalg.svd(a, compute_uv=False)
    ref_max, ref_min = s[..., 0], s[..., -1]
    np.testing.assert_allclose(smax, ref_max, rtol=SMAX_RTOL, atol=0)
    # Both are accurate to ~eps * sigma_max absolute.
    assert np.all(np.abs(smin - ref_min) <= 1e-12 * ref_max)
    assert np.all(smin >= 0.0)


@st.composite
def _stacks(draw):
    shape = (*draw(_batch_shapes), draw(_matrix_dims), draw(_matrix_dims))
    a = draw(hnp.arrays(np.float64, shape, elements=_entries))
    return a * 10.0 ** draw(st.sampled_from([0, -150, 150, -7, 7]))


@settings(deadline=None, max_examples=150)
@given(_stacks())
def test_property_random_stacks(a):
    smin, smax = extreme_singular_values(a)
    assert smin.shape == smax.shape == a.shape[:-2]
    _assert_close_to_lapack(a, smin, smax)


@st.composite
def _near_singular(draw):
    n, m = draw(_matrix_dims), draw(_matrix_dims)
    rank = draw(st.integers(0, max(min(n, m) - 1, 0)))
    seed = draw(st.integers(0, 2**32 - 1))
    noise = draw(st.sampled_from([0.0, 1e-15, 1e-12, 1e-9]))
    rng = np.random.default_rng(seed)
    batch = draw(_batch_shapes)
    a = rng.standard_normal((*batch, n, rank)) @ rng.standard_normal((*batch, rank, m))
    return a + noise * rng.standard_normal(a.shape)


@settings(deadline=None, max_examples=150)
@given(_near_singular())
def test_property_near_singular(a):
    smin, smax = extreme_singular_values(a)
    _assert_close_to_lapack(a, smin, smax)


@st.composite
def _exactly_singular(draw):
    """Integer matrices of rank < min(n, m); square ones with a repeated or zero row/column."""
    kind = draw(st.sampled_from(["low_rank", "repeated_row", "repeated_col", "zero_row"]))
    n = draw(st.integers(2, 7))
    if kind == "low_rank":
        m = draw(st.integers(2, 7))
        rank = draw(st.integers(0, min(n, m) - 1))
        small = st.integers(-9, 9)
        left = draw(hnp.arrays(np.int64, (n, rank), elements=small))
        right = draw(hnp.arrays(np.int64, (rank, m), elements=small))
        return (left @ right).astype(float)
    a = draw(hnp.arrays(np.float64, (n, n), elements=_entries))
    if kind == "repeated_row":
        a[-1] = a[0]
    elif kind == "repeated_col":
        a[:, -1] = a[:, 0]
    else:
        a[draw(st.integers(0, n - 1))] = 0.0
    return a


@settings(deadline=None, max_examples=200)
@given(_exactly_singular())
def test_property_exactly_singular(a):
    smin, smax = extreme_singular_values(a)
    assert np.isfinite(smin) and smin >= 0.0
    assert smin <= 1e-13 * smax or smax == 0.0


# --- property tests against mpmath, every shape up to 7 x 7 -------------------


@st.composite
def _spectrum_stacks(draw):
    """Stacks U diag(s) V^T of one shape: spread, clustered and (nearly) zero singular values."""
    n, m = draw(_matrix_dims), draw(_matrix_dims)
    k = min(n, m)
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    stack = []
    for _ in range(draw(st.integers(1, 3))):
        values = []
        for _ in range(k):
            kind = draw(st.sampled_from(["spread", "spread", "cluster", "zero"]))
            if kind == "cluster" and values:
                values.append(values[-1] * (1 + draw(st.sampled_from([0.0, 1e-14, 1e-10, 1e-6]))))
            elif kind == "zero":
                values.append(0.0)
            else:
                values.append(10.0 ** -draw(st.floats(0, 8)))
        scale = 10.0 ** draw(st.sampled_from([0, 150, -150, 7]))
        stack.append(scale * _constructed(rng, sorted(values, reverse=True), n, m))
    return np.array(stack)


@settings(deadline=None, max_examples=300)
@given(_spectrum_stacks())
def test_property_against_mpmath(a):
    smin, smax = extreme_singular_values(a)
    for matrix, low, high in zip(a, smin, smax, strict=True):
        ref_low, ref_high = _exact_extremes(matrix)
        assert high == pytest.approx(ref_high, rel=SMAX_RTOL, abs=0)
        assert np.isfinite(low) and low >= 0.0
        if ref_low >= 1e-8 * ref_high:
            assert low == pytest.approx(ref_low, rel=SMIN_RTOL, abs=0)
        else:  # beyond condition number 1e8: the backward-stable error, a few eps * sigma_max
            assert abs(low - ref_low) <= 1e-13 * ref_high


@pytest.mark.parametrize("exponent", range(130, 200, 5))
def test_columns_far_below_the_largest_entry(exponent):
    # Columns of norm ~1e-150 next to entries of 1: a Householder reflector of such a column
    # divides by a subnormal v^T v. These once came out as NaN (found by Hypothesis).
    rng = np.random.default_rng(exponent)
    a = rng.standard_normal((40, 5, 5))
    a[..., 1:] *= 10.0**-exponent * rng.uniform(0.5, 2.0, (40, 5, 4))
    a[rng.random(a.shape) < 0.3] = 0.0
    smin, smax = extreme_singular_values(a)
    assert np.isfinite(smin).all() and np.isfinite(smax).all() and (smin >= 0).all()
    reference = np.linalg.svd(a, compute_uv=False)
    np.testing.assert_allclose(smax, reference[:, 0], rtol=SMAX_RTOL)
    assert np.all(np.abs(smin - reference[:, -1]) <= 1e-13 * reference[:, 0])
