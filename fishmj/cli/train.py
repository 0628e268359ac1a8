"""``fishmj train``: PDDPG training (Algorithm 1) with a progress bar, logs and checkpoints."""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import typing
from pathlib import Path
from typing import Any, Literal, get_args, get_origin

import torch

from fishmj.arguments import parse_key_values
from fishmj.cli.common import add_command, print_json
from fishmj.errors import InputError
from fishmj.paths import check_output_dir, read_text
from fishmj.plants import PLANTS
from fishmj.training.config import TrainConfig
from fishmj.training.episodes import TASKS
from fishmj.validation import check_seed

# Option strings of a field other than its --field-name (the first shows first in --help).
OPTION_NAMES = {
    "seeds": ["--seed", "--seeds"],
    "nps": ["--np", "--nps"],
    "exploration_noise": ["--noise", "--exploration-noise"],
    "task_kwargs": ["--task-arg"],
}


def add_parser(sub) -> None:
    p = add_command(sub, "train", "train PDDPG (Algorithm 1); logs and checkpoints into --out", run)
    defaults = TrainConfig()
    hints = typing.get_type_hints(TrainConfig)
    for f in dataclasses.fields(TrainConfig):  # left out: absent from the namespace
        kind, shown = _kind(hints[f.name], getattr(defaults, f.name))
        p.add_argument(
            *_flags(f.name),
            dest=f.name,
            default=argparse.SUPPRESS,
            help=f"{f.metadata['help']} (default: {shown})",
            **kind,
        )
    p.add_argument("--out", default="runs/train", help="output folder")
    p.add_argument(
        "--resume",
        action="store_true",
        help="continue from OUT/checkpoint.pt (from episode 0 when the run has none yet) with "
        "the settings of OUT/config.json, refusing options that contradict them; with "
        "--episodes N above the run's, continue it to N episodes (resumes are exact, so this is "
        "the run of N episodes)",
    )
    p.add_argument(
        "--force", action="store_true", help="replace the run already in OUT (else refused)"
    )
    p.add_argument("--threads", type=int, default=1, help="torch CPU threads")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--json", action="store_true", help="last stdout line: the run summary as JSON")


def _flags(name: str) -> list[str]:
    """The option strings of TrainConfig field ``name`` (the first shows first in --help)."""
    return OPTION_NAMES.get(name, [f"--{name.replace('_', '-')}"])


def _kind(tp: Any, default: Any) -> tuple[dict[str, Any], str]:
    """argparse keywords of a TrainConfig field of type ``tp`` (its parser) and its default as
    the command line writes it."""
    if tp is bool:
        return {"action": argparse.BooleanOptionalAction}, str(default)
    if get_origin(tp) is Literal:
        return {"choices": list(get_args(tp))}, default
    if tp is dict:  # task_kwargs: KEY=VALUE items, checked against the task's arguments
        return {"action": "append", "metavar": "KEY=VALUE"}, "none"
    if get_origin(tp) in (list, tuple):
        args = get_args(tp)
        length = len(args) if get_origin(tp) is tuple else None
        shown = ",".join(map(str, default))
        return {"type": _comma_list(args[0], length), "metavar": "V,V,..."}, shown
    return {"type": tp}, str(default)


def _comma_list(item: type, length: int | None):
    """A comma-list converter (its name shows in argparse's one-line error)."""

    def parse(text: str) -> list:
        values = [item(v) for v in text.split(",")]  # ValueError -> argparse's one-line error
        if length is not None and len(values) != length:
            raise ValueError(text)
        return values

    parse.__name__ = f"comma-separated list of {f'{length} ' if length else ''}{item.__name__}"
    return parse


def given_options(args) -> dict[str, Any]:
    """The TrainConfig fields the command line sets (the options left out are absent)."""
    return {
        f.name: getattr(args, f.name) for f in dataclasses.fields(TrainConfig) if f.name in args
    }


def config_from_args(args, base: TrainConfig | None = None) -> TrainConfig:
    """``base`` (default: TrainConfig()) with the options an argument namespace gives; a new
    ``--task`` without ``--task-arg`` starts from that task's own arguments."""
    base = base or TrainConfig()
    kw = given_options(args)
    if kw.get("plant", base.plant) not in PLANTS:
        raise InputError(f"--plant {kw['plant']!r}: expected one of {', '.join(PLANTS)}")
    task = kw.get("task", base.task)
    if task not in TASKS:
        raise InputError(f"--task {task!r}: expected one of {', '.join(TASKS)}")
    if "task_kwargs" in kw or task != base.task:
        names = [f.name for f in dataclasses.fields(TASKS[task])]
        kw["task_kwargs"] = parse_key_values("--task-arg", kw.get("task_kwargs", []), names)
    for s in kw.get("seeds", ()):
        check_seed("--seed", s)
    return dataclasses.replace(base, **kw)


