"""The package's structure, printed: rooms (sub-packages), floors (tests/test_layers.py's layers),
the import arrows between floors, upward arrows and import circles; and, for named plant
arguments, the fishmj modules a ``fishmj run`` passes each through on its way to MuJoCo.

    python scripts/structure.py                      # this checkout's fishmj
    python scripts/structure.py --json               # the same as one JSON line

A module "passes" an argument when one of its functions is called with it: as a parameter of
that name, in a dict under that key, or as a field of a dataclass (sys.setprofile over one short
episode; its JSON output counts too). Run it from a checkout's folder with that checkout's Python
(another checkout's to compare: ``cd OTHER && .venv/bin/python /path/to/scripts/structure.py``).
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import importlib.util
import io
import json
import sys
from collections import Counter
from pathlib import Path

TESTS = Path("tests")  # of the checkout this runs from
TRACED = ("mass_scale", "tau_s", "noise_std")  # plant arguments that end in MjModel / MjData
RUN = ["run", "school/square", "--controller", "los", "--plant", "mujoco"]
RUN += ["--task-arg", "time_limit=0.3", "--json"]


def layers_module():
    """tests/test_layers.py, the source of the floors and the import graph."""
    spec = importlib.util.spec_from_file_location("fishmj_layers", TESTS / "test_layers.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def circles(t) -> list[list[str]]:
    """The checkout's import circles (an older test_layers.py only asserts there are none)."""
    if hasattr(t, "import_cycles"):
        return t.import_cycles(t.GRAPH)
    try:
        t.test_no_import_cycles()
    except AssertionError as exc:
        return [str(exc).splitlines()]
    return []


def structure() -> dict:
    """Rooms, floors, arrows between floors, upward arrows and circles."""
    t = layers_module()
    lines = {m: len(p.read_text().splitlines()) for m, p in t.MODULES.items()}
    rooms: dict[str, dict] = {}
    for m, n in lines.items():
        parts = m.split(".")
        path = t.MODULES[m]
        room = ".".join(parts[:2]) if path.name == "__init__.py" or len(parts) > 2 else "fishmj"
        r = rooms.setdefault(room, {"modules": 0, "lines": 0, "largest": ("", 0)})
        r["modules"] += 1
        r["lines"] += n
        r["largest"] = max(r["largest"], (m, n), key=lambda x: x[1])
    floors = {name: {"modules": sum(t.layer(m) == name for m in t.MODULES)} for name in t.ORDER}
    arrows = Counter(
        (t.layer(m), t.layer(d))
        for m, deps in t.GRAPH.items()
        for d in deps
        if t.layer(m) != t.layer(d)
    )
    upward = [
        f"{m} -> {d}"
        for m, deps in t.GRAPH.items()
        for d in deps
        if t.ORDER.index(t.layer(d)) > t.ORDER.index(t.layer(m))
    ]
    return {
        "modules": len(lines),
        "lines": sum(lines.values()),
        "over_400_lines": sorted(m for m, n in lines.items() if n > 400),
        "largest_module": max(lines.items(), key=lambda x: x[1]),
        "rooms": rooms,
        "floors": floors,
        "arrows_between_floors": {f"{a} -> {b}": n for (a, b), n in sorted(arrows.items())},
        "upward_arrows": upward,
        "circles": circles(t),
    }


def _carries(value, name: str) -> bool:
    if isinstance(value, dict):
        return name in value
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return name in {f.name for f in dataclasses.fields(value)}
    return False


def trace(names: tuple[str, ...] = TRACED) -> dict[str, dict[str, list[str]]]:
    """For each plant argument in ``names``, the fishmj modules whose functions are called
    with it during one short ``fishmj run`` that sets all of them, how many such calls, and the
    functions among them that check or parse it (``check*``, ``parse*``, ``*_arguments``)."""
    from fishmj.cli import main

    seen: dict[str, set[str]] = {n: set() for n in names}
    checks: dict[str, set[str]] = {n: set() for n in names}
    calls: Counter = Counter()

    def profile(frame, event, _arg):
        if event != "call":
            return
        module = frame.f_globals.get("__name__", "")
        if not module.startswith("fishmj"):
            return
        local = frame.f_locals
        for n in names:
            if n in local or any(_carries(v, n) for v in local.values()):
                seen[n].add(module)
                calls[n] += 1
                code = frame.f_code.co_name
                if code.lstrip("_").startswith(("check", "parse")) or code.endswith("_arguments"):
                    checks[n].add(f"{module}.{code}")

    values = {"mass_scale": "1.1", "tau_s": "0.05", "noise_std": "0.001"}
    argv = [*RUN, *(a for n in names for a in ("--plant-arg", f"{n}={values[n]}"))]
    sys.setprofile(profile)
    try:
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            main(argv)
    finally:
        sys.setprofile(None)
    return {
        n: {"modules": sorted(seen[n]), "calls": calls[n], "checked_by": sorted(checks[n])}
        for n in names
    }


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--json", action="store_true", help="one JSON line instead of the text")
    args = p.parse_args()
    s = structure() | {"traced": trace()}
    if args.json:
        print(json.dumps(s))
        return 0
    print(f"{s['modules']} modules, {s['lines']} lines; largest {s['largest_module']}")
    print(f"modules over 400 lines: {s['over_400_lines'] or 'none'}")
    print("rooms:")
    for room, r in sorted(s["rooms"].items()):
        print(
            f"  {room:<22} {r['modules']:>3} modules {r['lines']:>6} lines  largest {r['largest']}"
        )
    print(
        "floors (bottom first):", ", ".join(f"{f} {v['modules']}" for f, v in s["floors"].items())
    )
    print("arrows between floors:")
    for edge, n in s["arrows_between_floors"].items():
        print(f"  {edge:<24} {n}")
    print(f"upward arrows: {len(s['upward_arrows'])}; circles: {len(s['circles'])}")
    for name, t in s["traced"].items():
        print(f"{name}: {len(t['modules'])} modules, {t['calls']} calls: {', '.join(t['modules'])}")
        print(f"  checked by {len(t['checked_by'])}: {', '.join(t['checked_by'])}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
