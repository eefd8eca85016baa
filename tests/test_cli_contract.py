"""The command line's contract: a design as given, exit codes, checks before the search, result JSON."""

import json
from pathlib import Path

import numpy as np
import pytest

from isoscale.cli.main import main

HERE = Path(__file__).parent
EXAMPLES = HERE.parent / "examples"

SCARA = """
title = "SCARA without its wrist row"
units = { length = "m" }

[mechanism]
model = "serial-chain"
task = "position"
poses = "task"
seed = [0, 90, 0.1, 0]
joints = [
  { type = "R", a = "l1", d = 0.4 },
  { type = "R", a = "l2", alpha = 180 },
  { type = "P" },
  { type = "R" },
]

[design]
l1 = { min = 0.3, max = 0.5, num = 3 }
l2 = { min = 0.3, max = 0.5, num = 3 }

[workspace]
x = { min = 0.2, max = 0.3, num = 3 }
y = { min = 0.3, max = 0.4, num = 3 }
z = { min = 0.2, max = 0.3, num = 2 }

[task]
max = [10, 10, 10]

[actuators]
max = [5, 5, 100, 1]
"""


def write_study(tmp_path, text, name="study.toml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_a_task_space_scara_is_drawn_at_the_joints_reaching_the_pose(tmp_path, capsys):
    # (the bug: its task-space pose x, y, z was drawn as if it were the 4 joint values)
    study = write_study(tmp_path, SCARA)
    out, pictures = tmp_path / "r.json", tmp_path / "pictures"
    assert main(["optimize", str(study), "--quiet", "--json", str(out), "--plot", str(pictures)]) == 0
    assert sorted(p.name for p in pictures.iterdir()) == ["ellipses.png", "isotropy.png", "mechanism.png"]
    from isoscale import plots
    from isoscale.studies import load_study

    best = json.loads(out.read_text())["best"]
    chain = load_study(study).model
    pose = best["worst_poses"]["sigma_min"]
    with plots.offscreen():
        ax = plots.plot_chain(chain, best["params"], pose)
    tool = next(c for c in ax.collections if c.get_label() == "tool point")
    drawn = np.array(tool._offsets3d).ravel()  # the tool point's (x, y, z) as drawn
    np.testing.assert_allclose(drawn, [pose["x"], pose["y"], pose["z"]], atol=1e-9)


RRR = """
title = "planar RRR as given"
units = { length = "cm" }

[mechanism]
model = "planar-rrr"
fixed = { l1 = 6, l2 = 5, l3 = 2 }
{design}
[workspace]
x = { min = -2, max = 2, num = 3 }
y = { min = 5, max = 7, num = 3 }
theta = { min = -30, max = 30, num = 3 }

[task]
max = [1, 5, 10]
"""

URDF = """
title = "a URDF arm as shipped"
units = { length = "m" }

[mechanism]
model = "urdf"
file = "{urdf}"
base = "base"
tip = "tip"
task = "planar"
{origins}
{design}
[workspace]
j1 = { min = -30, max = 30, num = 3 }
j2 = { min = 40, max = 100, num = 4 }
j3 = { min = -20, max = 20, num = 3 }

[task]
max = [10, 10, 2]
"""


def _gii(path):
    return json.loads(path.read_text())["best"]["gii"]


def test_a_built_in_model_without_design_is_rated_as_given(tmp_path, capsys):
    study = write_study(tmp_path, RRR.replace("{design}", ""))
    out = tmp_path / "r.json"
    assert main(["optimize", str(study), "--quiet", "--json", str(out)]) == 0
    printed = capsys.readouterr().out
    assert (
        "  design       one design: the study has no free parameter (l1 = 6 cm, l2 = 5 cm, l3 = 2 cm)\n"
        in printed
    )
    assert "optimum" not in printed and "  rated        1 design x 27 poses" in printed
    document = json.loads(out.read_text())
    assert document["success"] is True and document["best"]["params"] == {"l1": 6.0, "l2": 5.0, "l3": 2.0}
    assert document["stats"]["method"] == "one design" and document["stats"]["evaluations"] == 27
    # The same design as one value of a [design] axis, evaluated the ordinary way: the same GII.
    axis = RRR.replace("l1 = 6, ", "").replace("{design}", "[design]\nl1 = [4, 6]\n")
    other, rated = write_study(tmp_path, axis, "axis.toml"), tmp_path / "e.json"
    assert main(["evaluate", str(other), "--set", "l1=6", "--json", str(rated)]) == 0
    gii = json.loads(rated.read_text())["design"]["gii"]
    assert 0 < gii < 1 and document["best"]["gii"] == pytest.approx(gii, rel=1e-12)
    # evaluate rates it too, without --set
    assert main(["evaluate", str(study)]) == 0
    assert "  design       one design: the study has no free parameter" in capsys.readouterr().out


def test_a_study_whose_design_values_are_all_fixed_is_one_design(capsys):
    assert main(["optimize", str(EXAMPLES / "rrr-chain.toml"), "--quiet"]) == 0
    printed = capsys.readouterr().out
    assert "one design: every [design] value is fixed (l1 = 9.6 cm, l2 = 6.6 cm, l3 = 0 cm)\n" in printed
    assert "  GII          0.1045" in printed


def test_a_urdf_is_rated_as_shipped(tmp_path, capsys):
    pytest.importorskip("yourdfpy")
    urdf = (HERE / "data" / "planar_rrr.urdf").as_posix()
    shipped = URDF.replace("{urdf}", urdf).replace("{origins}", "").replace("{design}", "")
    out = tmp_path / "r.json"
    assert main(["optimize", str(write_study(tmp_path, shipped)), "--quiet", "--json", str(out)]) == 0
    assert "one design: the study has no free parameter" in capsys.readouterr().out
    # The old workaround: a design axis over the file's own value (j2's origin, 0.5 m).
    axis = URDF.replace("{urdf}", urdf).replace("{origins}", 'origins = { j2 = ["l1", 0, 0] }')
    workaround = write_study(tmp_path, axis.replace("{design}", "[design]\nl1 = [0.4, 0.5]\n"), "w.toml")
    rated = tmp_path / "e.json"
    assert main(["evaluate", str(workaround), "--set", "l1=0.5", "--json", str(rated)]) == 0
    gii = json.loads(rated.read_text())["design"]["gii"]
    assert 0 < gii < 1 and _gii(out) == pytest.approx(gii, rel=1e-12)


def test_one_infeasible_design_exits_3_with_success_false(tmp_path, capsys):
    # links too short for the workspace: every pose unreachable
    text = RRR.replace("l1 = 6, l2 = 5, l3 = 2", "l1 = 1, l2 = 1, l3 = 1").replace("{design}", "")
    study = write_study(tmp_path, text)
    out = tmp_path / "r.json"
    assert main(["optimize", str(study), "--quiet", "--json", str(out)]) == 3
    assert "of 1 designs, 1 first fail at an unreachable pose" in capsys.readouterr().out
    document = json.loads(out.read_text())
    assert document["success"] is False and document["best"]["success"] is False
    assert document["stats"]["infeasible"] == {
        "constraint": 0,
        "unreachable": 1,
        "singular": 0,
        "feasible": 0,
    }
