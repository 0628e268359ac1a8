"""The grid runner: records appended as cells finish, a killed run resumed without redoing them."""

import json
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

from fishmj.studies.grid import cell_key, jsonable, load_records, run_grid

CELLS_MODULE = '''
import os, time

def slow(cell):
    """Sleep, log the call (key, pid) and return the cell's index squared."""
    with open(os.environ["CALLS_LOG"], "a") as fh:
        fh.write(f"{cell['i']} {os.getpid()}\\n")
    time.sleep(cell["sleep"])
    if cell.get("fail") and not os.environ.get("FIXED"):
        raise RuntimeError("broken cell")
    return {"square": cell["i"] ** 2}
'''


@pytest.fixture
def cells_module(tmp_path, monkeypatch):
    (tmp_path / "slowcells.py").write_text(CELLS_MODULE)
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setenv("CALLS_LOG", str(tmp_path / "calls.log"))
    import importlib

    import slowcells

    return importlib.reload(slowcells)


def _calls(tmp_path) -> list[int]:
    log = tmp_path / "calls.log"
    return [int(line.split()[0]) for line in log.read_text().splitlines()] if log.exists() else []


def test_killed_run_resumes_without_redoing_finished_cells(tmp_path, cells_module):
    cells = [{"i": i, "sleep": 0.25} for i in range(8)]
    out = tmp_path / "cells.jsonl"
    script = textwrap.dedent(f"""
        import json, sys
        sys.path.insert(0, {str(tmp_path)!r})
        from slowcells import slow
        from fishmj.studies.grid import run_grid
        run_grid(slow, json.loads(sys.argv[1]), __import__("pathlib").Path({str(out)!r}), jobs=2)
    """)
    proc = subprocess.Popen(
        [sys.executable, "-c", script, json.dumps(cells)],
        env=os.environ.copy(),
        start_new_session=True,
        stderr=subprocess.DEVNULL,
    )
    deadline = time.time() + 40
    while time.time() < deadline and len(load_records(out)) < 3:
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)  # the run's own process group: parent and workers
    proc.wait()
    done = load_records(out)
    assert 3 <= len(done) < 8, "the kill should land mid-run"
    first_calls = _calls(tmp_path)
    records = run_grid(cells_module.slow, cells, out, jobs=1)
    rerun = _calls(tmp_path)[len(first_calls) :]
    finished = {r["cell"]["i"] for r in done.values()}
    assert sorted(rerun) == sorted(set(range(8)) - finished)
    assert [r["result"]["square"] for r in records] == [i * i for i in range(8)]
    assert len(load_records(out)) == 8


def test_failed_cells_are_recorded_then_retried(tmp_path, cells_module, monkeypatch):
    cells = [{"i": i, "sleep": 0.0, "fail": i == 1} for i in range(3)]
    out = tmp_path / "cells.jsonl"
    records = run_grid(cells_module.slow, cells + cells[:1], out, jobs=1)
    assert len(records) == 4 and _calls(tmp_path) == [0, 1, 2]  # the duplicate ran once
    assert records[1]["result"] is None and "RuntimeError: broken cell" in records[1]["error"]
    monkeypatch.setenv("FIXED", "1")
    records = run_grid(cells_module.slow, cells, out, jobs=1)
    assert _calls(tmp_path) == [0, 1, 2, 1]
    assert [r["error"] for r in records] == [None, None, None]


def test_keys_are_canonical_and_json_is_strict():
    assert cell_key({"a": 1, "b": [1, 2]}) == cell_key({"b": [1, 2], "a": 1})
    assert jsonable({"x": np.float64("nan"), "y": (np.int64(2), np.bool_(True))}) == {
        "x": None,
        "y": [2, True],
    }
