"""The bad-input battery of issue 12: each case through the real CLI (``fishmj.cli.main``) exits
2 with one stderr line naming the argument (or the file) and no foreign hint; the few API-level
cases raise InputError with a one-line message; documented accepts are tested as such."""

from __future__ import annotations

import argparse
import json
import pickle

import numpy as np
import pytest
import torch

from fishmj import mjcf, suite
from fishmj.cli import main
from fishmj.controllers.pddpg.policy import save_policy
from fishmj.errors import InputError
from fishmj.training.config import TrainConfig

NO_FOLDER = "/proc/fishmj-no-such/dir"  # a folder that cannot be created, even as root
SPLIT = [2.0, 2.0, 0.0]


def _policy(path, w0_shape=(2, 8)):
    gen = torch.Generator().manual_seed(0)
    layers = [
        torch.randn(*w0_shape, generator=gen),
        torch.zeros(w0_shape[1]),
        torch.randn(w0_shape[1], 2, generator=gen),
        torch.zeros(2),
    ]
    save_policy(
        path,
        layers,
        {
            "role": "leader",
            "n_p": 3,
            "thrust_half_range": 3.0,
            "moment_limit": 6.0,
            "d_max": float("nan"),
            "yaw_rate_threshold_deg_s": 20.0,
        },
    )


def _corrupt(path):
    path.write_bytes(b"\x00not a zip file\xff" * 10)


def _truncated(path):
    _policy(path)
    path.write_bytes(path.read_bytes()[:2000])


def _pickled(path):
    path.write_bytes(pickle.dumps({"W0": np.zeros((2, 8))}))


def _misshaped(path):
    _policy(path, w0_shape=(3, 8))


def _layout(tmp_path):
    layout = {
        "waypoints": [[6.0, 2.0]],
        "switch_distance": 0.3,
        "leader_start": [0.2, 0.2, 0.0],
        "followers": [{"d_f": 0.5, "phi_f_deg": 135.0}],
    }
    path = tmp_path / "corner.json"
    path.write_text(json.dumps(layout))
    return str(path)


def _resume_dir(tmp_path, config=None, checkpoint=None):
    cfg = TrainConfig(episodes=1, task_kwargs={"time_limit": 0.5}, plant="analytic").to_dict()
    text = json.dumps(cfg if config is None else config)
    (tmp_path / "config.json").write_text(text)
    if checkpoint is not None:
        checkpoint(tmp_path / "checkpoint.pt")
    return str(tmp_path)


def _calibration(tmp_path, monkeypatch, **bad):
    data = json.loads(mjcf.CALIBRATION_JSON.read_text()) | bad
    path = tmp_path / "calibration.json"
    path.write_text(json.dumps(data))  # NaN is written as the JSON extension NaN
    monkeypatch.setattr(mjcf, "CALIBRATION_JSON", path)


def _actions(tmp_path, data=b"tau_u,tau_r\n1,0\n1,0\n"):
    path = tmp_path / "a.csv"
    path.write_bytes(data)
    return str(path)


SIM = ["simulate", "--actions", "{csv}"]
EVAL = [
    "eval",
    "--tasks",
    "fish/cruise",
    "--controllers",
    "pddpg+np=3",
    "--policies",
    "{tmp}",
    "--out",
    "{tmp}/out",
    "--jobs",
    "1",
]
ROBUST = [
    "robustness",
    "--quick",
    "--tasks",
    "fish/cruise",
    "--axes",
    "plant",
    "--controllers",
    "pddpg+np=3",
    "--policies",
    "{tmp}",
    "--out",
    "{tmp}/out",
    "--jobs",
    "1",
]
RESUME = ["train", "--out", "{tmp}", "--resume", "--no-progress"]

