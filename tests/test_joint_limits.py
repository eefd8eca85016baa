"""Joint limits: ``qlim`` of DH chains, URDF limits held within a tolerance, and the summaries
that name the joint, its limit and the poses it makes unreachable (issue 22, item 3)."""

import tomllib
from pathlib import Path

import numpy as np
import pytest

from isoscale.cli.main import main
from isoscale.models import SerialChain
from isoscale.optimizers import cull, exhaustive_search
from isoscale.studies import StudyError, limit_notes, parse_study
from isoscale.studies.runner import evaluate_study

DATA = Path(__file__).resolve().parent / "data"

# The planar RRR of examples/rrr-chain.toml with free l1, l2, poses in task space, and an elbow
# range that the IK solutions of some designs leave.
DH_STUDY = """\
title = "planar RRR with a limited elbow"
units = { length = "cm" }

[mechanism]
model = "serial-chain"
task = "planar"
poses = "task"
seed = [60, -90, 0]
joints = [
  { type = "R", a = "l1" },
  { type = "R", a = "l2", qlim = ["-150 deg", -60] },
  { type = "R", a = 1 },
]

[design]
l1 = { min = 6, max = 12, num = 7 }
l2 = { min = 4, max = 10, num = 7 }

[workspace]
x = { min = -3, max = 3, num = 3 }
y = { min = 8, max = 12, num = 3 }
theta = { min = -30, max = 30, num = 3 }

[task]
max = [1, 3, 5]

[actuators]
max = [4, 2, 1]
"""
QLIM = 'qlim = ["-150 deg", -60]'


def _study(text=DH_STUDY):
    return parse_study(tomllib.loads(text))


def test_a_qlim_changes_the_optimum_as_exhaustive_search_over_the_limited_ik_says():
    limited, free = _study(), _study(DH_STUDY.replace(", " + QLIM, ""))
    result, reference = cull(limited.problem()), exhaustive_search(limited.problem())
    unlimited = exhaustive_search(free.problem())
    assert result.success and reference.success and unlimited.success
    assert result.index == reference.index and result.fun == reference.fun
    assert result.x != unlimited.x  # the unlimited optimum needs the elbow beyond -60 deg
    # By hand: each design's GII without limits, 0 where the IK needs q2 outside [-150, -60].
    model, grid = free.model, free.workspace_grid()
    best, best_gii = None, -1.0
    for l1 in free.design["l1"].values:
        for l2 in free.design["l2"].values:
            joints, reachable = model.inverse_kinematics(
                model.single_design({"l1": l1, "l2": l2}), grid.points()
            )
            gii = evaluate_study(free, {"l1": l1, "l2": l2}).gii
            if not (reachable.all() and ((joints[:, 1] >= -150) & (joints[:, 1] <= -60)).all()):
                gii = 0.0
            if gii > best_gii:
                best, best_gii = {"l1": l1, "l2": l2}, gii
    assert result.x == best and result.fun == pytest.approx(best_gii, rel=1e-10)
    # The NumPy path at the optimum agrees with the compiled one.
    assert evaluate_study(limited, result.x).gii == pytest.approx(result.fun, rel=1e-10)


def test_evaluate_names_the_joint_its_limit_and_the_poses(tmp_path, capsys):
    path = tmp_path / "limited.toml"
    path.write_text(DH_STUDY)
    assert main(["evaluate", str(path), "--set", "l1=9", "--set", "l2=5"]) == 0
    out = capsys.readouterr().out
    assert "GII          0.0000" in out
    assert (
        "  limits       joint q2 is beyond its limits, -150 to -60 deg (mechanism.joints[1].qlim), at 4 of 27 "
        "poses (unreachable; it would need -55.4819 to -43.5809 deg)"
    ) in out


def _limited_chain(qlim):
    return SerialChain(joints=[{"type": "R", "a": 1.0}, {"type": "R", "a": 0.5, "qlim": qlim}], task="planar")


def test_limits_hold_within_1e_9_of_the_range_in_numpy_and_the_kernel():
    chain = _limited_chain([0.0, 90.0])  # slack: 1e-9 of 90 deg
    poses = np.array([[0.0, 90.0], [0.0, 90.0 + 5e-8], [0.0, 90.0 + 2e-7], [0.0, -2e-7], [0.0, 45.0]])
    _, valid = chain.design_matrix(np.zeros(0), poses)
    assert valid.tolist() == [True, True, False, False, True]
    kernel, options = chain.compiled()
    out = np.empty((3, 2))
    assert [bool(kernel(np.zeros(0), pose, options, out)) for pose in poses] == valid.tolist()


