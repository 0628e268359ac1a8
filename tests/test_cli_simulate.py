"""``fishmj simulate``: the analytic plant from CSV to CSV, and bad CSVs exiting 2."""

import csv
import subprocess
import sys

import numpy as np
import pytest

from fishmj.cli import main
from fishmj.dynamics import rollout


def _write(path, text):
    path.write_text(text)
    return str(path)


def test_simulate_300_random_actions(tmp_path):
    rng = np.random.default_rng(0)
    actions = np.column_stack([rng.uniform(0, 8, 300), rng.uniform(-6, 6, 300)])
    src = tmp_path / "a.csv"
    np.savetxt(src, actions, delimiter=",", header="tau_u,tau_r", comments="")
    out = tmp_path / "s.csv"
    init = "1,2,0.3,0.1,0,0"
    assert (
        main(
            [
                "simulate",
                "--plant",
                "analytic",
                "--actions",
                str(src),
                "--init",
                init,
                "--out",
                str(out),
            ]
        )
        == 0
    )
    with out.open() as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["t", "x", "y", "phi", "u", "v", "r"]
    data = np.array(rows[1:], dtype=float)
    assert data.shape == (301, 7)
    np.testing.assert_allclose(data[:, 0], np.arange(301) * 0.1, atol=1e-9)
    expected = rollout(np.array([1, 2, 0.3, 0.1, 0, 0.0]), actions)
    np.testing.assert_allclose(data[:, 1:], expected, atol=1e-12)


@pytest.mark.parametrize(
    "text, needle",
    [
        ("x,y\n1,2\n", "expected header tau_u,tau_r"),
        ("tau_u,tau_r\n1,abc\n", "line 2"),
        ("tau_u,tau_r\n1,nan\n", "finite"),
        ("tau_u,tau_r\n1\n", "2 finite numbers"),
        ("tau_u,tau_r\n", "no data rows"),
        ("tau_u,tau_r\n9,0\n", "outside"),
    ],
)
def test_bad_csv_exits_2_with_one_line(tmp_path, capsys, text, needle):
    """In-process (the command as a process: the next test)."""
    path = _write(tmp_path / "bad.csv", text)
    assert main(["simulate", "--actions", path]) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0] and "bad.csv" in lines[0]
    assert not captured.out


def test_the_command_exits_2_with_one_line_on_a_bad_csv(tmp_path):
    """The ``fishmj`` process itself: exit status 2 and one stderr line, nothing else (no
    traceback, no warning from an import)."""
    path = _write(tmp_path / "bad.csv", "tau_u,tau_r\n1,abc\n")
    proc = subprocess.run(
        [sys.executable, "-m", "fishmj", "simulate", "--actions", path],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "line 2" in lines[0] and "bad.csv" in lines[0]


def test_bad_init_and_plant_exit_2(tmp_path, capsys):
    path = _write(tmp_path / "a.csv", "tau_u,tau_r\n1,0\n")
    assert main(["simulate", "--actions", path, "--init", "1,2,3"]) == 2
    assert "--init" in capsys.readouterr().err
    assert main(["simulate", "--actions", path, "--plant", "water"]) == 2
    assert "plant 'water'" in capsys.readouterr().err
    assert main(["simulate", "--actions", str(tmp_path / "missing.csv")]) == 2
    assert "no such file" in capsys.readouterr().err
