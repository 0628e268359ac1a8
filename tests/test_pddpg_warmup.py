"""A demonstrated warm-up (``TrainConfig.warmup``, fishmj/pddpg/warmup.py) on tiny real runs:
the actor is cloned from the demonstrator, resumes through the warm-up are exact, bad specs fail."""

import numpy as np
import pytest
import torch

from fishmj.controllers import make_controller
from fishmj.errors import InputError
from fishmj.features import K2, PHI_MAX
from fishmj.pddpg import networks as nets
from fishmj.pddpg.config import TrainConfig
from fishmj.pddpg.trainer import Trainer

TINY = dict(
    episodes=3,
    hidden=(64, 48),
    task_kwargs={"time_limit": 4.0},
    learning_starts=120,
    batch_size=32,
    lr=1e-3,
    checkpoint_every=1,
    plant="analytic",
    warmup="los",
)


def test_the_actor_is_cloned_from_the_demonstrator(tmp_path):
    """After a LOS warm-up, the cloned actor does what LOS does on eq (9)'s observations:
    no thrust with the target behind, full thrust with it dead ahead, the yaw moment's sign
    the bearing's; a random actor's outputs are nowhere near."""
    torch.set_num_threads(1)
    cfg = TrainConfig(seeds=[0], **{**TINY, "learning_starts": 400, "episodes": 50})
    trainer = Trainer(cfg, tmp_path)
    ahead = torch.tensor([[[5.0, 0.0]]])
    with torch.no_grad():
        before = float(nets.actor(trainer.agent.actor, ahead)[0, 0, 0])
    trainer.run(max_steps=cfg.learning_starts + 1, progress=False)
    phi = np.radians([-150.0, -60.0, 0.0, 60.0, 150.0])
    obs = torch.tensor(np.stack([np.full(5, 5.0), K2 * phi / PHI_MAX], -1), dtype=torch.float32)
    with torch.no_grad():
        out = nets.actor(trainer.agent.actor, obs[None])[0]
    thrust, moment = out[:, 0].numpy(), out[:, 1].numpy()
    assert thrust[0] < -0.8 and thrust[-1] < -0.8  # 0 N with the target behind (a0 = -1)
    assert thrust[2] > 0.8  # 6 N with it ahead (a0 = 1)
    assert np.all(np.sign(moment[[0, 1, 3, 4]]) == np.sign(phi[[0, 1, 3, 4]]))
    assert before < 0.8  # the untrained actor did not thrust fully ahead already


def test_resume_within_the_warm_up_continues_identically(tmp_path):
    torch.set_num_threads(1)
    cfg = TrainConfig(seeds=[0, 1], **{**TINY, "episodes": 5})  # the cut within the warm-up
    whole = Trainer(cfg, tmp_path / "full")
    whole.run(progress=False)
    assert 57 < cfg.learning_starts < whole.steps  # cut in the warm-up, cloned after it
    part = Trainer(cfg, tmp_path / "cut")
    assert part.run(max_steps=57, progress=False) == "interrupted"
    del part
    assert Trainer(cfg, tmp_path / "cut", resume=True).run(progress=False) == "finished"
    full = np.loadtxt(tmp_path / "full/log.csv", delimiter=",", skiprows=1)
    cut = np.loadtxt(tmp_path / "cut/log.csv", delimiter=",", skiprows=1)
    assert np.array_equal(full, cut)
    for name in ("policy_s0_np5.npz", "policy_s1_np5.npz"):
        a, b = np.load(tmp_path / "full" / name), np.load(tmp_path / "cut" / name)
        assert all(np.array_equal(a[k], b[k], equal_nan=a[k].dtype.kind == "f") for k in a.files)
    make_controller("pddpg", role="leader", policy=tmp_path / "full/policy_s0_np5.npz")


@pytest.mark.parametrize("spec", ["nope", "los+bogus"])
def test_a_bad_demonstrator_is_refused_naming_it(spec):
    with pytest.raises(InputError, match="warmup"):
        TrainConfig(warmup=spec)
