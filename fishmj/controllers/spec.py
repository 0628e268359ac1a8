"""Controller specs, the one way to name a controller: ``NAME[:POLICY_FILE][+OPTION[=VALUE]]...``.

NAME is a registered controller (:data:`CONTROLLERS`) or a user's entry point ``FILE.py:ATTR``
/ ``MODULE:ATTR`` (:mod:`fishmj.controllers.entry`); ``:POLICY_FILE`` is the policy a learned
controller acts with; each ``+OPTION[=VALUE]`` is one entry of that controller's row of
:data:`OPTIONS` and sets one constructor argument (an entry point takes any ``+key=value``,
passed to ``ATTR(role=..., key=value)``). Examples::

    pddpg                          the shipped policy of the fish's role
    pddpg:runs/x/policy_s0_np5.npz  that policy file
    pddpg+lead=0                   distance lead 0 control periods
    pddpg+np=3+predict=off         {role}_np3.npz of the policy folder, no test-time prediction
    pddpg+paper                    the shipped leader, the paper-faithful follower
    nmpc+adapt=off, pddpg+adapt=off  the paper's fixed model (by default the model steps in the
                                   online estimate of the water current, ``+adapt``)
    nmpc+adapt=full                and its inertias are scaled by an online estimate (PDDPG's
                                   default; ``pddpg+adapt=current`` the current alone)
    nmpc, los, selector
    zero, random                   reference floors: no thrust; uniform actions (+seed=N)
    sb3:runs/model.zip             a Stable-Baselines3 policy trained through the gymnasium view
    my_ctl.py:make+gain=2          make(role=..., gain=2) of the file my_ctl.py
    mypkg.controllers:Pursuit      the class Pursuit of an importable module

Values: a flag's bare ``+NAME`` is on, ``=on``/``=off`` (true/false, yes/no) say it; numbers are
finite and >= 0; a choice (``nmpc+adapt=current|full|off``) is one of its words, bare or ``=on``
its first (the controller's default). A name, option or value the grammar does not know, an
option the controller lacks or one given twice is an InputError naming the spec (exit 2 in the
CLI). A path holding ``+`` cannot be named here (pass it as ``policy=`` to ``make_controller``).

A new option is one :class:`Option` in the controllers' rows, setting a constructor argument
(``+adapt`` of ``nmpc`` and ``pddpg``: ``adapt``, :mod:`fishmj.controllers.adapt`).
"""

from __future__ import annotations

import importlib
import inspect
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from fishmj import entrypoints
from fishmj.arguments import parse_value
from fishmj.controllers import entry
from fishmj.controllers.base import Controller, Role
from fishmj.errors import InputError

Value = bool | int | float | str
GRAMMAR = "NAME[:POLICY_FILE][+OPTION[=VALUE]]..."

# name -> "module:Class"; modules are imported on first use (torch and CasADi load slowly).
CONTROLLERS: dict[str, str] = {
    "los": "fishmj.controllers.los:LOSController",
    "nmpc": "fishmj.controllers.nmpc:NMPCController",
    "pddpg": "fishmj.controllers.pddpg:PDDPGController",
    "random": "fishmj.controllers.reference:RandomController",
    "sb3": "fishmj.controllers.sb3:SB3Controller",
    "selector": "fishmj.controllers.selector:SelectorController",
    "zero": "fishmj.controllers.reference:ZeroController",
}


def make_controller(name: str, role: Role = "follower", **kwargs) -> Controller:
    """Build the controller called ``name`` (registered, or an entry point) for ``role``;
    ``kwargs`` go to its constructor (or factory)."""
    if name not in CONTROLLERS:
        if entrypoints.is_entry_point(name):
            return entry.build(name, role, kwargs)
        raise InputError(
            f"controller {name!r}: expected one of {', '.join(CONTROLLERS)} or {entrypoints.FORM}"
        )
    module, cls = CONTROLLERS[name].split(":")
    factory = getattr(importlib.import_module(module), cls)
    try:
        inspect.signature(factory).bind(role=role, **kwargs)
    except TypeError as exc:
        raise InputError(f"controller {name!r}: {exc}") from None
    return factory(role=role, **kwargs)


@dataclass(frozen=True)
class Option:
    """One ``+NAME[=VALUE]``: its type (bool, int, float, or str for one of ``choices``, the
    first the bare option's, ``off`` always one), the constructor argument it sets, and, when
    the argument is not the value itself, ``resolve(value, role, policy_dir)``."""

    type: type
    argument: str
    help: str
    resolve: Callable[[Any, Role, Path | None], Any] | None = None
    choices: tuple[str, ...] = ()


def np_policy(n: int, role: Role, policy_dir: Path | None) -> Path:
    """The policy trained with N_p = ``n`` for ``role``: ``{role}_np{n}.npz`` of ``policy_dir``
    (None: the shipped policies); a follower without its own file uses the leader's (an N_p
    study trains leaders only), which then swims with the leader's 0-6 N thrust range."""
    from fishmj.controllers.pddpg import POLICY_DIR  # late: the PDDPG module loads slowly

    folder = policy_dir or POLICY_DIR
    own = folder / f"{role}_np{n}.npz"
    return own if own.is_file() else folder / f"leader_np{n}.npz"


