"""``fishmj train``'s options are TrainConfig's fields, each with its help and default; the
shipped policies' documented commands give the configs (and logs) they were trained with."""

import dataclasses
import json
import shlex
from pathlib import Path

import numpy as np
import pytest
import torch

from fishmj.cli import build_parser, main
from fishmj.cli.train import config_from_args
from fishmj.errors import InputError
from fishmj.resources import data_path
from fishmj.training.config import TrainConfig
from fishmj.training.env import SuiteBatch

POLICIES = data_path("policies")
# policies/README.md's command of the default follower (its log reproduces: its first rows)
FOLLOWER = (
    "--role follower --task school/mission --observation target_velocity "
    "--task-arg keep_distance=0.45 --task-arg d_max=2 --task-arg leader_thrust_scale=0.7,0.92 "
    "--predict-target velocity --plant mujoco --np 5 --seed 0 --episodes 450 --lr 1e-3 "
    "--noise 0.2 --bf16 --checkpoint-every 10"
)


def _args(*argv):
    return build_parser("train").parse_args(["train", *argv])


def test_every_field_is_an_option_with_its_help_and_default(capsys):
    with pytest.raises(SystemExit):
        _args("--help")
    text = " ".join(capsys.readouterr().out.split())
    for f in dataclasses.fields(TrainConfig):
        assert " ".join(f.metadata["help"].split()) in text, f.name
    assert "(default: 400,300)" in text and "(default: fish/cruise)" in text


def test_defaults_give_the_default_config():
    assert config_from_args(_args()) == TrainConfig()


def test_options_and_task_arguments():
    cfg = config_from_args(
        _args(
            *("--role", "follower", "--np", "3,5", "--seed", "1,2", "--lr", "1e-3"),
            *("--noise", "0.2", "--task-arg", "time_limit=3", "--no-predictive-buffer"),
            *("--task-arg", "terminate_on_success=off", "--checkpoint-every", "10"),
            *("--learning-starts", "5", "--batch-size", "8", "--bf16", "--hidden", "16,8"),
        )
    )
    assert (cfg.role, cfg.nps, cfg.seeds, cfg.lr, cfg.exploration_noise) == (
        "follower",
        [3, 5],
        [1, 2],
        1e-3,
        0.2,
    )
    task = cfg.episode_task
    assert (task.steps, task.terminate_on_success, cfg.predictive_buffer) == (30, False, False)
    assert (cfg.checkpoint_every, cfg.learning_starts, cfg.batch_size) == (10, 5, 8)
    assert cfg.bf16 and cfg.hidden == (16, 8)
    assert cfg.d_max == 6.0  # the follower's default
    assert config_from_args(_args("--role", "follower", "--task-arg", "d_max=3")).d_max == 3.0


def test_follow_episodes_default_to_station_keeping_at_6_m():
    cfg = config_from_args(_args("--task", "school/mission"))
    assert cfg.d_max == 6.0 and not cfg.episode_task.terminate_on_success
    assert cfg.episode_task.steps == 300 and cfg.episode_task.leader_controller == "pddpg"
    assert cfg.episode_task.suite_kwargs()["leader_controller"] == "pddpg+adapt=off"


def test_follow_episodes_behind_a_leader_spec_swim_behind_it(tmp_path):
    """A leader named by a spec (a policy file) leads the training missions as given."""
    spec = "pddpg:" + str(POLICIES / "leader_np5.npz") + "+adapt=off+predict=off"
    cfg = config_from_args(
        _args("--task", "school/mission", "--task-arg", f"leader_controller={spec}")
    )
    leader = SuiteBatch(cfg, [torch.Generator().manual_seed(0)]).envs[0].task.leader_controller
    assert cfg.episode_task.suite_kwargs()["leader_controller"] == spec
    assert leader.policy_path == POLICIES / "leader_np5.npz" and not leader.predict_at_test


@pytest.mark.parametrize("argv", [["--hidden", "16"], ["--seed", "x"], ["--np", "1,y"]])
def test_malformed_values_are_argparse_errors(argv):
    with pytest.raises(SystemExit) as exc:
        _args(*argv)
    assert exc.value.code == 2


