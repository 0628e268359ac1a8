"""The asymmetric critic (``TrainConfig.critic_sees="motion"``) on tiny real runs: the buffer
holds the fish's own motion beside eq (9)'s pair, the critic reads it, the actor and the policy
file do not (its resumes: tests/test_pddpg_trainer.py)."""

import numpy as np
import torch

from fishmj.controllers import make_controller
from fishmj.controllers.pddpg.observation import MOTION_SCALE
from fishmj.pddpg.config import TrainConfig
from fishmj.pddpg.trainer import Trainer

TINY = dict(
    episodes=4,
    hidden=(64, 48),
    task_kwargs={"time_limit": 4.0},
    learning_starts=30,
    batch_size=32,
    checkpoint_every=1,
    plant="analytic",
    critic_sees="motion",
)


def test_the_critic_sees_the_motion_and_the_actor_does_not(tmp_path):
    torch.set_num_threads(1)
    cfg = TrainConfig(seeds=[0], **TINY)
    trainer = Trainer(cfg, tmp_path)
    state = trainer.env.states()[0]
    trainer.run(max_steps=1, progress=False)
    stored = trainer.buffer.data["obs"][0, 0].numpy()
    assert stored.shape == (5,)
    np.testing.assert_allclose(stored[2:], state[3:6] * np.array(MOTION_SCALE), rtol=1e-6)
    assert trainer.agent.critic[0].shape[1] == 5 + 2  # state and action in
    assert trainer.agent.actor[0].shape[1] == 2  # eq (9)'s pair in
    trainer.run(progress=False)
    policy = make_controller("pddpg", role="leader", policy=tmp_path / "policy_s0_np5.npz")
    assert policy.layers[0].shape == (2, 64)