def paper_policy(on: bool, role: Role, policy_dir: Path | None) -> Path:
    """With ``on``, the shipped pair with the paper-faithful follower: ``follower_np5_paper.npz``
    for a follower, ``leader_np5.npz`` for the leader, of ``policy_dir`` (None: the shipped
    folder); off, the role's N_p = 5 policy there."""
    from fishmj.controllers.pddpg import POLICY_DIR  # late: the PDDPG module loads slowly

    paper = "_paper" if on and role == "follower" else ""
    return (policy_dir or POLICY_DIR) / f"{role}_np5{paper}.npz"


def heading_weight(weight: float, role: Role, policy_dir: Path | None) -> tuple[float, ...]:
    """NMPC's Q (eq 15) with ``weight`` on the heading error in place of the paper's."""
    from fishmj.controllers.nmpc import Q  # late: CasADi loads slowly

    return (Q[0], Q[1], weight)


ADAPT_WORDS = {
    "current": "the model steps in the water current estimated online",
    "full": "the current and its inertias scaled by an online estimate",
    "off": "the paper's fixed model",
}


def adapt_option(default: str) -> Option:
    """``+adapt`` of a controller whose default (and bare ``+adapt``) is ``default``."""
    order = (default, *(w for w in ADAPT_WORDS if w not in (default, "off")), "off")
    words = [f"{ADAPT_WORDS[default]} (the default)"] + [
        f"{w}: {ADAPT_WORDS[w]}" for w in order[1:]
    ]
    return Option(str, "adapt", "; ".join(words), choices=order)


POLICY_FILES = ("pddpg", "sb3")  # controllers taking ``:POLICY_FILE`` (their ``policy``)
OPTIONS: dict[str, dict[str, Option]] = {
    "pddpg": {
        "np": Option(
            int, "policy", "{role}_npN.npz of --policies or the shipped folder", np_policy
        ),
        "predict": Option(
            bool, "predict_at_test", "Sec. 3.1.4's test-time prediction, on by default"
        ),
        "paper": Option(
            bool,
            "policy",
            "followers act with the paper-faithful follower_np5_paper.npz (the leader with "
            "leader_np5.npz) of --policies or the shipped folder",
            paper_policy,
        ),
        "lead": Option(float, "distance_lead", "the distance lead in control periods"),
        "adapt": adapt_option("full"),
    },
    "random": {"seed": Option(int, "seed", "the draws' seed (default: the episode's)")},
    "nmpc": {
        "adapt": adapt_option("current"),
        "standoff": Option(
            float,
            "standoff",
            "a follower keeps station this many metres short of its target on the line of "
            "sight (default 0.2; the leader steers onto its waypoints)",
        ),
        "heading": Option(
            float, "Q", "Q's weight on the heading error (paper: 0.2)", heading_weight
        ),
        "crab": Option(
            bool,
            "crab",
            "a follower's standoff turned by the crab angle of the estimated current (on by "
            "default with +adapt)",
        ),
    },
}


@dataclass(frozen=True)
class Spec:
    """A parsed controller spec; ``str(spec)`` is its canonical text (options in registry
    order, integral numbers without a decimal point)."""

    name: str
    policy: str | None = None
    options: dict[str, Value] = field(default_factory=dict)

    def __str__(self) -> str:
        text = self.name + (f":{self.policy}" if self.policy else "")
        if self.is_entry_point:
            return text + "".join(_format_free(k, v) for k, v in self.options.items())
        for key, opt in OPTIONS.get(self.name, {}).items():
            if key in self.options:
                text += _format(opt, key, self.options[key])
        return text

    @property
    def is_entry_point(self) -> bool:
        """Whether NAME is a user's ``FILE.py:ATTR`` / ``MODULE:ATTR``."""
        return self.name not in CONTROLLERS

    @property
    def reads_policy_folder(self) -> bool:
        """Whether an option is resolved against the policy folder (``np``, ``paper``)."""
        known = OPTIONS.get(self.name, {})
        return any(known[k].argument == "policy" for k in self.options if k in known)

    def kwargs(self, role: Role, policy_dir: Path | None = None) -> dict[str, Any]:
        """The constructor arguments the spec sets for a fish of ``role``; ``policy_dir`` is
        the folder that options such as ``np`` read (None: the shipped policies)."""
        if self.is_entry_point:
            return dict(self.options)
        out: dict[str, Any] = {"policy": self.policy} if self.policy else {}
        for key, value in self.options.items():
            opt = OPTIONS[self.name][key]
            out[opt.argument] = opt.resolve(value, role, policy_dir) if opt.resolve else value
        return out

    def build(self, role: Role = "follower", policy_dir: Path | None = None, **kw) -> Controller:
        """The controller for a fish of ``role``; ``kw`` are further constructor arguments."""
        return make_controller(self.name, role=role, **self.kwargs(role, policy_dir), **kw)


