"""Bad output paths, damaged resumes and bad grid values exit 2 with one line naming the option."""

import pytest

from fishmj.cli import main


@pytest.fixture()
def a_file(tmp_path):
    f = tmp_path / "afile"
    f.write_text("x")
    return f


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["simulate", "--actions", "{csv}", "--out", "{file}/x.csv"], "--out"),
        (["simulate", "--actions", "{csv}", "--out", "{dir}"], "is a folder"),
        (["run", "fish/cruise", "--plant", "analytic", "--video", "{file}/x.mp4"], "--video"),
        (["run", "fish/cruise", "--plant", "analytic", "--video", "{dir}/x.avi"], ".mp4"),
        (["demo", "--out", "{dir}/demo"], "--out"),
        (["render", "fish/cruise", "--out", "{dir}/cruise.webm"], ".gif"),
        (["train", "--out", "{file}", "--episodes", "1"], "--out"),
        (["eval", "--quick", "--out", "{file}"], "--out"),
        (["reproduce", "--quick", "--out", "{file}"], "--out"),
        (["sweep", "--np=-1", "--out", "{dir}/sw"], "--np"),
    ],
)
def test_bad_outputs_exit_2(tmp_path, a_file, capsys, argv, needle):
    csv = tmp_path / "a.csv"
    csv.write_text("tau_u,tau_r\n1,0\n")
    argv = [a.format(csv=csv, file=a_file, dir=tmp_path) for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0]


def test_damaged_resume_exits_2(tmp_path, capsys):
    (tmp_path / "config.json").write_text("{damaged")
    assert main(["train", "--out", str(tmp_path), "--resume"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--resume" in err[0] and "damaged" in err[0]
