#!/usr/bin/env bash
# experiments/leader_warmup: the command lines as recorded in its README.md.
# Ran at the retired commit f509ecb: git checkout f509ecb && pip install -e ., then run this
# from that checkout (today's fishmj no longer has the option).
# '...' stands for the further runs' policies (runs/leader_demo_b, _g97, _g99, _lr5, _clone).
set -euo pipefail

fishmj train --role leader --plant mujoco --np 5 --seed 0,1 --episodes 150 --lr 1e-3 --noise 0.2 \
    --warmup los --checkpoint-every 10 --out runs/leader_demo_a      # b: --lr 1e-4 --noise 0.1
# g97, g99: as b with --gamma 0.97 / 0.99; lr5: as b with --lr 1e-5 (the paper's)
python -c "from fishmj.training.config import TrainConfig; from fishmj.training.trainer import Trainer
cfg = TrainConfig(seeds=[0, 1], episodes=150, exploration_noise=0.1, warmup='los')
t = Trainer(cfg, 'runs/leader_demo_clone'); t.run(max_steps=cfg.learning_starts + 1)
[t.export_policy(k, t.out / f'policy_s{s}_np5.npz') for k, (s, _) in enumerate(cfg.slots)]"
fishmj check los,nmpc,pddpg,pddpg:runs/leader_demo_a/policy_s0_np5.npz,... --role leader --plant mujoco