def parse_spec(text: str, option: str = "controller") -> Spec:
    """The :class:`Spec` of ``text``, else InputError naming ``option`` and ``text``."""

    def fail(why: str) -> InputError:
        return InputError(f"{option} {text!r}: {why}")

    head, *items = str(text).strip().split("+")
    name, colon, policy = head.partition(":")
    if name not in CONTROLLERS:
        if entrypoints.is_entry_point(head):
            return Spec(head, None, _free_options(items, fail))
        names = ", ".join(CONTROLLERS)
        raise fail(f"expected {GRAMMAR}, NAME one of {names} or {entrypoints.FORM}")
    if colon and name not in POLICY_FILES:
        raise fail(f"{name} takes no policy file")
    if colon and not policy:
        raise fail("no policy file after ':'")
    known = OPTIONS.get(name, {})
    options: dict[str, Value] = {}
    for item in items:
        key, eq, value = item.partition("=")
        if not key:
            raise fail("an empty option (expected +OPTION[=VALUE])")
        if key not in known:
            offer = f"its options: {', '.join(known)}" if known else "it takes none"
            raise fail(f"{name} has no option {key!r} ({offer})")
        if key in options:
            raise fail(f"option {key!r} given twice")
        options[key] = _value(known[key], value if eq else None, f"+{key}", fail)
    setters = [k for k in options if known[k].argument == "policy"]
    if (setters and colon) or len(setters) > 1:
        raise fail("the policy is named twice (a policy file and an option, or two options)")
    return Spec(name, policy or None, options)


def _free_options(items: list[str], fail) -> dict[str, Value]:
    """An entry point's ``+key[=value]`` options: keys are identifiers, a bare key is True,
    values are read as the command line reads them (on/off, numbers, text)."""
    options: dict[str, Value] = {}
    for item in items:
        key, eq, value = item.partition("=")
        if not key.isidentifier() or key == "role":
            raise fail(f"option {key!r}: expected +KEY[=VALUE], KEY a Python name other than role")
        if key in options:
            raise fail(f"option {key!r} given twice")
        options[key] = parse_value(value) if eq else True
    return options


def _format_free(key: str, value: Value) -> str:
    if value is True:
        return f"+{key}"
    if isinstance(value, bool):
        return f"+{key}=off"
    if isinstance(value, tuple):
        return f"+{key}={','.join(map(str, value))}"
    return f"+{key}={value}"


def _value(opt: Option, text: str | None, label: str, fail) -> Value:
    """``text`` as ``opt``'s type (None: no ``=VALUE``)."""
    if opt.choices:
        value = True if text is None else parse_value(text)
        if isinstance(value, bool):
            value = opt.choices[0] if value else "off"
        if value not in opt.choices:
            raise fail(f"{label} expects {' or '.join(opt.choices)}")
        return value
    if opt.type is bool:
        value = True if text is None else parse_value(text)
        if not isinstance(value, bool):
            raise fail(f"{label} expects on or off")
        return value
    if text is None:
        raise fail(f"{label} needs a value ({label}{_placeholder(opt)})")
    value = parse_value(text)
    ok = isinstance(value, (int, float)) and not isinstance(value, bool)
    ok = ok and math.isfinite(value) and value >= 0
    if opt.type is int and not (ok and float(value).is_integer()):
        raise fail(f"{label} expects an integer >= 0")
    if not ok:
        raise fail(f"{label} expects a finite number >= 0")
    return opt.type(value)


def _format(opt: Option, key: str, value: Value) -> str:
    if opt.choices:
        return f"+{key}" if value == opt.choices[0] else f"+{key}={value}"
    if isinstance(value, bool):
        return f"+{key}" if value else f"+{key}=off"
    return f"+{key}={int(value) if float(value).is_integer() else value!r}"


def grammar() -> str:
    """The grammar and every controller's options, for command-line help."""
    rows = [
        f"{name}: " + ", ".join(f"+{k}{_placeholder(o)} ({o.help})" for k, o in opts.items())
        for name, opts in OPTIONS.items()
    ]
    return (
        f"{GRAMMAR}, NAME one of {', '.join(CONTROLLERS)} or a user's {entrypoints.FORM} "
        "(called as NAME(role=..., **options)); " + "; ".join(rows)
    )


def _placeholder(opt: Option) -> str:
    if opt.choices:
        return f"[={'|'.join(opt.choices)}]"
    return {bool: "[=on|off]", int: "=N", float: "=K"}[opt.type]


def controller_from_spec(
    spec: str | Spec, role: Role = "follower", policy_dir: Path | None = None
) -> Controller:
    """The controller ``spec`` names, for a fish of ``role`` (see :class:`Spec`)."""
    return (spec if isinstance(spec, Spec) else parse_spec(spec)).build(role, policy_dir)