# (case id, argv, setup(tmp_path, monkeypatch) or None, needle in the stderr line)
CASES = [
    (
        "run-seed-negative",
        ["run", "fish/circle", "--plant", "analytic", "--seed", "-1"],
        None,
        "--seed",
    ),
    (
        "run-seed-2**40",
        ["run", "fish/circle", "--plant", "analytic", "--seed", str(2**40)],
        None,
        "--seed",
    ),
    (
        "run-seed-past-max-with-episodes",
        ["run", "fish/circle", "--plant", "analytic", "--seed", str(2**32 - 1), "--episodes", "2"],
        None,
        "--seed",
    ),
    ("run-seed-not-int", ["run", "fish/circle", "--seed", "abc"], None, "--seed"),
    ("sysid-seed-negative", ["sysid", "analytic", "--seed", "-1"], None, "--seed"),
    ("sysid-seed-2**40", ["sysid", "analytic", "--seed", str(2**40)], None, "--seed"),
    (
        "reproduce-seed-negative",
        ["reproduce", "--quick", "--out", "{tmp}", "--seed", "-1"],
        None,
        "--seed",
    ),
    (
        "calibrate-seed-negative",
        ["calibrate", "--out", "{tmp}/c.json", "--seed", "-1"],
        None,
        "--seed",
    ),
    ("calibrate-out-uncreatable", ["calibrate", "--out", f"{NO_FOLDER}/c.json"], None, "--out"),
    (
        "run-video-uncreatable",
        ["run", "fish/circle", "--plant", "analytic", "--video", f"{NO_FOLDER}/v.mp4"],
        None,
        "--video",
    ),
    ("simulate-out-uncreatable", [*SIM, "--out", f"{NO_FOLDER}/s.csv"], None, "--out"),
    ("train-out-uncreatable", ["train", "--out", NO_FOLDER, "--episodes", "1"], None, "--out"),
    (
        "simulate-csv-not-utf8",
        SIM,
        lambda t, m: _actions(t, b"tau_u,tau_r\n1,\xff\xfe0\n"),
        "--actions",
    ),
    (
        "simulate-init-v100-analytic",
        [*SIM, "--plant", "analytic", "--init", "0,0,0,0,100,0"],
        None,
        "--init",
    ),
    (
        "simulate-init-u100-analytic",
        [*SIM, "--plant", "analytic", "--init", "0,0,0,100,0,0"],
        None,
        "--init",
    ),
    (
        "simulate-init-u1e6-mujoco",
        [*SIM, "--plant", "mujoco", "--init", "0,0,0,1e6,0,0"],
        None,
        "--init",
    ),
    ("simulate-init-r-nan", [*SIM, "--init", "0,0,0,0,0,nan"], None, "--init"),
    ("resume-config-is-a-list", RESUME, lambda t, m: _resume_dir(t, config=[1, 2]), "--resume"),
    (
        "resume-config-wrong-type",
        RESUME,
        lambda t, m: _resume_dir(t, config={"episodes": "x"}),
        "episodes",
    ),
    (
        "resume-config-seeds-not-a-list",
        RESUME,
        lambda t, m: _resume_dir(t, config={"seeds": 3}),
        "seeds",
    ),
    ("resume-config-out-of-range", RESUME, lambda t, m: _resume_dir(t, config={"lr": -1}), "lr"),
    ("resume-config-missing", RESUME, None, "--resume"),
    (
        "resume-checkpoint-0-bytes",
        RESUME,
        lambda t, m: _resume_dir(t, checkpoint=lambda p: p.write_bytes(b"")),
        "empty",
    ),
    (
        "resume-checkpoint-pickled-objects",
        RESUME,
        lambda t, m: _resume_dir(
            t, checkpoint=lambda p: torch.save({"x": argparse.Namespace()}, p)
        ),
        "--resume",
    ),
    (
        "resume-checkpoint-garbage",
        RESUME,
        lambda t, m: _resume_dir(t, checkpoint=lambda p: p.write_bytes(b"garbage" * 50)),
        "--resume",
    ),
    (
        "calibration-negative-izz",
        [*SIM, "--plant", "mujoco"],
        lambda t, m: _calibration(t, m, izz=-1.0),
        "izz",
    ),
    (
        "calibration-short-fluid-size",
        [*SIM, "--plant", "mujoco"],
        lambda t, m: _calibration(t, m, fluid_size=[0.3, 0.05]),
        "fluid_size",
    ),
    (
        "calibration-nan-mass",
        [*SIM, "--plant", "mujoco"],
        lambda t, m: _calibration(t, m, mass=float("nan")),
        "mass",
    ),
    ("eval-policy-corrupt", EVAL, lambda t, m: _corrupt(t / "leader_np3.npz"), "--controllers"),
    ("eval-policy-truncated", EVAL, lambda t, m: _truncated(t / "leader_np3.npz"), "--controllers"),
    ("eval-policy-pickled", EVAL, lambda t, m: _pickled(t / "leader_np3.npz"), "pickled"),
    ("eval-policy-wrong-shape", EVAL, lambda t, m: _misshaped(t / "leader_np3.npz"), "layer 0"),
    (
        "eval-policy-np7-missing",
        [*EVAL[:4], "pddpg+np=7", *EVAL[5:]],
        lambda t, m: _policy(t / "leader_np3.npz"),
        "pddpg+np=7",
    ),
    ("eval-policies-folder-missing", [*EVAL[:6], "{tmp}/none", *EVAL[7:]], None, "--policies"),
    (
        "robustness-policy-corrupt",
        ROBUST,
        lambda t, m: _corrupt(t / "leader_np3.npz"),
        "leader_np3.npz",
    ),
    (
        "robustness-policy-wrong-shape",
        ROBUST,
        lambda t, m: _misshaped(t / "leader_np3.npz"),
        "layer 0",
    ),
    (
        "robustness-policy-np7-missing",
        [*ROBUST[:7], "pddpg+np=7", *ROBUST[8:]],
        lambda t, m: _policy(t / "leader_np3.npz"),
        "leader_np7.npz",
    ),
    (
        "robustness-policies-none-for-pddpg",
        [*ROBUST[:7], "los,pddpg", *ROBUST[8:]],
        None,
        "no PDDPG policy",
    ),
    (
        "run-time-limit-negative",
        ["run", "fish/circle", "--task-arg", "time_limit=-1"],
        None,
        "time_limit",
    ),
    (
        "run-time-limit-nan",
        ["run", "fish/circle", "--task-arg", "time_limit=nan"],
        None,
        "time_limit",
    ),
    (
        "run-layout-follower-outside-pool",
        ["run", "school/square", "--task-arg", "layout={layout}"],
        None,
        "followers[0]",
    ),
    (
        "run-task-arg-unknown",
        ["run", "school/square", "--task-arg", "eq1=printed"],
        None,
        "eq1_form",
    ),
    (
        "run-plant-arg-unknown",
        ["run", "fish/circle", "--plant-arg", "curent=0.2,0"],
        None,
        "current",
    ),
    ("run-plant-arg-bad-value", ["run", "fish/circle", "--plant-arg", "wake=maybe"], None, "wake"),
]


