"""System identification recovers Table 1 from each plant; the CLI follows the interface."""

from __future__ import annotations

import json

import pytest

from fishmj.cli import main
from fishmj.params import TABLE1
from fishmj.plants import make_plant
from fishmj.sysid import identify


@pytest.mark.parametrize(
    "plant, tol", [("analytic", 0.005), ("mujoco-exact", 0.01), ("mujoco", 0.15)]
)
def test_sysid_recovers_table1(plant, tol):
    rel = identify(make_plant(plant)).rel_err(TABLE1)
    assert max(abs(v) for v in rel.values()) < tol, rel


def test_sysid_json(capsys):
    assert main(["sysid", "mujoco-exact", "--json"]) == 0
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    keys = ("m11", "m22", "m33", "d11", "d22", "d33")
    assert set(keys) <= set(out) and set(out["rel_err"]) == set(keys)
    assert max(abs(v) for v in out["rel_err"].values()) < 0.01


@pytest.mark.parametrize("target, named", [("nope", "nope"), ("missing.xml", "missing.xml")])
def test_sysid_bad_target_exits_2_with_one_line(capsys, target, named):
    assert main(["sysid", target]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and named in err[0]


def test_sysid_bad_mjcf_file_exits_2(tmp_path, capsys):
    broken = tmp_path / "broken.xml"
    broken.write_text("<mujoco><worldbody><body name='fish'>")
    fishless = tmp_path / "fishless.xml"
    fishless.write_text("<mujoco><worldbody><geom size='1' type='sphere'/></worldbody></mujoco>")
    for path in (broken, fishless):
        assert main(["sysid", str(path)]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and str(path) in err[0]


def test_sysid_of_the_bare_fish_file_warns_that_no_fluid_acts(capsys):
    """models/fish.xml alone has no medium: sysid still fits it (m11 is the hull's mass) but
    says on stderr why the damping is all but zero."""
    from fishmj.resources import data_path

    assert main(["sysid", str(data_path("models") / "fish.xml"), "--json"]) == 0
    captured = capsys.readouterr()
    out = json.loads(captured.out.strip().splitlines()[-1])
    assert "density and viscosity are 0" in captured.err
    assert out["m11"] == pytest.approx(TABLE1.m11, rel=0.01) and out["d11"] < 0.01
