"""``fishmj run``: episodes of a suite task with named controllers, metrics printed."""

from __future__ import annotations

import sys
from dataclasses import dataclass, field

from tqdm import tqdm

from fishmj import suite
from fishmj.arguments import parse_key_values
from fishmj.cli.common import add_command, check_options, emit
from fishmj.controllers.spec import grammar, parse_spec
from fishmj.errors import InputError
from fishmj.plants import PLANTS, check_plant_names
from fishmj.runner import ControllerPolicy, run_episode
from fishmj.suite.environment import scripted_leader, task_arguments
from fishmj.suite.summary import episode_metrics, summarize
from fishmj.validation import check_seed
from fishmj.video import VIEWS, VideoOptions, VideoRecorder, check_video_path, gif_every

DEFAULT_CONTROLLER = "los"
# Factory arguments the command sets itself (--seed, --plant, --plant-arg; --leader drives
# school/follow's scripted leader).
_SET_BY_COMMAND = ("random", "plant", "plant_kwargs", "environment_kwargs", "leader_controller")


def add_task_arguments(p, controller: str = DEFAULT_CONTROLLER) -> None:
    """Task, controller and plant options shared by ``run`` and ``render``."""
    p.add_argument("task", help=f"DOMAIN/TASK, one of {', '.join(suite.task_names())}")
    p.add_argument(
        "--controller",
        default=controller,
        help=f"every agent-driven fish: a controller spec (zero, random: the floors); {grammar()}",
    )
    p.add_argument("--leader", default=None, help="school tasks: the leader's controller spec")
    p.add_argument("--followers", default=None, help="school tasks: SPEC1,SPEC2,... per follower")
    p.add_argument("--plant", default="mujoco", help=f"one of {', '.join(PLANTS)}")
    p.add_argument(
        "--task-arg",
        action="append",
        default=None,
        metavar="KEY=VALUE",
        help="a named argument of the task (repeatable), e.g. eq1_form=printed, "
        "n_followers=1, time_limit=20; VALUE: a number, a comma list, on/off, "
        "none, or a string",
    )
    p.add_argument(
        "--plant-arg",
        action="append",
        default=None,
        metavar="KEY=VALUE",
        help="a named argument of the plant (repeatable), e.g. current=0.2,0, "
        "wake=on, noise_std=0.01, delay_steps=1",
    )
    p.add_argument("--seed", type=int, default=0, help="seed of the first episode (+1 each)")


@dataclass
class Mission:
    """What ``run`` and ``render`` execute: a task, its plant and its controllers. ``leader``
    drives the leader (or the lone fish; a scripted leader's spec is in ``extra``), and
    ``followers`` the followers one spec each or, when None, ``follower`` every follower: the
    controllers are sized from each episode's task (:meth:`names`), so a school drawn from the
    seed (``school/random``) runs on every seed."""

    task: str
    plant: str
    leader: str
    followers: list[str] | None = None
    follower: str = DEFAULT_CONTROLLER
    extra: dict = field(default_factory=dict)  # task kwargs set by the controllers' options
    task_args: dict = field(default_factory=dict)  # --task-arg
    plant_args: dict = field(default_factory=dict)  # --plant-arg

    def names(self, task, seed: int) -> list[str]:
        """The controller of each fish ``task`` (the episode of ``seed``) controls; InputError
        naming --followers when their number is not the task's."""
        n_followers = getattr(task, "n_followers", 0)
        if self.followers is not None and len(self.followers) != n_followers:
            raise InputError(
                f"--followers {','.join(self.followers)}: the task has {n_followers} followers "
                f"(seed {seed})"
            )
        followers = self.followers if self.followers is not None else [self.follower] * n_followers
        if n_followers == 0:
            return [self.leader]
        if "leader_controller" in self.extra:  # school/follow, school/mission: leader scripted
            return followers
        return [self.leader, *followers]


def task_factory(name: str):
    """The factory of suite task ``name`` (DOMAIN/TASK), else InputError listing the tasks."""
    if name not in suite.task_names():
        raise InputError(f"task {name!r}: expected one of {', '.join(suite.task_names())}")
    domain, task = name.split("/")
    return getattr(suite, domain).SUITE[task]


def mission_from_args(args) -> Mission:
    """The mission the task, controller, plant and KEY=VALUE options ask for, checked (the
    task's own arguments when its first episode is built)."""
    factory = task_factory(args.task)
    known = [k for k in task_arguments(factory) if k not in _SET_BY_COMMAND]
    task_args = parse_key_values("--task-arg", args.task_arg or [], known)
    if args.plant not in PLANTS:
        raise InputError(f"--plant {args.plant!r}: expected one of {', '.join(PLANTS)}")
    plant_args = parse_key_values("--plant-arg", args.plant_arg or [])
    check_plant_names(args.plant, plant_args, "--plant-arg")  # values: when the plant is built
    (leader,) = check_specs(
        "--leader" if args.leader else "--controller", [args.leader or args.controller]
    )
    (follower,) = check_specs("--controller", [args.controller])
    followers = None
    if args.followers is not None:
        followers = check_specs("--followers", args.followers.split(","))
    # a task whose leader is scripted by default (school/follow, school/mission) takes it
    # from --leader (else --controller); the result records it
    extra = {"leader_controller": leader} if scripted_leader(factory) else {}
    return Mission(args.task, args.plant, leader, followers, follower, extra, task_args, plant_args)


