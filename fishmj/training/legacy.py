"""Runs of earlier fishmj: ``config.json`` files and checkpoints.

:func:`migrate` maps a config of fishmj up to 1e313b1, whose episodes were flat TrainConfig
fields, onto today's: ``task="fixpoint"`` / ``"follow"`` become the suite tasks
``fish/cruise`` / ``school/mission`` with the episode fields as their ``task_kwargs``. An
option retired since (experiments/retired_in_issue_28) is accepted at the value that turned it
off and is an InputError naming it at any other, as is a constant that is no longer an option
at a value other than its own. A config naming the training task ``school/follow`` (its name
until the follow episodes became the suite task ``school/mission``) gets today's name.

:func:`upgrade_state_dict` maps an episode checkpoint of the trainer's own follow episodes
(before they were ``school/mission``) onto the suite view's keys.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch

from fishmj.dynamics import CONTROL_PERIOD
from fishmj.errors import InputError
from fishmj.geometry import POOL_SIZE

TASKS = {"fixpoint": "fish/cruise", "follow": "school/mission"}
RENAMED_TASKS = {"school/follow": "school/mission"}  # the training task's earlier names
# old field -> its task argument
RENAMED = {
    "success_distance": "success_distance",
    "terminate_on_success": "terminate_on_success",
    "d_max": "d_max",
    "keep_distance": "keep_distance",
}
CRUISE_ONLY = {"min_target_distance": "min_distance"}
FOLLOW_ONLY = {"follow_leader": "leader_controller", "leader_thrust_scale": "leader_thrust_scale"}
# old fields at the only value they may still have: retired options (off) and today's constants
FIXED: dict[str, Any] = {
    "reward": "paper",
    "clearance_penalty": 0.0,
    "leader_in_plant": False,
    "target_speed": 0.0,
    "target_noise": 0.0,
    "snapshot_every": 0,
    "updates_per_step": 1,
    "yaw_rate_threshold_deg_s": 20.0,
    "pool_size": POOL_SIZE,
    "spawn_low": 1.0,
    "spawn_high": 7.0,
}
IGNORED = ("target_turn_prob",)  # meant nothing with static targets
OBSERVATIONS = ("paper", "target_velocity")


def migrate(d: dict) -> dict:
    """Today's TrainConfig fields for config ``d`` (``d`` itself when it is already today's)."""
    if d.get("task") in RENAMED_TASKS:
        return {**d, "task": RENAMED_TASKS[d["task"]]}
    if d.get("task", "fixpoint") not in TASKS:
        return d
    old = dict(d)
    task = TASKS[old.pop("task", "fixpoint")]
    for key, value in FIXED.items():
        if key in old and old.pop(key) != value:
            raise InputError(
                f"{key}={d[key]!r}: retired or fixed since 1e313b1 "
                "(experiments/retired_in_issue_28; run it with fishmj at that commit)"
            )
    for key in IGNORED:
        old.pop(key, None)
    if old.get("observation", "paper") not in OBSERVATIONS:
        raise InputError(
            f"observation={old['observation']!r}: retired since 1e313b1 "
            "(experiments/retired_in_issue_28)"
        )
    kwargs = dict(old.pop("task_kwargs", {}))
    if "steps_per_episode" in old:
        kwargs["time_limit"] = round(old.pop("steps_per_episode") * CONTROL_PERIOD, 9)
    extra = CRUISE_ONLY if task == "fish/cruise" else FOLLOW_ONLY
    dropped = FOLLOW_ONLY if task == "fish/cruise" else CRUISE_ONLY
    for src, dst in {**RENAMED, **extra}.items():
        if src in old:
            kwargs[dst] = old.pop(src)
    for src in dropped:  # the other task's arguments, unused by this one
        old.pop(src, None)
    return {**old, "task": task, "task_kwargs": kwargs}


def upgrade_state_dict(sd: dict[str, torch.Tensor]) -> dict[str, torch.Tensor]:
    """Today's episode keys for checkpoint ``sd``: the follow episodes' mission seeds, leader
    states, waypoint indices and leader memories become the episode seeds and the task memory
    (``FollowMission.memory``); a fix-point checkpoint without target velocities gets zeros."""
    sd = dict(sd)
    if "env.mission_seeds" in sd:
        sd["env.episode_seeds"] = sd.pop("env.mission_seeds")
        index = sd.pop("env.waypoint_index").to(torch.float64)[:, None]
        memory = [sd.pop("env.leaders"), index, sd.pop("env.leader_memory")]
        sd["env.task_memory"] = torch.cat(memory, dim=1)
    if "env.target_vel" not in sd:
        sd["env.target_vel"] = torch.from_numpy(np.zeros_like(sd["env.targets"].numpy()))
    return sd