@pytest.mark.parametrize("argv, setup, needle", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_input_is_one_line_exit_2(tmp_path, monkeypatch, capsys, argv, setup, needle):
    csv = _actions(tmp_path)
    if setup is not None:
        setup(tmp_path, monkeypatch)
    argv = [a.format(tmp=tmp_path, csv=csv, layout=_layout(tmp_path)) for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert needle in err[0] and "Traceback" not in err[0]
    assert "weights_only" not in err[0]


def test_wrongly_shaped_action_names_the_action_and_shape():
    env = suite.load("school", "square", task_kwargs={"plant": "analytic"})
    env.reset()
    with pytest.raises(InputError, match=r"action of shape \(2, 2\): expected shape \(3, 2\)"):
        env.step(np.zeros((2, 2)))
    with pytest.raises(InputError, match="action 'x'"):
        env.step("x")


@pytest.mark.parametrize("value", [-1.0, float("nan"), "abc"])
def test_time_limit_out_of_range(value):
    with pytest.raises(InputError, match="time_limit"):
        suite.load("fish", "circle", task_kwargs={"time_limit": value})


def test_negative_vector_after_an_option_is_accepted(tmp_path, capsys):
    """Documented accept: ``--init -50,...`` is a value (argparse would take it for an option);
    the open-loop simulation has no pool, so x = -50 m is a valid start."""
    assert main(["simulate", "--actions", _actions(tmp_path), "--init", "-50,0,0,0,0,0"]) == 0
    assert capsys.readouterr().out.splitlines()[1].startswith("0.0,-50.0,")


@pytest.mark.parametrize(
    "plant, action",
    [
        (p, a)
        for p in ("analytic", "mujoco")
        for a in ([1e12, 0.0], [0.0, -1e7], [8.5, 0.0], [-0.1, 0.0], [np.nan, 0.0], [0.0, np.inf])
    ],
)
def test_plant_step_outside_the_motors_range_is_an_error(tmp_path, monkeypatch, plant, action):
    """Actions outside the motors' ctrlrange (0-8 N, +-6 N m; MuJoCo would clamp them, and
    zero one past 1e10 with only a warning) are refused in one line naming the actions and
    the range, and leave the state as it was."""
    from fishmj.plants import make_plant

    monkeypatch.chdir(tmp_path)  # MuJoCo writes MUJOCO_LOG.TXT where it warns
    plant = make_plant(plant)
    plant.reset(np.array([0.0, 0.0, 0.0, 0.2, 0.0, 0.0]))
    before = plant.state

    with pytest.raises(InputError, match="actions") as exc:
        plant.step(np.array(action))
    assert "\n" not in str(exc.value) and ("[0, 8] N" in str(exc.value) or "NaN" in str(exc.value))
    assert np.array_equal(plant.state, before) and plant.steps == 0
    plant.step(np.array([8.0, -6.0]))  # the bounds themselves are accepted
    assert plant.steps == 1


@pytest.mark.parametrize(
    "plant, init", [("analytic", "0,0,0,0,100,0"), ("mujoco", "0,0,0,1e6,0,0")]
)
def test_simulate_catches_a_diverging_plant(tmp_path, monkeypatch, capsys, plant, init):
    """Behind the velocity bound: a run that diverges anyway (the analytic model's overflow,
    MuJoCo's silent reset to rest) is an error naming --init, not a CSV of nonsense."""
    monkeypatch.setattr("fishmj.validation.SPEED_MAX", 1e9)
    monkeypatch.chdir(tmp_path)  # MuJoCo writes MUJOCO_LOG.TXT where it warns
    argv = [
        "simulate",
        "--plant",
        plant,
        "--actions",
        _actions(tmp_path, b"tau_u,tau_r\n" + b"1,0\n" * 10),
        "--init",
        init,
    ]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--init" in err[0] and "diverged" in err[0]