@pytest.mark.parametrize(
    "argv, named",
    [
        (["--task", "nope"], "--task"),
        (["--task-arg", "min_distance=2", "--task", "school/mission"], "min_distance"),
        (["--task", "school/follow"], "school/mission"),
        (["--task-arg", "spawn_low=2"], "spawn_low"),
        (["--task-arg", "time_limit=-1"], "time_limit"),
        (
            ["--task", "school/mission", "--task-arg", "leader_controller=bogus"],
            "leader_controller",
        ),
    ],
)
def test_bad_task_arguments_exit_2_naming_them(argv, named, tmp_path, capsys):
    assert main(["train", "--out", str(tmp_path), *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and named in err[0]


@pytest.mark.parametrize("name", sorted(p.name for p in POLICIES.glob("paper_protocol/config*")))
def test_shipped_configs_load_as_the_runs_they_were(name):
    """The paper-protocol runs' config.json (written before the episodes were a suite task)
    load as the fix-point runs they were."""
    old = json.loads((POLICIES / "paper_protocol" / name).read_text())
    cfg = TrainConfig.from_dict(old)
    assert (cfg.task, cfg.d_max, cfg.lr, cfg.episodes, cfg.seeds) == (
        "fish/cruise",
        None,
        1e-5,
        3000,
        old["seeds"],
    )
    assert cfg.episode_task.steps == 300 and cfg.episode_task.terminate_on_success
    assert TrainConfig.from_dict(cfg.to_dict()) == cfg


@pytest.mark.parametrize(
    "field, value", [("reward", "time"), ("observation", "motion"), ("leader_in_plant", True)]
)
def test_configs_of_retired_options_fail_naming_them(field, value):
    with pytest.raises(InputError, match=f"{field}.*retired"):
        TrainConfig.from_dict({"task": "follow", field: value})


def test_old_follow_config_migrates_to_school_follow():
    cfg = TrainConfig.from_dict(
        {
            "role": "follower",
            "task": "follow",
            "steps_per_episode": 300,
            "d_max": 2.0,
            "keep_distance": 0.45,
            "terminate_on_success": False,
            "follow_leader": "pddpg",
            "leader_thrust_scale": [0.7, 0.92],
            "min_target_distance": 1.0,
            "target_speed": 0.0,
            "target_turn_prob": 0.01,
        }
    )
    kwargs = {
        "time_limit": 30.0,
        "d_max": 2.0,
        "keep_distance": 0.45,
        "terminate_on_success": False,
        "leader_controller": "pddpg",
        "leader_thrust_scale": [0.7, 0.92],
    }
    assert cfg == TrainConfig(role="follower", task="school/mission", task_kwargs=kwargs)
    task = cfg.episode_task
    assert (task.steps, task.d_max, task.keep_distance, task.leader_thrust_scale) == (
        300,
        2.0,
        0.45,
        (0.7, 0.92),
    )


def test_follower_command_reproduces_the_shipped_log(tmp_path):
    """policies/README.md's follower command at 2 episodes (the warm-up: no updates) gives the
    first rows of ``policies/follower_np5_log.csv`` (bit for bit at 1e313b1 on the machine that
    trained it; to float round-off of the last digit on others)."""
    argv = shlex.split(FOLLOWER.replace("--episodes 450", "--episodes 2"))
    assert main(["train", *argv, "--out", str(tmp_path), "--no-progress"]) == 0
    got = np.loadtxt(tmp_path / "log.csv", delimiter=",", skiprows=1)
    shipped = np.loadtxt(Path(POLICIES / "follower_np5_log.csv"), delimiter=",", skiprows=1)
    np.testing.assert_allclose(got, shipped[:2], rtol=1e-12, atol=0)


def test_train_config_has_at_most_20_fields():
    assert len(dataclasses.fields(TrainConfig)) <= 20


def test_a_run_with_an_old_config_json_resumes_as_the_run_it_was(tmp_path):
    """A run whose config.json has the flat episode fields of fishmj up to 1e313b1 resumes and
    grows into the run the new flags give."""
    tiny = "--plant analytic --episodes {} --learning-starts 20 --batch-size 16 --no-progress"
    new = shlex.split(tiny.format(3)) + ["--task-arg", "time_limit=2.5"]
    assert main(["train", *new, "--out", str(tmp_path / "new")]) == 0
    old = tmp_path / "old"
    assert main(["train", *shlex.split(tiny.format(2)), "--task-arg", "time_limit=2.5",
                 "--out", str(old)]) == 0  # fmt: skip
    cfg = json.loads((old / "config.json").read_text())
    del cfg["task_kwargs"]
    cfg |= {"task": "fixpoint", "steps_per_episode": 25, "spawn_low": 1.0, "d_max": None}
    cfg |= {"reward": "paper", "target_speed": 0.0, "updates_per_step": 1}
    (old / "config.json").write_text(json.dumps(cfg))
    assert main(["train", "--resume", "--episodes", "3", "--out", str(old), "--no-progress"]) == 0
    assert (old / "log.csv").read_text() == (tmp_path / "new" / "log.csv").read_text()