def resumed_config(path: Path) -> TrainConfig:
    """The TrainConfig stored in ``path`` (a run's config.json), or InputError naming
    --resume and the file when it is missing, not a JSON object, or a field is of the wrong
    type or out of range."""
    try:
        data = json.loads(read_text("--resume", path))
    except json.JSONDecodeError as exc:
        raise InputError(
            f"--resume: {path} is damaged (not JSON: {exc.msg}, line {exc.lineno})"
        ) from None
    if not isinstance(data, dict):
        raise InputError(
            f"--resume: {path} is damaged (a JSON {type(data).__name__}; expected "
            "an object of TrainConfig fields)"
        )
    defaults = TrainConfig()
    for key, value in data.items():
        default = getattr(defaults, key, value)
        if not _same_kind(value, default):
            kind = "a number" if default is None else type(default).__name__
            raise InputError(f"--resume: {path} is damaged ({key}={value!r}: expected {kind})")
    try:
        return TrainConfig.from_dict(data)
    except (InputError, TypeError) as exc:
        raise InputError(f"--resume: {path} is damaged ({exc})") from None


def _same_kind(value, default) -> bool:
    """Whether a JSON value can stand for a TrainConfig default (numbers for numbers, lists
    for lists and tuples, None only where None is the default)."""
    if default is None:
        return value is None or (isinstance(value, int | float) and not isinstance(value, bool))
    if isinstance(default, bool | str | dict):
        return type(value) is type(default)
    if isinstance(default, int | float):
        return isinstance(value, int | float) and not isinstance(value, bool)
    return isinstance(value, list) and all(_same_kind(v, d) for v, d in zip(value, default))


def resumed(saved: TrainConfig, args, path: Path) -> TrainConfig:
    """The run ``path`` (its config.json) holds, continued to the ``--episodes`` given (a
    resumed run can only grow: its policy is exported when the last episode ends); any other
    option that differs from ``saved`` is an InputError naming it and the saved value."""
    wanted = config_from_args(args, saved)
    clash = [
        n
        for n in given_options(args)
        if n != "episodes" and getattr(wanted, n) != getattr(saved, n)
    ]
    if clash:
        flags = ", ".join(f"{_flags(n)[0]} {_shown(getattr(wanted, n))}" for n in clash)
        kept = ", ".join(f"{n}={_shown(getattr(saved, n))}" for n in clash)
        raise InputError(
            f"--resume: {flags} contradict{'s' * (len(clash) == 1)} the run's {path} ({kept}); "
            "leave them out to continue it, or start a new run with --force"
        )
    if wanted.episodes < saved.episodes:
        raise InputError(
            f"--episodes {wanted.episodes} with --resume: the run has {saved.episodes} "
            "episodes; a resumed run can only be extended"
        )
    return wanted


def _shown(value: Any) -> str:
    """A config value as the command line writes it."""
    if isinstance(value, list | tuple):
        return ",".join(map(str, value))
    if isinstance(value, dict):
        return " ".join(f"{k}={_shown(v)}" for k, v in value.items()) or "none"
    return str(value)


def _trainer(args, out: Path):
    """The Trainer the command asks for: the run in ``out`` resumed (``--resume``), or a new
    one (refused where ``out`` holds a run, unless ``--force``, which replaces its files); a new
    run's folder is made once its configuration holds."""
    from fishmj.training.trainer import Trainer, run_files

    if args.resume and args.force:
        raise InputError("--force with --resume: expected one of them (replace or continue)")
    if not args.resume:
        cfg = config_from_args(args)
        check_output_dir("--out", str(out))
        earlier = run_files(out)
        if earlier and not args.force:
            names = ", ".join(p.name for p in earlier[:3]) + (", ..." if len(earlier) > 3 else "")
            raise InputError(
                f"--out {out}: holds an earlier run ({names}); continue it with --resume or "
                "replace it with --force"
            )
        for p in earlier:
            p.unlink()
        return Trainer(cfg, out)
    check_output_dir("--out", str(out))
    cfg = resumed(resumed_config(out / "config.json"), args, out / "config.json")
    if not (out / "checkpoint.pt").exists():  # killed before its first checkpoint
        print(f"--resume: {out} has no checkpoint yet; training from episode 0", file=sys.stderr)
        return Trainer(cfg, out)
    try:
        return Trainer(cfg, out, resume=True)
    except InputError as exc:  # an empty or damaged checkpoint (names the file)
        raise InputError(f"--resume: {exc}") from None
    except (KeyError, RuntimeError, ValueError) as exc:  # tensors of another config
        first = str(exc).strip().splitlines()[0]
        raise InputError(
            f"--resume: {out / 'checkpoint.pt'} is damaged or does not match "
            f"{out / 'config.json'} ({first})"
        ) from None


def run(args) -> int:
    if args.threads < 1:
        raise InputError(f"--threads {args.threads}: expected >= 1")
    torch.set_num_threads(args.threads)
    out = Path(args.out)
    trainer = _trainer(args, out)
    status = trainer.run(progress=not args.no_progress)
    summary = {"status": status, **trainer.summary()}
    if args.json:
        print_json(summary)
    else:
        for s in summary["slots"]:
            print(
                f"seed {s['seed']} N_p {s['np']}: {s['episodes']} episodes, "
                f"final return {s['final_return']}, final Done rate {s['final_done_rate']}"
            )
        print(
            f"{status}: {summary['env_steps']} steps in {summary['train_seconds']} s "
            f"({summary['seed_updates_per_s']} seed-updates/s), out {out}"
        )
    return 0 if status == "finished" else 130
