"""Study cells build the task their cell names: the school/follow leader is the cell's
controller, and factory signatures show every task argument."""

import inspect

import pytest

from fishmj.controllers.los import LOSController
from fishmj.controllers.pddpg import PDDPGController
from fishmj.studies.cells import cell_environment, run_cell
from fishmj.suite import fish, school
from fishmj.suite.environment import task_arguments


def _cell(task: str, controller: str, time_limit: float = 3.0) -> dict:
    return {
        "task": task,
        "controller": controller,
        "plant": "analytic",
        "plant_kwargs": {},
        "seed": 0,
        "time_limit": time_limit,
    }


@pytest.mark.parametrize("spec, predict", [("pddpg+np=5+predict=off", False), ("pddpg+np=5", True)])
def test_follow_cell_leader_is_the_controller_it_names(spec, predict):
    leader = cell_environment(_cell("school/follow", spec)).task.leader_controller
    assert isinstance(leader, PDDPGController) and leader.role == "leader"
    assert leader.policy_path.name == "leader_np5.npz" and leader.predict_at_test is predict
    los = run_cell(_cell("school/follow", "los"))["leader"]["path_length_m"]
    pddpg = run_cell(_cell("school/follow", spec))["leader"]["path_length_m"]
    assert pddpg != pytest.approx(los)  # the episode's leader swims as the named controller


def test_school_square_cell_keeps_every_fish_agent_driven():
    task = cell_environment(_cell("school/square", "los")).task
    assert task.leader_controller is None and task.controlled == [0, 1, 2]


def test_follow_default_leader_is_los():
    assert isinstance(
        cell_environment(_cell("school/follow", "los")).task.leader_controller, LOSController
    )


def test_task_arguments_list_every_argument_of_a_factory_with_its_default():
    follow = task_arguments(school.follow)
    assert follow["leader_controller"] == "los" and follow["n_followers"] == 1
    assert follow["time_limit"] == 60.0 and follow["plant"] == "mujoco"
    cruise = task_arguments(fish.cruise_paper)
    assert cruise["target"] == (6.0, 6.0) and "terminate_on_success" in cruise
    assert inspect.signature(fish.cruise_paper).parameters["target"].default == (6.0, 6.0)
    with pytest.raises(TypeError, match="speed"):
        fish.cruise(speed=3)
