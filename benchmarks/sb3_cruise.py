"""Stable-Baselines3 on ``fish/cruise`` through the gymnasium view: train, then evaluate.

Trains ``--algo`` (TD3 by default: SB3's defaults, except the discount ``--gamma`` 0.98, plus
Gaussian action noise 0.1 and 5000 random warm-up steps) for ``--steps`` environment steps on
``gymnasium.make("fishmj/fish-cruise-v0", plant=...)``, then runs ``--episodes-eval`` deterministic
episodes on seeds the training never saw (``seed + 1000 + i``) and reports the success rate
(``info["is_success"]`` on the last step) and the mean return. The task, its reward and its episode
ends are the suite's defaults. ``--obs``: ``egocentric`` (default) feeds the policy the observation
entries ``error`` (d_sg in m, phi_sg), ``normalised`` (eq 9, what PDDPG's actor sees) and
``reward_terms`` (eq 10's terms) through gymnasium's FilterObservation + FlattenObservation;
``eq9`` the ``normalised`` pair alone (what PDDPG's actor sees); ``all`` is the view's
``flat=True`` (every entry, absolute positions included). ``--net`` sets the hidden layers of
the actor and critics (SB3's default without it). ``--export PATH`` writes a TD3 or DDPG actor
trained on ``eq9`` without ``--normalize-obs`` as a PDDPG policy file (its layers, N_p = 0, the
leader's action scaling, d_max from the start as eq 8): ``fishmj eval --controllers
pddpg:PATH+adapt=off`` then acts exactly as the trained actor (the leaderboard's SB3 baseline,
docs/leaderboard.md). ``--reward-form``
trains on the view's ``suite`` rewards (default), their ``cost`` form (the same return less the
step limit) or ``progress`` (the cost form plus progress towards the target); the evaluation
reads the suite's return. ``--normalize-obs`` standardises observations with VecNormalize. One
CPU thread (``OMP_NUM_THREADS=1`` is set if unset). Progress (SB3's rollout table, success rate
included) every 50 episodes on stdout; a readable table, then one JSON line. Needs the ``sb3``
extra (``pip install fishmj[sb3]``).

    python benchmarks/sb3_cruise.py --algo td3 --steps 100000 --plant mujoco --seed 0
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

import gymnasium  # noqa: E402
import numpy as np  # noqa: E402
import stable_baselines3 as sb3  # noqa: E402
import torch  # noqa: E402
from stable_baselines3.common.monitor import Monitor  # noqa: E402
from stable_baselines3.common.noise import NormalActionNoise  # noqa: E402
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import machine_info  # noqa: E402

from fishmj import gym  # noqa: E402

ALGOS = {"td3": sb3.TD3, "ddpg": sb3.DDPG, "sac": sb3.SAC}
TASK = "fish/cruise"


OBSERVATIONS = {
    "eq9": ["normalised"],
    "normalised": ["normalised", "reward_terms"],
    "egocentric": ["error", "normalised", "reward_terms"],
}


def make_env(plant: str, obs: str, reward_form: str = "suite") -> gymnasium.Env:
    """The gymnasium view of ``fish/cruise`` with a flat Box observation (``obs``: see above) and
    rewards in ``reward_form`` (the suite's, or its cost form: the return less the step limit)."""
    gym.register_all()
    kw = {"plant": plant, "reward_form": reward_form}
    if obs == "all":
        return gymnasium.make(gym.env_id(TASK), flat=True, **kw)
    env = gymnasium.make(gym.env_id(TASK), **kw)
    return gymnasium.wrappers.FlattenObservation(
        gymnasium.wrappers.FilterObservation(env, OBSERVATIONS[obs])
    )


def train(
    algo: str,
    steps: int,
    plant: str,
    obs: str,
    seed: int,
    gamma: float,
    form: str,
    norm: bool,
    net: list[int] | None = None,
):
    """The trained model, its observation map (VecNormalize's running standardisation with
    ``norm``, frozen after training; else the identity) and the training wall time in s."""
    env = make_env(plant, obs, form)
    vec = None
    if norm:
        vec = VecNormalize(DummyVecEnv([lambda: Monitor(env)]), norm_obs=True, norm_reward=False)
    noise = None if algo == "sac" else NormalActionNoise(np.zeros(2), 0.1 * np.ones(2))
    model = ALGOS[algo](
        "MlpPolicy",
        vec or env,
        action_noise=noise,
        learning_starts=5000,
        gamma=gamma,
        seed=seed,
        device="cpu",
        verbose=1,
        policy_kwargs={"net_arch": net} if net else None,
    )
    t0 = time.perf_counter()
    model.learn(total_timesteps=steps, log_interval=50)
    seconds = time.perf_counter() - t0
    if vec is None:
        return model, (lambda o: o), seconds
    vec.training = False
    return model, vec.normalize_obs, seconds


def export_actor(model, path: Path) -> None:
    """The deterministic actor of a TD3 / DDPG ``model`` (Linear-ReLU-...-Tanh on the ``eq9``
    pair) as a PDDPG policy file: its layers and the meta of a leader acting on eq (9)
    without test-time prediction (fishmj.controllers.pddpg.policy)."""
    from fishmj.actuators import action_bounds
    from fishmj.controllers.pddpg.policy import save_policy
    from fishmj.training.config import YAW_RATE_THRESHOLD_DEG_S

    linear = [m for m in model.actor.mu if isinstance(m, torch.nn.Linear)]
    layers = [t for m in linear for t in (m.weight.detach().T.numpy(), m.bias.detach().numpy())]
    (thrust_low, moment_low), (thrust_high, _) = action_bounds("leader")
    meta = {
        "role": "leader",
        "n_p": 0,
        "thrust_half_range": (thrust_high - thrust_low) / 2,
        "moment_limit": -moment_low,
        "d_max": float("nan"),
        "yaw_rate_threshold_deg_s": YAW_RATE_THRESHOLD_DEG_S,
        "observation": "paper",
        "predict_target": "hold",
    }
    path.parent.mkdir(parents=True, exist_ok=True)
    save_policy(path, layers, meta)


def evaluate(model, observe, plant: str, obs: str, seed: int, episodes: int) -> dict:
    """Success rate, mean (suite-form) return and mean episode length of deterministic
    episodes."""
    env = make_env(plant, obs)
    success, returns, lengths = [], [], []
    for i in range(episodes):
        obs, info = env.reset(seed=seed + 1000 + i)
        done, ret, n = False, 0.0, 0
        while not done:
            action, _ = model.predict(observe(obs), deterministic=True)
            obs, reward, terminated, truncated, info = env.step(action)
            ret, n, done = ret + reward, n + 1, terminated or truncated
        success.append(info["is_success"])
        returns.append(ret)
        lengths.append(n)
    return {
        "success_rate": float(np.mean(success)),
        "mean_return": float(np.mean(returns)),
        "mean_episode_steps": float(np.mean(lengths)),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--algo", choices=sorted(ALGOS), default="td3")
    parser.add_argument("--steps", type=int, default=100_000, help="training env steps")
    parser.add_argument("--plant", default="mujoco", help="analytic, mujoco or mujoco-exact")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--obs", choices=[*OBSERVATIONS, "all"], default="egocentric")
    parser.add_argument("--net", default=None, help="hidden layer sizes, e.g. 64,64")
    parser.add_argument(
        "--gamma",
        type=float,
        default=0.98,
        help="discount (SB3's default 0.99 gave 0%% success at 100k steps, 0.98 88%%)",
    )
    parser.add_argument(
        "--reward-form",
        choices=list(gym.REWARD_FORMS),
        default="suite",
        help="training rewards: the suite's, or its cost form (same ranking; fishmj/gym.py)",
    )
    parser.add_argument(
        "--normalize-obs",
        action="store_true",
        help="standardise observations with SB3's VecNormalize (running mean and std, frozen "
        "for the evaluation); the egocentric entries reach ~10 (eq 9's d~ starts at k1 = 10)",
    )
    parser.add_argument("--episodes-eval", type=int, default=100)
    parser.add_argument("--save", type=Path, help="save the trained model here (.zip)")
    parser.add_argument(
        "--export", type=Path, help="write the actor as a PDDPG policy file (.npz; see above)"
    )
    args = parser.parse_args()
    if args.export and (args.algo == "sac" or args.obs != "eq9" or args.normalize_obs):
        parser.error("--export: needs --algo td3 or ddpg, --obs eq9 and no --normalize-obs")
    net = [int(n) for n in args.net.split(",")] if args.net else None
    torch.set_num_threads(1)
    model, observe, train_s = train(
        args.algo,
        args.steps,
        args.plant,
        args.obs,
        args.seed,
        args.gamma,
        args.reward_form,
        args.normalize_obs,
        net,
    )
    if args.save:
        model.save(args.save)
    if args.export:
        export_actor(model, args.export)
    t0 = time.perf_counter()
    res = evaluate(model, observe, args.plant, args.obs, args.seed, args.episodes_eval)
    eval_s = time.perf_counter() - t0
    print(
        f"{'algo':5} {'plant':13} {'steps':>7} {'steps/s':>8} {'episodes':>8} {'success':>8} "
        f"{'return':>8}"
    )
    print(
        f"{args.algo:5} {args.plant:13} {args.steps:7d} {args.steps / train_s:8.1f} "
        f"{args.episodes_eval:8d} {res['success_rate']:8.2f} {res['mean_return']:8.1f}"
    )
    print(
        json.dumps(
            {
                "benchmark": "sb3_cruise",
                "task": TASK,
                "algo": args.algo,
                "plant": args.plant,
                "obs": args.obs,
                "seed": args.seed,
                "gamma": args.gamma,
                "reward_form": args.reward_form,
                "normalize_obs": args.normalize_obs,
                "net": net,
                "steps": args.steps,
                "episodes_eval": args.episodes_eval,
                **res,
                "train_wall_s": round(train_s, 1),
                "eval_wall_s": round(eval_s, 1),
                "train_steps_per_s": round(args.steps / train_s, 1),
                "machine": machine_info("stable-baselines3", "torch", "gymnasium", "mujoco"),
            }
        )
    )


if __name__ == "__main__":
    main()
