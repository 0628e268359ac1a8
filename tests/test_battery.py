"""Issue 29's battery, replayed through the real CLI and grouped by kind: runs keep what they
had (no output onto an input, no earlier run replaced, no torn log resumed), caches are keyed on
the files they read, ``--json`` is strict JSON, and no input hangs. Each case answers in
well under 10 s."""

from __future__ import annotations

import ast
import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import torch

import fishmj.cli
from fishmj import run_episode, suite
from fishmj.cli import main
from fishmj.cli.common import print_json
from fishmj.controllers import make_controller
from fishmj.controllers.pddpg.policy import save_policy
from fishmj.errors import InputError
from fishmj.files import atomic_write_text
from fishmj.studies import cells
from fishmj.suite.layouts import layout_path

TINY_TRAIN = [
    *("train", "--plant", "analytic", "--episodes", "2", "--learning-starts", "5"),
    *("--batch-size", "4", "--task-arg", "time_limit=0.5", "--no-progress"),
]
TINY_EVAL = [
    *("eval", "--tasks", "fish/cruise", "--plant", "analytic", "--seeds", "2"),
    *("--jobs", "1", "--reps", "100", "--json"),
]


def _strict(line: str) -> dict:
    """``line`` parsed by a strict parser: NaN, Infinity and -Infinity are refused."""

    def refuse(name: str):
        raise ValueError(f"not strict JSON: {name}")

    return json.loads(line, parse_constant=refuse)


def _cli(capsys, argv: list[str]) -> tuple[int, list[str], list[str]]:
    """Exit status, stdout lines and stderr lines of ``fishmj ARGV``."""
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out.strip().splitlines(), err.strip().splitlines()


def _refused(capsys, argv: list[str], *needles: str) -> str:
    """The one stderr line of ``argv``, which must exit 2 and name every needle."""
    code, _, err = _cli(capsys, argv)
    assert code == 2 and len(err) == 1, err
    assert all(n in err[0] for n in needles), err[0]
    return err[0]


def _policy(path: Path, role: str, seed: int) -> None:
    """An untrained N_p = 3 policy of ``role`` (the format ``fishmj train`` writes)."""
    gen = torch.Generator().manual_seed(seed)
    layers = [torch.randn(2, 8, generator=gen), torch.zeros(8)]
    layers += [torch.randn(8, 2, generator=gen), torch.zeros(2)]
    meta = {"role": role, "n_p": 3, "thrust_half_range": 3.0 if role == "leader" else 4.0}
    meta |= {"moment_limit": 6.0, "d_max": 6.0, "yaw_rate_threshold_deg_s": 30.0}
    save_policy(path, layers, meta)


