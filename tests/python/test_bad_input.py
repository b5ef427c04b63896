"""Bad input of every kind raises sextant.InputError (a ValueError) with the message the CLI
gives for the same input: never a crash of the interpreter."""
import json
import os

import numpy as np
import pytest

import sextant
from conftest import FORMATIONS, SCENARIOS, sextant as run_cli


def cli_error(*args):
    result = run_cli(*args, check=False)
    assert result.returncode == 2, (result.returncode, result.stdout, result.stderr)
    return result.stderr.strip()


def test_input_error_is_a_value_error():
    assert issubclass(sextant.InputError, ValueError)


@pytest.mark.parametrize("change", [
    {"integration": {"dt": -0.01}},
    {"integration": {"dt": 0.01, "duration": 1.0, "record_every": 0}},
    {"control": {"law": "telepathy"}},
    {"control": {"law": "frameless", "gain": "fast"}},
    {"initial": {"positions": {"random": {"seed": 1, "spread": -2}}}},
    {"runtime": {"mode": "sometimes"}},
    {"faults": [{"kill": 99, "at": 1.0}]},
    {"surprise": 1},
])
def test_a_bad_scenario_dict_says_what_the_cli_says(work, change):
    scenario = {"name": "bad",
                "formation": {"dimension": 2, "positions": [[0, 0], [1, 0], [1, 1], [0, 1]],
                              "edges": [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]]}}
    scenario.update(change)
    path = work / "bad.yaml"
    path.write_text(json.dumps(scenario))
    message = cli_error("sim", path, "--out", work / "out", "--no-plot")
    with pytest.raises(sextant.InputError) as raised:
        sextant.load_scenario(scenario, name=os.fspath(path))
    assert str(raised.value) in message, (str(raised.value), message)
    with pytest.raises(sextant.InputError):
        sextant.simulate(scenario)


def test_a_bad_scenario_file_says_what_the_cli_says(work):
    path = work / "broken.yaml"
    path.write_text("name: [unclosed\n")
    message = cli_error("sim", path, "--out", work / "out", "--no-plot")
    with pytest.raises(sextant.InputError) as raised:
        sextant.load_scenario(path)
    assert str(raised.value) in message
    with pytest.raises(sextant.InputError, match="no-such"):
        sextant.load_scenario(work / "no-such.yaml")


@pytest.mark.parametrize("positions,edges,expected", [
    ([[0, 0], [1, 0], [1, 1]], [[0, 1], [1, 7]], "edges"),        # an agent that is not there
    ([[0, 0], [1, 0], [1, 1]], [[0, 1], [1, 1]], "edges"),        # a self-loop
    ([[0, 0], [0, 0], [1, 1]], [[0, 1], [1, 2]], "coincide"),     # coincident endpoints
    ([[0, 0], [1, np.nan], [1, 1]], [[0, 1], [1, 2]], "positions"),
    ([[0, 0, 0, 0]] * 3, [[0, 1]], None),                         # unbalanced
    ([[0, 0], [1, 0]], [[0, 1, 2]], "(m, 2)"),
    ([0, 1, 2], [[0, 1]], "(n, d)"),
    ([[0, 0], [1, 0]], [[0.5, 1]], "integers"),
])
def test_bad_arrays_are_bad_input(positions, edges, expected):
    with pytest.raises(sextant.InputError) as raised:
        sextant.analyze(positions, edges)
    if expected:
        assert expected in str(raised.value)


def test_a_bad_formation_file_says_what_the_cli_says(work):
    path = work / "f.yaml"
    path.write_text("dimension: 2\npositions: [[0, 0], [1, 0]]\nedges: [[0, 1], [0, 1]]\n")
    message = cli_error("analyze", path)
    with pytest.raises(sextant.InputError) as raised:
        sextant.load_formation(path)
    assert str(raised.value) in message


@pytest.mark.parametrize("call,expected", [
    (lambda: sextant.generate.henneberg(1, 3), "n"),
    (lambda: sextant.generate.henneberg(10, 1), "dimension"),
    (lambda: sextant.generate.henneberg(10, 3, type_two=2.0), "type_two"),
    (lambda: sextant.generate.lattice(10, 4), "dimension"),
    (lambda: sextant.generate.lattice(10, 3, spacing=0), "spacing"),
    (lambda: sextant.generate.clusters(10, 3, clusters=0), "clusters"),
    (lambda: sextant.analyze(sextant.load_formation(
        os.path.join(FORMATIONS, "fig5_square_2d.yaml")), method="magic"), "method"),
])
def test_bad_arguments_are_bad_input(call, expected):
    with pytest.raises(sextant.InputError, match=expected):
        call()


def test_bad_run_directories(work):
    with pytest.raises(sextant.InputError, match="not a run directory"):
        sextant.read_run(work / "nothing")
    out = work / "run"
    run_cli("sim", os.path.join(SCENARIOS, "fig04a_two_agents_2d.yaml"), "--out", out,
            "--no-plot", "--quiet")
    assert sextant.read_run(out).converged
    trajectory = out / "trajectory.csv"
    good = trajectory.read_text()
    lines = good.splitlines()
    lines[3] = lines[3].replace(",", ",x", 1)
    trajectory.write_text("\n".join(lines) + "\n")
    with pytest.raises(sextant.InputError, match="trajectory.csv:4: not a number"):
        sextant.read_run(out)
    trajectory.write_text(good.replace("t,agent", "time,agent", 1))
    with pytest.raises(sextant.InputError, match="trajectory.csv:1: the header"):
        sextant.read_run(out)
    trajectory.write_text(good)
    (out / "summary.json").write_text("{not json")
    with pytest.raises(sextant.InputError, match="summary.json: not JSON"):
        sextant.read_run(out)
