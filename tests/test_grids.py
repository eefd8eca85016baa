"""Named grid axes and their products."""

import numpy as np
import pytest

from isoscale import Axis, Grid


def test_step_axis_includes_max_on_grid():
    axis = Axis.from_step("l1", 0.25, 10, 0.25)
    assert len(axis) == 40 and axis.values[-1] == 10.0 and axis.values[0] == 0.25
    np.testing.assert_allclose(np.diff(axis.values), 0.25)
    # theta0 from 0 to 179 in 1-deg steps: 180 values; 0.1-steps accumulate no error
    assert len(Axis.from_step("theta0", 0, 179, 1)) == 180
    tenth = Axis.from_step("r", 0.1, 2.0, 0.1)
    # the decimals the user wrote, not 0.1 + 2 * 0.1 = 0.30000000000000004
    assert len(tenth) == 20 and tenth.values[-1] == 2.0 and tenth.values[2] == 0.3 != 0.1 + 2 * 0.1


def test_step_axis_stops_below_max_off_grid():
    axis = Axis.from_step("x", 0, 1, 0.3)
    np.testing.assert_allclose(axis.values, [0, 0.3, 0.6, 0.9])


def test_num_axes():
    np.testing.assert_array_equal(Axis.from_num("x", -5, 5, 11).values, np.linspace(-5, 5, 11))
    np.testing.assert_array_equal(Axis.from_num("r", 0.1, 10, 5, "log").values, np.geomspace(0.1, 10, 5))
    assert len(Axis.from_num("x", 2, 2, 1)) == 1
    assert Axis.single("l4", 20).values.tolist() == [20.0]


def test_grid_indexing_without_materialising():
    grid = Grid(
        [Axis.from_step("a", 0, 999, 1), Axis.from_step("b", 0, 999, 1), Axis.from_step("c", 0, 999, 1)]
    )
    assert grid.size == 10**9 and grid.shape == (1000, 1000, 1000)
    np.testing.assert_array_equal(
        grid.points([0, 10**9 - 1, 123456789]), [[0, 0, 0], [999, 999, 999], [123, 456, 789]]
    )
    assert grid.point(1001) == {"a": 0.0, "b": 1.0, "c": 1.0}


def test_points_order_is_c_order():
    grid = Grid.from_mapping({"x": [0, 1], "y": [10, 20, 30]})
    np.testing.assert_array_equal(grid.points(), grid.points(np.arange(6)))
    np.testing.assert_array_equal(grid.points()[:, 1], [10, 20, 30, 10, 20, 30])


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: Axis.from_step("l1", 10, 0.25, 0.25), "'l1': reversed, min = 10.0 > max = 0.25"),
        (lambda: Axis.from_step("l1", 0, 1, 0), "'l1': step must be positive"),
        (lambda: Axis.from_step("l1", 0, 1, -0.1), "step must be positive"),
        (lambda: Axis.from_step("l1", 0, np.inf, 1), "finite"),
        (lambda: Axis.from_num("x", 0, 1, 0), "'x': num must be a positive integer, got 0"),
        (lambda: Axis.from_num("x", 0, 1, 2.5), "num must be a positive integer"),
        (lambda: Axis.from_num("x", 1, 0, 3), "reversed"),
        (lambda: Axis.from_num("x", 1, 1, 3), "min < max"),
        (lambda: Axis.from_num("x", 0, 1, 3, "log"), "log spacing needs min > 0"),
        (lambda: Axis.from_num("x", 0, 1, 3, "cubic"), "spacing"),
        (lambda: Axis.from_values("f2", []), "'f2': values must not be empty"),
        (lambda: Axis.from_values("f2", [1, 3, 2]), "strictly increasing"),
        (lambda: Axis.from_values("f2", [1, np.nan]), "finite"),
        (lambda: Grid([Axis.single("a", 1), Axis.single("a", 2)]), "distinct"),
        (lambda: Grid([Axis.single("a", 1)]).points([5]), r"\[0, 1\)"),
    ],
)
def test_bad_axes(call, message):
    with pytest.raises(ValueError, match=message):
        call()


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: Axis.from_num("x", 0, 1, "5"), "num must be a positive integer"),
        (lambda: Axis.from_num("x", 0, 1, None), "num must be a positive integer"),
        (lambda: Grid([Axis.single("a", 1), "b"]), "Axis objects"),
    ],
)
def test_more_bad_axes(call, message):
    with pytest.raises(ValueError, match=message):
        call()