# ----- runs keep what they had -----------------------------------------------------------
def test_simulate_out_onto_its_actions_is_refused(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    actions = tmp_path / "a.csv"
    actions.write_text("tau_u,tau_r\n1,0\n")
    _refused(capsys, ["simulate", "--actions", "a.csv", "--out", "./a.csv"], "--out", "--actions")
    assert actions.read_text() == "tau_u,tau_r\n1,0\n"


def test_train_onto_an_earlier_run_is_refused_unless_forced(tmp_path, capsys):
    out = tmp_path / "run"
    assert _cli(capsys, [*TINY_TRAIN, "--out", out])[0] == 0
    log = (out / "log.csv").read_text()
    _refused(capsys, [*TINY_TRAIN, "--seed", "1", "--out", out], "--out", "--resume", "--force")
    assert (out / "log.csv").read_text() == log
    _refused(capsys, [*TINY_TRAIN, "--out", out, "--force", "--resume"], "--force", "--resume")
    assert _cli(capsys, [*TINY_TRAIN, "--seed", "1", "--out", out, "--force"])[0] == 0
    assert json.loads((out / "config.json").read_text())["seeds"] == [1]
    assert not (out / "policy_s0_np5.npz").exists() and (out / "policy_s1_np5.npz").exists()


def test_resume_refuses_flags_that_contradict_the_saved_config(tmp_path, capsys):
    out = tmp_path / "run"
    assert _cli(capsys, [*TINY_TRAIN, "--out", out])[0] == 0
    resume = ["train", "--resume", "--out", out, "--no-progress"]
    line = _refused(
        capsys,
        [*resume, "--plant", "mujoco", "--role", "follower", "--lr", "1e-3"],
        "--plant mujoco",
        "--role follower",
        "--lr 0.001",
        "plant=analytic",
    )
    assert "--episodes" not in line
    # the saved values themselves, and a longer run, are no contradiction
    assert _cli(capsys, [*resume, "--plant", "analytic", "--episodes", "3"])[0] == 0


def test_resume_of_a_run_killed_before_its_first_checkpoint(tmp_path, capsys):
    """What SIGKILL right after episode 0 leaves (config.json, a log row, the last one torn, an
    empty checkpoint.tmp) resumes into the run an uninterrupted one gives."""
    full, cut = tmp_path / "full", tmp_path / "cut"
    assert _cli(capsys, [*TINY_TRAIN, "--out", full])[0] == 0
    cut.mkdir()
    (cut / "config.json").write_text((full / "config.json").read_text())
    lines = (full / "log.csv").read_text().splitlines(keepends=True)
    (cut / "log.csv").write_text(lines[0] + lines[1] + lines[2][:9])
    (cut / "checkpoint.tmp").write_bytes(b"")
    code, _, err = _cli(capsys, ["train", "--resume", "--out", cut, "--no-progress"])
    assert code == 0 and any("no checkpoint yet" in e for e in err)
    assert (cut / "log.csv").read_text() == (full / "log.csv").read_text()


def test_eval_resumes_past_a_torn_last_record(tmp_path, capsys):
    argv = [*TINY_EVAL, "--controllers", "los", "--out", tmp_path]
    code, out, _ = _cli(capsys, argv)
    assert code == 0
    first = _strict(out[-1])
    path = tmp_path / "cells.jsonl"
    lines = path.read_text().splitlines(keepends=True)
    path.write_text(lines[0] + lines[1][: len(lines[1]) // 2])  # killed while writing cell 2
    code, out, _ = _cli(capsys, argv)
    assert code == 0
    again = path.read_text().splitlines()
    assert len(again) == 2 and all(_strict(line)["result"] for line in again)
    assert [c["score"] for c in _strict(out[-1])["cells"]] == [c["score"] for c in first["cells"]]


def test_an_atomic_write_that_fails_keeps_the_old_file(tmp_path):
    path = tmp_path / "report.json"
    atomic_write_text(path, "old")
    with pytest.raises(TypeError):
        atomic_write_text(path, None)  # type: ignore[arg-type]
    assert path.read_text() == "old" and [p.name for p in tmp_path.iterdir()] == [path.name]


# ----- caches keyed on what they depend on -----------------------------------------------
def test_a_replaced_policy_reruns_its_cells(tmp_path, capsys, short_cells):
    policies = tmp_path / "policies"
    policies.mkdir()
    for role in ("leader", "follower"):
        _policy(policies / f"{role}_np3.npz", role, seed=0)
    argv = [*TINY_EVAL, "--controllers", "pddpg+np=3", "--policies", policies]
    argv += ["--seeds", "1", "--out", tmp_path / "eval"]
    code, out, _ = _cli(capsys, argv)
    before = _strict(out[-1])["cells"][0]
    _policy(policies / "leader_np3.npz", "leader", seed=1)
    code, out, _ = _cli(capsys, argv)
    after = _strict(out[-1])["cells"][0]
    assert code == 0 and after["key"] != before["key"]
    assert after["score"] != before["score"]
    assert len((tmp_path / "eval" / "cells.jsonl").read_text().splitlines()) == 2


def test_a_cell_key_covers_the_fishmj_version_and_the_layout_file(monkeypatch):
    cell = cells.make_cell("school/square", "los", "analytic", {}, 0, 20.0)
    assert any(Path(p).name == "square.json" for p in cell["inputs"]["files"])
    monkeypatch.setattr(cells, "__version__", "0.0.0-other")
    assert cells.make_cell("school/square", "los", "analytic", {}, 0, 20.0) != cell


# ----- strict JSON -----------------------------------------------------------------------
def test_print_json_writes_null_for_nan_and_infinity(capsys):
    print_json({"a": float("nan"), "b": [np.float32("inf"), -np.inf], "c": np.arange(2)})
    assert _strict(capsys.readouterr().out) == {"a": None, "b": [None, None], "c": [0, 1]}


@pytest.mark.parametrize(
    "argv",
    [
        ["run", "fish/circle", "--plant", "analytic", "--task-arg", "time_limit=5", "--json"],
        ["check", "los", "--plant", "analytic", "--episodes", "1", "--circle-steps", "30"]
        + ["--json"],
        ["sysid", "analytic", "--json"],
        [*TINY_TRAIN[:-1], "--json", "--no-progress", "--out", "{tmp}"],
    ],
    ids=["run-circle-short", "check-short-circle", "sysid", "train"],
)
def test_json_output_is_strict(tmp_path, capsys, argv):
    code, out, _ = _cli(capsys, [a.replace("{tmp}", str(tmp_path)) for a in argv])
    assert code == 0
    result = _strict(out[-1])
    if argv[0] == "run":
        assert result["steady_distance_m"] is None and "10 s" in result["steady_distance_note"]


def test_every_json_command_prints_through_print_json():
    """The one strict encoder covers every command: no CLI module writes JSON any other way."""
    for path in Path(fishmj.cli.__file__).parent.glob("*.py"):
        if path.name == "common.py":
            continue
        tree = ast.parse(path.read_text())
        calls = {
            f"{n.func.value.id}.{n.func.attr}"
            for n in ast.walk(tree)
            if isinstance(n, ast.Call)
            and isinstance(n.func, ast.Attribute)
            and isinstance(n.func.value, ast.Name)
        }
        assert not calls & {"json.dumps", "json.dump"}, path.name


# ----- no hangs --------------------------------------------------------------------------
@pytest.mark.parametrize(
    "argv, needle",
    [
        (["run", "fish/cruise", "--plant", "analytic", "--task-arg", "min_distance=100"], None),
        (
            ["train", "--plant", "analytic", "--task-arg", "min_distance=100", "--out", "{tmp}"],
            None,
        ),
        (["train", "--plant", "analytic", "--lr", "nan", "--out", "{tmp}"], "lr"),
        (["train", "--plant", "analytic", "--gamma", "nan", "--out", "{tmp}"], "gamma"),
        (["run", "school/square", "--plant", "analytic", "--task-arg", "layout={layout}"], None),
    ],
    ids=[
        "run-min-distance",
        "train-min-distance",
        "train-lr-nan",
        "train-gamma-nan",
        "layout-1000",
    ],
)
def test_impossible_or_endless_input_is_an_error(tmp_path, capsys, argv, needle):
    layout = json.loads(layout_path("square").read_text())
    layout["followers"] = [{"d_f": 0.5, "phi_f_deg": 180.0}] * 1000
    (tmp_path / "big.json").write_text(json.dumps(layout))
    argv = [a.format(tmp=tmp_path / "out", layout=tmp_path / "big.json") for a in argv]
    default = "followers" if "layout" in argv[-1] else "min_distance"
    _refused(capsys, argv, needle or default)


# ----- task and plant arguments, typed by their signatures -------------------------------
RUN = ["run", "--plant", "analytic", "--task-arg", "time_limit=1"]


@pytest.mark.parametrize(
    "task, options, needle",
    [
        ("fish/circle", ["--task-arg", "center=abc"], "center="),
        ("fish/circle", ["--task-arg", "center=1,2,3"], "center="),
        ("fish/circle", ["--task-arg", "start_jitter=0.1"], "start_jitter="),
        ("fish/circle", ["--task-arg", "radius=1e9"], "radius"),
        ("fish/cruise", ["--task-arg", "terminate_on_success=maybe"], "terminate_on_success="),
        ("school/square", ["--task-arg", "layout=5"], "layout="),
        ("school/square", ["--task-arg", "n_followers=abc"], "n_followers="),
        ("school/square", ["--followers", ""], "--followers"),
        ("fish/circle", ["--plant-arg", "substeps=1.7"], "substeps="),
        ("fish/circle", ["--plant", "mujoco", "--plant-arg", "noise_std=abc"], "noise_std="),
        ("fish/circle", ["--plant", "mujoco", "--plant-arg", "seed=-1"], "seed"),
        ("fish/circle", ["--plant", "mujoco", "--plant-arg", "mass_scale=abc"], "mass_scale="),
        ("fish/circle", ["--plant", "mujoco", "--plant-arg", "current=1"], "current="),
        ("fish/circle", ["--plant", "mujoco", "--plant-arg", "tail_phase=abc"], "tail_phase="),
        ("fish/circle", ["--plant", "mujoco", "--plant-arg", "dt=0.03"], "dt="),
        ("fish/cruise", ["--plant", "mujoco", "--plant-arg", "mass_scale=1e-9"], "mass_scale="),
    ],
    ids=lambda v: v if isinstance(v, str) and "/" not in v else None,
)
def test_untyped_task_and_plant_arguments_name_their_key(capsys, task, options, needle):
    _refused(capsys, [RUN[0], task, *RUN[1:], *options], needle)


# ---- the Python API and files -----------------------------------------------------------
@pytest.mark.parametrize(
    "kwargs, needle",
    [
        ({"task_kwargs": {"random": -1}}, "random=-1"),
        ({"task_kwargs": {"random": 1.5}}, "random=1.5"),
        ({"environment_kwargs": {"foo": 1}}, "environment_kwargs 'foo'"),
    ],
)
def test_suite_load_names_the_bad_argument(kwargs, needle):
    from fishmj import suite

    with pytest.raises(InputError, match=needle):
        suite.load("fish", "cruise", **kwargs)


def test_gymnasium_view_refuses_a_bad_flag_and_a_step_after_the_end():
    from fishmj import gym

    with pytest.raises(InputError, match="flat="):
        gym.make("fish/cruise", plant="analytic", flat="no")
    env = gym.make("fish/cruise", plant="analytic", time_limit=0.2)
    env.reset(seed=0)
    while not any(env.step(np.zeros(2, np.float32))[2:4]):
        pass
    with pytest.raises(InputError, match="reset"):
        env.step(np.zeros(2, np.float32))


def test_train_refuses_empty_hidden_layers(tmp_path, capsys):
    _refused(capsys, ["train", "--hidden", "0,0", "--out", str(tmp_path / "r")], "hidden=")


def test_a_csv_with_a_byte_order_mark_is_read(tmp_path, capsys):
    path = tmp_path / "a.csv"
    path.write_bytes(b"\xef\xbb\xbftau_u,tau_r\n1,0\n2,0\n")
    code, out, _ = _cli(capsys, ["simulate", "--actions", str(path)])
    assert code == 0 and len(out) == 4  # header, the start and one row per action


# ---- clean shutdown ----------------------------------------------------------------------
def _children(pid: int) -> list[int]:
    """Processes whose parent is ``pid`` (from /proc)."""
    out = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            out.append(int(stat.parent.name))
    return out


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="reads /proc")
def test_sigterm_stops_every_worker_and_the_rerun_finishes(tmp_path):
    """SIGTERM to a parallel study: its workers end with it, one stderr line says how to go
    on, every record it kept parses, and the same command then finishes the grid."""
    out = tmp_path / "eval"
    argv = [str(Path(sys.executable).parent / "fishmj"), "eval", "--tasks", "fish/cruise"]
    argv += ["--controllers", "los", "--seeds", "8", "--jobs", "2", "--out", str(out)]
    proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    log = out / "cells.jsonl"
    deadline = time.monotonic() + 30
    while proc.poll() is None and time.monotonic() < deadline:
        if log.is_file() and log.read_text().count("\n") >= 1 and _children(proc.pid):
            break
        time.sleep(0.05)
    workers = _children(proc.pid)
    proc.send_signal(signal.SIGTERM)
    err = proc.communicate(timeout=20)[1].strip().splitlines()
    if proc.returncode == 0:
        pytest.skip("the grid finished before the signal")
    assert proc.returncode == 130 and "interrupted" in err[-1] and "Traceback" not in "".join(err)
    gone = time.monotonic() + 3  # the workers and multiprocessing's resource tracker
    while [w for w in workers if Path(f"/proc/{w}").exists()] and time.monotonic() < gone:
        time.sleep(0.05)
    assert len(workers) >= 2 and not [w for w in workers if Path(f"/proc/{w}").exists()]
    assert all(json.loads(line) for line in log.read_text().splitlines())
    assert main([*argv[1:-4], "--jobs", "1", "--out", str(out)]) == 0  # the rest, in-process
    assert len(log.read_text().splitlines()) == 8


def test_a_full_disk_is_one_line(tmp_path, capsys, monkeypatch):
    """An operating-system error while writing (here: no space left) is one stderr line."""
    import errno

    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device", str(tmp_path / "s.csv"))

    monkeypatch.setattr("fishmj.cli.simulate.write_csv", full)
    path = tmp_path / "a.csv"
    path.write_text("tau_u,tau_r\n1,0\n")
    code, _, err = _cli(capsys, ["simulate", "--actions", str(path), "--out", tmp_path / "s.csv"])
    assert code == 1 and len(err) == 1 and "No space left" in err[0] and "s.csv" in err[0]


def test_sysid_refuses_a_model_it_cannot_excite(tmp_path, capsys, monkeypatch):
    """A fish MJCF with a near-singular yaw inertia goes unstable under the excitation: one
    line naming the file, not MuJoCo's warning and a fit with m33 ~ 1e10."""
    from fishmj.mjcf import MODELS_DIR

    text = (MODELS_DIR / "fish.xml").read_text()
    path = tmp_path / "singular.xml"
    path.write_text(text.replace('diaginertia="1.6 1.6 3.029"', 'diaginertia="1.6 1.6 1e-9"'))
    monkeypatch.chdir(tmp_path)  # MuJoCo writes MUJOCO_LOG.TXT where it warns
    code, _, err = _cli(capsys, ["sysid", str(path)])  # (a first line warns: no fluid medium)
    assert code == 2 and "singular.xml" in err[-1] and "cannot be excited" in err[-1]
    assert not any("Traceback" in line for line in err)


def test_a_circles_switch_distance_is_named_as_written(capsys):
    _refused(capsys, ["run", "fish/circle", "--task-arg", "switch_distance=-1"], "switch_distance=")


# ----- issue 40: school/random sized from the episode it runs ----------------------------
RANDOM_RUN = ["run", "school/random", "--plant", "analytic", "--task-arg", "time_limit=0.5"]


def test_school_random_is_sized_from_each_episode(capsys):
    code, out, _ = _cli(capsys, [*RANDOM_RUN, "--seed", "3", "--json"])
    assert code == 0 and len(_strict(out[-1])["controllers"]) == 5  # seed 3: 4 followers
    code, out, err = _cli(capsys, [*RANDOM_RUN, "--episodes", "3", "--json"])
    assert code == 0 and _strict(out[-1])["episodes"] == 3 and len(err) == 3
    followers = ["--followers", "los,los,random,los"]
    code, out, _ = _cli(capsys, [*RANDOM_RUN, "--seed", "3", *followers, "--json"])
    assert code == 0 and _strict(out[-1])["controllers"] == ["los", "los", "los", "random", "los"]
    argv = [*RANDOM_RUN, "--seed", "1", "--followers", "los,los"]
    _refused(capsys, argv, "--followers", "1 followers", "seed 1")


def test_school_random_runs_in_eval(tmp_path, capsys, short_cells):
    argv = [*TINY_EVAL, "--tasks", "school/random", "--controllers", "los", "--out", tmp_path]
    code, out, _ = _cli(capsys, argv)
    assert code == 0 and _strict(out[-1])["n_errors"] == 0  # seeds 0, 1: 2 and 1 followers


def test_a_scripted_leader_is_recorded(capsys):
    argv = ["run", "school/mission", "--plant", "analytic", "--task-arg", "time_limit=0.5"]
    code, out, _ = _cli(capsys, [*argv, "--controller", "los", "--json"])
    assert code == 0 and _strict(out[-1])["scripted_leader"] == "los"


def test_a_random_layout_row_runs_its_own_seed(capsys):
    from fishmj.studies import follower_table as study

    assert study.layout_rows(["random:5", "random", "square"], [0, 1]) == [
        ("random:5", [5]),
        ("random:0", [0]),
        ("random:1", [1]),
        ("square", [0, 1]),
    ]
    _refused(capsys, ["follower-table", "--layouts", "random:x"], "--layouts random:x")


# ----- issue 40: a file is complete or absent, its errors name the user's path -------------
def test_an_interrupted_atomic_write_keeps_the_old_file(tmp_path):
    from fishmj.files import atomic_path

    path = tmp_path / "video.gif"
    path.write_bytes(b"old")
    with pytest.raises(KeyboardInterrupt), atomic_path(path) as tmp:
        assert tmp.parent == tmp_path and tmp.suffix == ".gif"
        tmp.write_bytes(b"half")
        raise KeyboardInterrupt
    assert path.read_bytes() == b"old" and [p.name for p in tmp_path.iterdir()] == [path.name]
    path.chmod(0o640)
    with atomic_path(path) as tmp:
        tmp.write_bytes(b"new")
    assert path.read_bytes() == b"new" and path.stat().st_mode & 0o777 == 0o640  # kept


@pytest.mark.skipif(not Path("/dev/full").is_char_device(), reason="needs /dev/full")
def test_a_write_to_a_full_disk_names_the_path_and_keeps_the_device(tmp_path, capsys):
    actions = tmp_path / "a.csv"
    actions.write_text("tau_u,tau_r\n1,0\n")
    code, _, err = _cli(capsys, ["simulate", "--actions", actions, "--out", "/dev/full"])
    assert code == 1 and err == ["fishmj simulate: error: /dev/full: No space left on device"]
    assert Path("/dev/full").is_char_device()  # written in place, never replaced


def test_a_read_only_folder_names_the_path_not_a_temporary_file(tmp_path, capsys):
    actions = tmp_path / "a.csv"
    actions.write_text("tau_u,tau_r\n1,0\n")
    target = Path("/sys/fishmj.csv")  # sysfs takes no new file, even from root
    if not Path("/sys/kernel").is_dir():
        pytest.skip("needs Linux's /sys")
    code, _, err = _cli(capsys, ["simulate", "--actions", actions, "--out", target])
    assert code == 1 and len(err) == 1 and err[0].startswith(f"fishmj simulate: error: {target}:")


# ----- issue 40: a study never reports a failed or substituted run as a result -------------
REFUSED_40 = [
    ([*TINY_TRAIN, "--task-arg", "randomise=mass_scale=1:1,mass_scale=2:2"], ["given twice"]),
    ([*TINY_TRAIN, "--task-arg", "randomise=damping_scale=0:1"], ["randomise", "damping_scale"]),
    ([*TINY_EVAL, "--controllers", "nmpc+crab+adapt=off"], ["--controllers", "crab", "adapt"]),
    ([*RANDOM_RUN, "--controller", "nmpc+crab+standoff=0"], ["--controller", "crab", "standoff"]),
]


@pytest.mark.parametrize("argv, needles", REFUSED_40)
def test_an_option_that_cannot_take_effect_is_refused(tmp_path, capsys, monkeypatch, argv, needles):
    monkeypatch.chdir(tmp_path)
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    out = [] if argv[0] == "run" else ["--out", "out"]
    _refused(capsys, [*argv, *out], *needles)
    assert not (tmp_path / "out").exists()  # refused before the run folder is written


def test_a_study_with_failed_cells_exits_non_zero(capsys):
    from fishmj.cli.common import study_status

    assert study_status("eval", {"n_errors": 0, "errors": {}}) == 0
    report = {"n_errors": 2, "errors": {"nmpc": "ValueError: no solution (nmpc.py:1)"}}
    assert study_status("eval", report) == 1
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert "2 cell(s) failed" in line and "nmpc: ValueError: no solution" in line


# ----- issue 40: study inputs (logs, JSON) end in one line naming the file ----------------
LOG_HEADER = "slot,seed,np,episode,return,actor_loss,critic_loss,done,steps,predicted_frac\n"


@pytest.mark.parametrize(
    "text, needle",
    [
        ("", "no episodes"),
        (LOG_HEADER, "no episodes"),
        (LOG_HEADER + "0,0,5,0,-46.3,nan,nan,inf,10.0,0.3\n", "line 2: expected"),  # inf Done
        (LOG_HEADER + "0,0,5,0,-46.3,abc,20.4,0.0,10.0,0.3\n", "line 2 holds a value"),
        ("\udcff", "not UTF-8"),
    ],
)
def test_a_malformed_protocol_log_is_one_line_naming_it(tmp_path, capsys, text, needle):
    log = tmp_path / "log.csv"
    log.write_bytes(text.encode("utf-8", "surrogateescape"))
    _refused(capsys, ["protocol", log], "log.csv", needle)


def test_a_protocol_log_holding_done_is_counted(tmp_path, capsys):
    log = tmp_path / "log.csv"
    log.write_text(LOG_HEADER + "0,0,5,0,-46.3,nan,nan,0.0,10.0,0.3\n0,0,5,1,9.1,1,2,1.0,4,0\n")
    code, out, _ = _cli(capsys, ["protocol", log, "--json"])
    assert code == 0 and _strict(out[-1])["seeds"][0]["first"] == 1


@pytest.mark.parametrize("record", ["{}", "[1]", '{"command": "fishmj check x", "rows": 3}'])
def test_a_malformed_cards_record_is_one_line_naming_it(tmp_path, capsys, record):
    repo = Path(fishmj.__file__).parent.parent
    checks = tmp_path / "checks"
    checks.mkdir()
    for p in (repo / "policies" / "checks").glob("*.json"):
        (checks / p.name).write_text(p.read_text())
    (checks / "leader_np5.json").write_text(record)
    readme = tmp_path / "README.md"
    readme.write_text((repo / "policies" / "README.md").read_text())
    argv = ["cards", "--checks", checks, "--readme", readme]
    _refused(capsys, [*argv, "--results", repo / "docs" / "results.json"], "leader_np5.json")
    assert readme.read_text() == (repo / "policies" / "README.md").read_text()


# ----- issue 40: a physics.model edit that breaks fishmj's period is refused ---------------
@pytest.mark.parametrize(
    "field, value, needle",
    [
        ("timestep", 0.0, "model.opt.timestep=0.0"),
        ("timestep", 0.025, "model.opt.timestep=0.025"),  # 4 steps of 0.025 s: not 10 of 0.01
        ("timestep", 0.5, "model.opt.timestep=0.5"),  # would stretch the period to 5 s
        ("body_mass", 0.0, "model.body_mass[1]=0.0 (body 'fish0')"),
        ("body_mass", -1.0, "model.body_mass[1]=-1.0 (body 'fish0')"),
    ],
)
def test_a_physics_edit_that_breaks_the_period_is_refused(field, value, needle):
    env = suite.load("fish", "cruise", task_kwargs={"random": 0, "plant": "mujoco"})
    env.reset()
    if field == "timestep":
        env.physics.model.opt.timestep = value
    else:
        env.physics.model.body_mass[1] = value
    with pytest.raises(InputError) as err:
        env.step(np.zeros(2))
    assert needle in str(err.value) and env.physics.plant.time == 0.0


# ----- issue 40: API misuse is fishmj's InputError, naming the argument --------------------
def _gym(**kwargs):
    from fishmj.gym import make

    return make("fish/cruise", plant="analytic", **kwargs)


API_MISUSE = [
    (lambda: suite.load("school", "follow", task_kwargs={"leader_controller": 42}), "=42"),
    (lambda: suite.load("school", "mission", task_kwargs={"leader_controller": None}), "=None"),
    (lambda: suite.load("fish", "cruise", environment_kwargs={"n_sub_steps": 5}), "n_sub_steps=5"),
    (lambda: _gym(camera="nope"), "camera='nope'"),
    (lambda: make_controller("pddpg", policy=3), "policy=3"),
    (lambda: make_controller("pddpg", foo=1), "controller 'pddpg': got an unexpected keyword"),
    (lambda: suite.load("school", "square", task_kwargs={"start_jitter": (np.inf, 0)}), "jitter"),
    (lambda: suite.load("fish", "cruise", task_kwargs={"start_jitter": (-1, 0)}), "jitter"),
    (lambda: _gym().reset(seed=2**32), "seed 4294967296"),
]


@pytest.mark.parametrize("call, needle", API_MISUSE)
def test_api_misuse_is_an_input_error_naming_the_argument(call, needle):
    with pytest.raises(InputError, match=needle.replace("[", r"\[").replace("(", r"\(")):
        call()


def test_api_arguments_that_fit_are_taken():
    mujoco = {"plant": "mujoco"}
    env = suite.load("fish", "cruise", task_kwargs=mujoco, environment_kwargs={"n_sub_steps": 10})
    assert env.physics.n_sub_steps == 10
    assert suite.load("school", "follow", task_kwargs={"leader_controller": None}).task.n_fish


def test_a_torch_file_given_as_a_policy_is_one_line(tmp_path, capsys):
    torch.save({"actor": torch.zeros(2)}, tmp_path / "actor.pt")
    np.save(tmp_path / "one.npy", np.zeros(3))
    for name in ("actor.pt", "one.npy"):
        argv = [*RUN, "fish/cruise", "--controller", f"pddpg:{tmp_path / name}"]
        _refused(capsys, argv, name, "not a PDDPG policy file")


# ----- issue 40: files of the earlier battery, still open then ---------------------------
def _layout_with(tmp_path, old: str, new: str) -> Path:
    text = layout_path("square").read_text()
    assert old in text
    path = tmp_path / "layout.json"
    path.write_text(text.replace(old, new))
    return path


@pytest.mark.parametrize(
    "old, new, needle",
    [
        ('"switch_distance": 0.3', '"switch_distance": true', "switch_distance=true"),
        ('"phi_f_deg": 135.0', '"phi_f_deg": false', "followers[0].phi_f_deg=false"),
        ("[6.0, 2.0], [6.0, 6.0]", "[true, 2.0], [6.0, 6.0]", "waypoints[0][0]=true"),
        ('"d_f": 0.5, "phi_f_deg": 135.0', '"d_f": 1e400, "phi_f_deg": 135.0', "1e400"),
    ],
)
def test_a_boolean_or_an_overflowing_layout_number_is_named(tmp_path, capsys, old, new, needle):
    path = _layout_with(tmp_path, old, new)
    _refused(capsys, [*RUN, "school/square", "--task-arg", f"layout={path}"], "layout.json", needle)


def test_a_torn_or_empty_record_in_a_study_cache_reruns_its_cell(tmp_path, capsys):
    argv = [*TINY_EVAL, "--controllers", "los", "--out", tmp_path]
    code, out, _ = _cli(capsys, argv)
    first = _strict(out[-1])["cells"]
    with (tmp_path / "cells.jsonl").open("ab") as fh:
        fh.write(b'{}\n[1]\n\xff{"key": 3}\n')
    code, out, _ = _cli(capsys, argv)
    assert code == 0 and _strict(out[-1])["cells"] == first


@pytest.mark.parametrize("gear", ['gear="1 0 0 0 0 0"', 'gear="0 0 0 0 0 1"'])
def test_sysid_refuses_an_actuator_with_zero_gear(tmp_path, capsys, monkeypatch, gear):
    from fishmj.mjcf import MODELS_DIR

    path = tmp_path / "geared.xml"
    path.write_text((MODELS_DIR / "fish.xml").read_text().replace(gear, 'gear="0 0 0 0 0 0"'))
    monkeypatch.chdir(tmp_path)
    code, _, err = _cli(capsys, ["sysid", path])
    assert code == 2 and "geared.xml" in err[-1] and "gear 0" in err[-1]


def test_formation_refuses_a_tail_faster_than_the_step(capsys):
    _refused(capsys, ["formation", "--tail-hz", "1e300"], "--tail-hz", "50")


def test_pddpg_acts_on_a_wildly_noisy_reading():
    """A sensor noise far beyond the fish's speeds overflows the test-time prediction: PDDPG
    then acts on the reading itself instead of crashing the episode."""
    env = suite.load(
        "fish",
        "cruise",
        task_kwargs={"random": 0, "time_limit": 2.0, "plant_kwargs": {"noise_std": 100.0}},
    )
    episode = run_episode(env, "pddpg")
    assert len(episode.rewards) == 20 and np.all(np.isfinite(episode.actions))