def add_parser(sub) -> None:
    p = add_command(sub, "run", "run a suite task with controllers and print its metrics", run)
    add_task_arguments(p)
    p.add_argument("--episodes", type=int, default=1)
    p.add_argument("--video", default=None, help="MP4 or GIF path: record the first episode")
    add_video_arguments(p)
    p.add_argument("--json", action="store_true", help="last stdout line: one JSON object")


def check_specs(option: str, texts: list[str]) -> list[str]:
    """``texts`` as canonical controller specs, else InputError naming ``option`` (also for an
    option that cannot take effect)."""
    specs = [parse_spec(t, option) for t in texts]
    for spec in specs:
        check_options(spec, option)
    return [str(s) for s in specs]


def add_video_arguments(p) -> None:
    """How the video is recorded: options shared by ``run``, ``render`` and ``demo``."""
    p.add_argument(
        "--view",
        choices=list(VIEWS),
        default="top",
        help="top: the whole pool, 640x640; track: the camera following the leader, 960x540",
    )
    p.add_argument("--size", default=None, metavar="WxH", help="frame size (default per --view)")
    p.add_argument(
        "--trail-seconds",
        type=float,
        default=None,
        help="seconds of trail shown, fading over the older half (default 20, 4 above 8 fish)",
    )
    p.add_argument("--speed", type=float, default=1.0, help="playback speed (1: real time)")


def video_options(args) -> VideoOptions:
    """The recording options of ``add_video_arguments``, checked."""
    size = None
    if args.size is not None:
        w, _, h = args.size.lower().partition("x")
        if not (w.isdigit() and h.isdigit()):
            raise InputError(f"--size {args.size}: expected WIDTHxHEIGHT in pixels, e.g. 640x640")
        size = (int(w), int(h))
    return VideoOptions(args.view, size, args.trail_seconds, args.speed)


def video_recorder(env, policy: ControllerPolicy, path: str, options: VideoOptions):
    """A recorder of ``env``'s episode for ``path`` (its format from the suffix), with a
    progress bar counting frames: the reset's and one a step."""
    limit = getattr(env, "_step_limit", None)
    bar = tqdm(
        total=int(limit) + 1 if limit is not None and limit < float("inf") else None,
        desc="render",
        unit="frame",
        file=sys.stderr,
        leave=False,
    )
    width, height = options.size or (None, None)
    return VideoRecorder(
        options.camera,
        width,
        height,
        task=env.task,
        names=policy.names,
        trail_seconds=options.trail_seconds,
        fmt="gif" if path.lower().endswith(".gif") else "mp4",
        gif_every=gif_every(options.speed / env.physics.plant.dt),
        progress=bar,
    )


def run_task(
    m: Mission,
    seed: int = 0,
    episodes: int = 1,
    video: str | None = None,
    options: VideoOptions | None = None,
) -> dict:
    """Run ``episodes`` episodes of ``m`` (seeds ``seed``, ``seed+1``...), summarise metrics;
    ``video``: record the first episode there, as ``options`` say."""
    if episodes < 1:
        raise InputError(f"--episodes {episodes}: expected >= 1")
    check_seed("--seed", seed, count=episodes)
    options = options or VideoOptions()
    per_episode, names = [], []
    for k in range(episodes):
        env = suite.load_name(
            m.task,
            task_kwargs={
                "plant": m.plant,
                "random": seed + k,
                "plant_kwargs": m.plant_args or None,
                **m.extra,
                **m.task_args,
            },
        )
        policy = ControllerPolicy(env.task, m.names(env.task, seed + k), seed=seed + k)
        names = max(names, policy.names, key=len)
        recorder = video_recorder(env, policy, video, options) if video and k == 0 else None
        try:
            ep = run_episode(env, policy, on_step=recorder)
            per_episode.append(episode_metrics(env.task, ep))
            if recorder is not None:
                recorder.close_progress()
                fps = options.speed / env.physics.plant.dt
                print(f"video: {recorder.write(video, fps)}", file=sys.stderr)
        finally:  # interrupted: no temporary stream left behind
            if recorder is not None:
                recorder.discard()
        print(
            f"episode {k + 1}/{episodes}: return {ep.episode_return:.1f}, success {ep.success}",
            file=sys.stderr,
        )
    return {
        "task": m.task,
        "plant": m.plant,
        "controllers": names,  # of the episode with the most fish (school/random)
        **({"scripted_leader": m.extra["leader_controller"]} if m.extra else {}),
        "task_args": m.task_args,
        "plant_args": m.plant_args,
        "seed": seed,
        **summarize(per_episode),
    }


def run(args) -> int:
    if args.video:
        check_video_path("--video", args.video)
    result = run_task(
        mission_from_args(args), args.seed, args.episodes, args.video, video_options(args)
    )
    return emit(result, args.json, print_table)


def print_table(result: dict) -> None:
    """Readable summary of a ``run`` result."""
    print(
        f"{result['task']} on {result['plant']} ({', '.join(result['controllers'])}), "
        f"{result['episodes']} episode(s)"
    )
    if "scripted_leader" in result:
        print(f"  leader scripted by {result['scripted_leader']}")
    for key, value in result.items():
        if isinstance(value, float):
            print(f"  {key:<20} {value:10.3f}")
    if "followers" in result:
        print(f"  leader path {result['leader']['path_length_m']:.2f} m")
        print(f"  {'follower':<10} {'path m':>8} {'phi RMSE':>9} {'phi MAE':>8} {'dist m':>7}")
        for f in result["followers"]:
            print(
                f"  {f['controller']:<10} {f['path_length_m']:8.2f} {f['phi_rmse_deg']:9.1f} "
                f"{f['phi_mae_deg']:8.1f} {f['mean_distance_m']:7.2f}"
            )