def test_a_chain_without_qlim_keeps_its_encoding():
    chain = SerialChain(joints=[{"type": "R", "a": 1.0}, {"type": "R", "a": 0.5}], task="planar")
    # (the head: 22 entries, the task's rows and pose slots among them; 11 per joint; the seed)
    assert not chain.has_limits and chain.encoded_options().size == 22 + 11 * 2 + 2
    assert _limited_chain([0, 90]).encoded_options().size == 22 + 11 * 2 + 2 + 4


@pytest.mark.parametrize(
    "qlim, message",
    [
        ("[1, 0]", r"mechanism: joints\[1\]\.qlim: min 1 is greater than max 0, got \[1, 0\]"),
        ("[1]", r"joints\[1\]\.qlim must be \[min, max\], two finite numbers, got \[1\]"),
        ("[nan, 3]", r"joints\[1\]\.qlim must be \[min, max\], two finite numbers, got \[nan, 3\]"),
        ('"0 to 3"', r"joints\[1\]\.qlim must be \[min, max\], two finite numbers, got '0 to 3'"),
        ('["1 m", 3]', r"joints\[1\]\.qlim: '1 m' is not a angle"),
        ("[true, 3]", r"joints\[1\]\.qlim must be \[min, max\], two finite numbers, got \[True, 3\]"),
    ],
)
def test_bad_qlim_names_the_key_and_the_value(qlim, message):
    with pytest.raises(StudyError, match=message):
        _study(DH_STUDY.replace(QLIM, f"qlim = {qlim}"))


def test_a_bad_qlim_exits_2(tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text(DH_STUDY.replace(QLIM, "qlim = [1, 0]"))
    assert main(["validate", str(path)]) == 2
    assert "joints[1].qlim: min 1 is greater than max 0, got [1, 0]" in capsys.readouterr().err


# A planar 3R URDF arm whose elbow's upper limit is pi/2 cut to 11 decimals, as TIAGo's arm_3.
URDF_STUDY = f"""\
title = "limited arm"
units = {{ length = "m" }}

[mechanism]
model = "urdf"
file = "{DATA / "limited_arm.urdf"}"
base = "base"
tip = "tip"
task = "planar"
origins = {{ elbow = ["upper", 0, 0] }}

[design]
upper = {{ min = 0.3, max = 0.6, num = 4 }}

[workspace]
shoulder = 0
elbow = {{ min = 30, max = 90, num = 3 }}
wrist = -45

[task]
max = [1, 1, 1]

[actuators]
max = [1, 1, 1]
"""
BEYOND = URDF_STUDY.replace("max = 90, num = 3", "max = 100, num = 3")
URDF_NOTE = (
    "workspace elbow = 100 deg is beyond the limits of joint elbow, 0 to 90 deg "
    "(its <limit> in limited_arm.urdf): 1 of 3 poses unreachable"
)


@pytest.fixture
def urdf_studies(tmp_path):
    pytest.importorskip("yourdfpy")
    paths = tmp_path / "within.toml", tmp_path / "beyond.toml"
    for path, text in zip(paths, (URDF_STUDY, BEYOND), strict=True):
        path.write_text(text)
    return paths


def test_a_urdf_limit_of_pi_over_2_to_11_decimals_admits_90_deg(urdf_studies, capsys):
    within, _ = urdf_studies
    assert main(["optimize", str(within), "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "GII          0.0503" in out and "limits" not in out
    assert main(["validate", str(within)]) == 0
    assert "warning" not in capsys.readouterr().out


def test_a_pose_beyond_a_urdf_limit_is_named(urdf_studies, capsys):
    _, beyond = urdf_studies
    assert main(["validate", str(beyond)]) == 0
    assert f"  warning      {URDF_NOTE}\n" in capsys.readouterr().out
    assert main(["evaluate", str(beyond), "--set", "upper=0.4"]) == 0
    out = capsys.readouterr().out
    assert "GII          0.0000" in out and f"  limits       {URDF_NOTE}\n" in out
    assert main(["optimize", str(beyond), "--quiet"]) == 3
    out = capsys.readouterr().out
    assert "no feasible design" in out and f"  limits       {URDF_NOTE}\n" in out
    assert limit_notes(parse_study(tomllib.loads(BEYOND), folder=beyond.parent)) == [URDF_NOTE]


def test_a_limited_chain_passes_check_model_in_joint_and_task_space():
    from isoscale.testing import check_model

    joint_space = _limited_chain([-30, 120])
    check_model(joint_space, np.zeros((1, 0)), np.array([[10.0, q] for q in (-60, -30, 0, 90, 120, 150)]))
    study = _study()
    grid = study.workspace_grid()
    designs = [{"l1": l1, "l2": l2} for l1 in (6.0, 9.0, 12.0) for l2 in (4.0, 5.0, 10.0)]
    check_model(study.model, designs, grid.points())
    valid = study.model.design_matrix(study.model.design_vector({"l1": 9.0, "l2": 5.0}), grid.points())[1]
    assert 0 < (~valid).sum() < valid.size  # some poses within, some beyond the elbow's limits
