"""Poses from a study list, a CSV file or a .npy file: values, units and the errors a user sees."""

from __future__ import annotations

import os

import numpy as np
import pytest

from isoscale.models.base import Coordinate
from isoscale.studies.pose_files import read_poses
from isoscale.studies.units import StudyUnits

POSES = (Coordinate("x", "length"), Coordinate("y", "length"), Coordinate("theta", "angle"))
EXPECTED = np.array([[0.1, 0.2, 30.0], [-0.05, 0.0, -90.0], [0.1, 0.2, 30.0]])


def write(folder, name, text):
    (folder / name).write_text(text)
    return name


def test_csv_in_any_column_order_with_comments(tmp_path):
    name = write(
        tmp_path,
        "cycle.csv",
        "# a pick-and-place cycle\ntheta, x ,y\n30,0.1,0.2\n\n-90,-0.05,0 # home\n30,0.1,0.2\n",
    )
    np.testing.assert_array_equal(read_poses(name, POSES, StudyUnits(), tmp_path), EXPECTED)


def test_header_units_convert_to_the_study_units(tmp_path):
    # The same poses in mm and rad, read in a metres study, and in a cm study.
    text = "x [mm],y [ mm ],theta [rad]\n100,200,0.5235987755982988\n-50,0,-1.5707963267948966\n100,200,0.5235987755982988\n"
    name = write(tmp_path, "cycle.csv", text)
    np.testing.assert_allclose(
        read_poses(name, POSES, StudyUnits(), tmp_path), EXPECTED, rtol=1e-15, atol=1e-14
    )
    in_cm = read_poses(name, POSES, StudyUnits({"length": "cm"}), tmp_path)
    np.testing.assert_allclose(in_cm[:, :2], EXPECTED[:, :2] * 100, rtol=1e-15, atol=1e-13)


def test_a_byte_order_mark_is_read(tmp_path):
    (tmp_path / "bom.csv").write_bytes(b"\xef\xbb\xbfx,y,theta\n0.1,0.2,30\n")
    np.testing.assert_array_equal(read_poses("bom.csv", POSES, StudyUnits(), tmp_path), EXPECTED[:1])


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("", "is empty: it needs a header naming x, y, theta"),
        ("# only a comment\n", "is empty"),
        ("x,y,theta\n", "no poses after the header (line 1)"),
        ("x,y\n1,2\n", "line 1: the header has no column theta"),
        ("x,yy,theta\n1,2,3\n", "line 1, column 2: 'yy' is not a pose coordinate"),
        ("x,x,theta\n1,2,3\n", "line 1, column 2: 'x' is named twice"),
        ("x [furlongs per fortnight],y,theta\n1,2,3\n", "line 1, column 1: unit 'furlongs per fortnight'"),
        ("x [s],y,theta\n1,2,3\n", "line 1, column 1: unit 's' of 'x'"),
        ("x,y,theta\n1,2,3\n4,five,6\n", "line 3, column 'y': 'five' is not a number"),
        ("x,y,theta\n1,2,3\n4,5\n", "line 3: 2 values, but the header names 3 columns"),
        ("x,y,theta\n1,2,3\n4,5,6,7\n", "line 3: 4 values, but the header names 3 columns"),
        ("x,y,theta\n1,nan,3\n", "line 2, column 'y': nan is not a finite number"),
        ("x,y,theta\n1,2,-inf\n", "line 2, column 'theta': -inf is not a finite number"),
        ("x,y,theta\n1,2,1e400\n", "line 2, column 'theta': 1e400 is not a finite number"),
    ],
)
def test_bad_csv_names_the_line_and_column(tmp_path, text, message):
    name = write(tmp_path, "bad.csv", text)
    with pytest.raises(ValueError, match=r"pose file .*bad\.csv") as error:
        read_poses(name, POSES, StudyUnits(), tmp_path)
    assert message in str(error.value)


