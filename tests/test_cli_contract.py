"""The command line's contract: a design as given, exit codes, checks before the search, result JSON."""

import json
from pathlib import Path

import numpy as np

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
