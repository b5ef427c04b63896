"""sextant.simulate against `sextant sim`'s files, bit for bit, and read_run against an
independent reader of those files (Python's csv module and float())."""
import csv
import json
import os

import numpy as np
import pytest

import sextant
from conftest import SCENARIOS, sextant as run_cli

# The gallery's scenarios: 2-D and 3-D, both laws, the hold and RK4.
GALLERY = ["fig04a_two_agents_2d.yaml", "fig04b_square_2d.yaml", "fig09_global_2d.yaml",
           "fig10_global_3d.yaml", "fig11_frameless_2d.yaml", "fig12_frameless_3d.yaml"]


def bits(a):
    return np.ascontiguousarray(a, dtype=np.float64).tobytes()


def read_independently(directory, d):
    """trajectory.csv and errors.csv by csv and float(), which read back the double %.17g
    wrote: the reference for read_run."""
    with open(os.path.join(directory, "trajectory.csv")) as f:
        rows = list(csv.DictReader(f))
    times = sorted({float(r["t"]) for r in rows})
    n = max(int(r["agent"]) for r in rows) + 1
    positions = np.array([[float(r[c]) for c in ("px", "py", "pz")[:d]] for r in rows])
    attitudes = np.array([[float(r[c]) for c in ("qw", "qx", "qy", "qz")] for r in rows])
    with open(os.path.join(directory, "errors.csv")) as f:
        errors = np.array([[float(r[c]) for c in ("t", "bearing_error", "sync_error")]
                           for r in csv.DictReader(f)])
    return (np.array(times), positions.reshape(len(times), n, d),
            attitudes.reshape(len(times), n, 4), errors)


@pytest.mark.parametrize("name", GALLERY)
def test_simulate_equals_sextant_sim_bit_for_bit(work, name):
    path = os.path.join(SCENARIOS, name)
    out = work / "sim"
    run_cli("sim", path, "--out", out, "--no-plot", "--quiet")
    recorded = sextant.read_run(out)
    scenario = sextant.load_scenario(path)
    run = sextant.simulate(scenario)
    d = min(scenario.dimension, 3)
    assert run.positions.shape == (len(run.t), scenario.agents, d)
    assert run.attitudes.shape == (len(run.t), scenario.agents, 4)
    for field in ("t", "positions", "attitudes", "bearing_error", "sync_error"):
        assert bits(getattr(run, field)) == bits(getattr(recorded, field)), field
    # The CSV's numbers, read by another reader.
    t, positions, attitudes, errors = read_independently(out, d)
    assert bits(recorded.t) == bits(t)
    assert bits(recorded.positions) == bits(positions)
    assert bits(recorded.attitudes) == bits(attitudes)
    assert bits(recorded.errors) == bits(errors)
    with open(out / "summary.json") as f:
        summary = json.load(f)
    for key in ("final_bearing_error", "final_sync_error", "converged", "steps",
                "centroid_drift", "scale_drift", "min_distance", "mode"):
        assert run.summary[key] == summary[key], key
    assert run.summary.mode == "sim"
    assert [e["event"] for e in run.events] == [e["event"] for e in recorded.events]
    assert run.converged == summary["converged"]


def test_simulate_keeps_the_run_directory_when_asked(work):
    out = work / "kept"
    run = sextant.simulate(os.path.join(SCENARIOS, "fig11_frameless_2d.yaml"), out=out)
    assert run.path == os.fspath(out)
    assert (out / "trajectory.csv").exists() and (out / "summary.json").exists()
    assert run.converged


def test_a_scenario_from_a_dict_runs_as_its_file(work):
    scenario = {
        "name": "square",
        "formation": {"dimension": 2, "positions": [[0, 0], [1, 0], [1, 1], [0, 1]],
                      "edges": [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]]},
        "control": {"law": "frameless", "gain": 1.0},
        "initial": {"positions": {"random": {"seed": 3, "spread": 2.0}},
                    "orientations": {"random": {"seed": 4, "max_angle_deg": 60}}},
        "integration": {"dt": 0.01, "duration": 2.0, "record_every": 10},
    }
    path = work / "square.yaml"
    path.write_text(json.dumps(scenario))  # JSON is YAML
    out = work / "square-sim"
    run_cli("sim", path, "--out", out, "--no-plot", "--quiet")
    run = sextant.simulate(scenario)
    recorded = sextant.read_run(out)
    assert len(run.t) == 21
    for field in ("t", "positions", "attitudes", "errors"):
        assert bits(getattr(run, field)) == bits(getattr(recorded, field)), field
    s = sextant.load_scenario(scenario)
    assert (s.agents, s.dimension, s.steps, s.record_every, s.law) == (4, 2, 200, 10, "frameless")
    assert s.initial_positions.shape == (4, 2)
    assert s.initial_attitudes.shape == (4, 2, 2)


def test_faults_are_simulated_as_the_cli_does(work):
    text = open(os.path.join(SCENARIOS, "fig11_frameless_2d.yaml")).read()
    text = text.replace("duration: 30.0", "duration: 3.0")
    text += ("faults:\n  - {at: 0.5, until: 2.0, drop: 0.3, topic: sensing}\n"
             "  - {at: 0.5, until: 1.5, freeze: 1}\n")
    path = work / "faults.yaml"
    path.write_text(text)
    out = work / "faults-sim"
    run_cli("sim", path, "--out", out, "--no-plot", "--quiet")
    run = sextant.simulate(sextant.load_scenario(path))
    recorded = sextant.read_run(out)
    assert bits(run.positions) == bits(recorded.positions)
    assert bits(run.attitudes) == bits(recorded.attitudes)
    assert run.summary["faults"] == recorded.summary["faults"]
    assert run.summary["faults"], "the faults did not act"
    assert [e["event"] for e in run.events] == [e["event"] for e in recorded.events]