def test_garbage_files_are_refused_quickly_and_briefly(tmp_path):
    rng = np.random.default_rng(0)
    (tmp_path / "binary.csv").write_bytes(rng.bytes(100 * 2**20))
    with pytest.raises(ValueError, match="not UTF-8 text") as error:
        read_poses("binary.csv", POSES, StudyUnits(), tmp_path)
    assert len(str(error.value)) < 300
    letters = rng.integers(97, 123, 100 * 2**20, dtype=np.uint8)
    letters[::1000] = ord("\n")  # (the first byte too: the header is line 2)
    (tmp_path / "text.csv").write_bytes(letters.tobytes())
    with pytest.raises(ValueError, match=r"line 2, column 1: .* is not a pose coordinate") as error:
        read_poses("text.csv", POSES, StudyUnits(), tmp_path)
    assert len(str(error.value)) < 500


def test_missing_files_and_other_suffixes(tmp_path):
    with pytest.raises(ValueError, match="pose file"):
        read_poses("nowhere.csv", POSES, StudyUnits(), tmp_path)
    with pytest.raises(ValueError, match=r"workspace.poses: 'cycle.txt' must name a .csv or .npy file"):
        read_poses("cycle.txt", POSES, StudyUnits(), tmp_path)
    with pytest.raises(ValueError, match=r"workspace\.poses must be a list of poses"):
        read_poses(3, POSES, StudyUnits(), tmp_path)


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="FIFOs need POSIX")
def test_a_fifo_is_not_read(tmp_path):
    os.mkfifo(tmp_path / "pipe.csv")
    with pytest.raises(ValueError, match="a FIFO"):
        read_poses("pipe.csv", POSES, StudyUnits(), tmp_path)


def test_inline_rows_with_quantities():
    rows = [[0.1, "20 cm", 30], ["-50 mm", 0, "-1.5707963267948966 rad"], [0.1, 0.2, 30]]
    np.testing.assert_allclose(read_poses(rows, POSES, StudyUnits()), EXPECTED, rtol=1e-15, atol=1e-14)


@pytest.mark.parametrize(
    ("rows", "message"),
    [
        ([], "workspace.poses is empty"),
        ([[1, 2]], r"workspace.poses\[0\] must be a pose \[x, y, theta\], got \[1, 2\]"),
        ([[1, 2, 3], "x"], r"workspace.poses\[1\] must be a pose"),
        ([[1, 2, 3], [1, "2 s", 3]], r"workspace.poses\[1\]\[1\] \(y\): "),
        ([[1, 2, True]], r"workspace.poses\[0\]\[2\] \(theta\): must be a number"),
    ],
)
def test_bad_inline_rows(rows, message):
    with pytest.raises(ValueError, match=message):
        read_poses(rows, POSES, StudyUnits())


def test_npy_files(tmp_path):
    np.save(tmp_path / "cloud.npy", EXPECTED)
    np.testing.assert_array_equal(read_poses("cloud.npy", POSES, StudyUnits(), tmp_path), EXPECTED)
    np.save(tmp_path / "ints.npy", np.array([[1, 2, 3]]))
    np.testing.assert_array_equal(read_poses("ints.npy", POSES, StudyUnits(), tmp_path), [[1.0, 2.0, 3.0]])


@pytest.mark.parametrize(
    ("array", "message"),
    [
        (np.zeros((4, 2)), r"shape \(k, 3\) .* got shape \(4, 2\)"),
        (np.zeros(3), r"got shape \(3,\)"),
        (np.zeros((0, 3)), r"got shape \(0, 3\)"),
        (np.array([[1.0, np.nan, 2.0]]), r"row 0 column 1 \(y\) is nan"),
        (np.array([["a", "b", "c"]]), "must hold numbers"),
        (np.array([[1, None, 2]], dtype=object), "not a NumPy .npy array"),
    ],
)
def test_bad_npy_files(tmp_path, array, message):
    np.save(tmp_path / "bad.npy", array, allow_pickle=True)
    with pytest.raises(ValueError, match=message):
        read_poses("bad.npy", POSES, StudyUnits(), tmp_path)


def test_a_file_that_is_not_npy(tmp_path):
    (tmp_path / "fake.npy").write_text("x,y,theta\n1,2,3\n")
    with pytest.raises(ValueError, match=r"fake\.npy: not a NumPy \.npy array"):
        read_poses("fake.npy", POSES, StudyUnits(), tmp_path)
