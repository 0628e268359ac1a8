"""``fishmj cards``: a rerun check records its command, machine and time; the command rewrites
the cards' generated blocks and refuses a file without them or a folder without the records."""

import json
from pathlib import Path

from fishmj.cli import main
from fishmj.cli.cards import run_check
from fishmj.machine import describe
from fishmj.reproduce import cards

ROOT = Path(__file__).resolve().parents[1]
INPUTS = [
    *("--checks", str(ROOT / "policies" / "checks")),
    *("--results", str(ROOT / "docs" / "results.json")),
]


def test_run_check_records_the_command_and_machine():
    argv = ["check", "los", "--plant", "analytic", "--episodes", "1", "--circle-steps", "30"]
    record = run_check(argv)
    assert record["command"] == "fishmj " + " ".join(argv)
    assert record["machine"] == describe() and record["wall_s"] > 0
    assert (record["seed"], record["circle_steps"]) == (12345, 30)
    assert record["rows"][0]["fix_point"]["episodes"] == 1


def test_cards_rewrites_stale_blocks(tmp_path, capsys):
    committed = (ROOT / "policies" / "README.md").read_text()
    card = "leader_np5.npz"
    start, stop = committed.index(cards.begin(card)), committed.index(cards.end(card))
    stale = committed[:start] + cards.begin(card) + "\n- **Checks**: old\n" + committed[stop:]
    readme = tmp_path / "README.md"
    readme.write_text(stale)
    assert main(["cards", "--readme", str(readme), *INPUTS, "--json"]) == 0
    assert readme.read_text() == committed
    assert json.loads(capsys.readouterr().out.splitlines()[-1]) == {}


def test_cards_refuses_missing_blocks_records_and_names(tmp_path, capsys):
    readme = tmp_path / "README.md"
    readme.write_text("# no cards\n")
    assert main(["cards", "--readme", str(readme), *INPUTS]) == 2
    assert "--readme" in capsys.readouterr().err and readme.read_text() == "# no cards\n"
    empty = ["--checks", str(tmp_path / "none"), "--readme", str(readme)]
    assert main(["cards", *empty]) == 2
    assert "fishmj cards --run all" in capsys.readouterr().err
    assert main(["cards", "--run", "leader", *empty]) == 2
    assert "--run 'leader'" in capsys.readouterr().err
