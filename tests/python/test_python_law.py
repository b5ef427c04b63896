"""Laws written in Python as every agent of real distributed runs (`sextant run
--agent-program law.py`): examples/python_law/frameless_law.py, law (19) in numpy, against
sextant-agent's C++ law in lockstep (the trajectories equal to 1e-12 per coordinate, and the
test says whether they are bit-equal), in realtime, and under --secure; a law that raises fails
its agent with the Python traceback in the agent's log; a law that refuses the spec fails the
run with exit 2 in every agent. DDS on its own domain (SEXTANT_TEST_DOMAIN), under the lock of
the DDS tests (tests/CMakeLists.txt); nothing of a run is left afterwards."""
import glob
import json
import os
import stat

import numpy as np
import pytest

import sextant
from conftest import SCENARIOS, SOURCE_DIR, sextant as run_cli

DOMAIN = os.environ.get("SEXTANT_TEST_DOMAIN", "88")
LAW = os.path.join(SOURCE_DIR, "examples", "python_law", "frameless_law.py")


def short(work, name, duration, mode=None):
    """A gallery scenario cut to `duration` seconds (and set to `mode`), written into work."""
    text = open(os.path.join(SCENARIOS, name)).read()
    text = text.replace("duration: 30.0", f"duration: {duration}")
    if mode:
        text += f"runtime: {{mode: {mode}}}\n"
    path = work / name
    path.write_text(text)
    return path


def distributed(scenario, out, *extra, check=True):
    return run_cli("run", scenario, "--out", out, "--domain", DOMAIN, "--no-plot", "--quiet",
                   *extra, check=check, timeout=240)


def agent_logs(out):
    logs = {}
    for path in sorted(glob.glob(os.path.join(out, "logs", "agent-*.log"))):
        with open(path) as f:
            logs[os.path.basename(path)] = f.read()
    return logs


def compare(python_run, cpp_run):
    """The largest difference of any coordinate (positions, attitudes) and whether every bit
    agrees."""
    assert python_run.positions.shape == cpp_run.positions.shape
    assert np.array_equal(python_run.t, cpp_run.t)
    worst = max(np.max(np.abs(python_run.positions - cpp_run.positions)),
                np.max(np.abs(python_run.attitudes - cpp_run.attitudes)))
    same = (python_run.positions.tobytes() == cpp_run.positions.tobytes() and
            python_run.attitudes.tobytes() == cpp_run.attitudes.tobytes())
    return worst, same


@pytest.mark.parametrize("name,duration", [("fig12_frameless_3d.yaml", 10.0),
                                           ("fig11_frameless_2d.yaml", 10.0)])
def test_the_python_law_equals_the_cpp_law_in_lockstep(work, name, duration):
    scenario = short(work, name, duration)
    distributed(scenario, work / "python", "--agent-program", LAW)
    distributed(scenario, work / "cpp")
    python_run, cpp_run = sextant.read_run(work / "python"), sextant.read_run(work / "cpp")
    worst, same = compare(python_run, cpp_run)
    print(f"{name}: Python law vs C++ law in lockstep, {len(python_run.t)} rows: largest "
          f"difference {worst:.3g}, bit-equal: {same}")
    assert worst <= 1e-12
    assert python_run.summary["agents_lost"] == []
    assert python_run.summary["mode"] == "lockstep"
    # The reference simulation too, in process (the C++ agents equal it byte for byte).
    reference = sextant.simulate(scenario)
    assert compare(python_run, reference)[0] <= 1e-12
    # The agents were Python processes.
    for log in agent_logs(work / "python").values():
        assert "frameless_law.py: law in Python" in log, log


def test_the_python_law_converges_in_realtime(work):
    scenario = short(work, "fig11_frameless_2d.yaml", 15.0, mode="realtime")
    distributed(scenario, work / "rt", "--agent-program", LAW)
    run = sextant.read_run(work / "rt")
    assert run.summary["mode"] == "realtime"
    assert run.summary["agents_lost"] == []
    assert run.bearing_error[-1] < 0.01 * run.bearing_error[0], run.bearing_error[[0, -1]]


def test_the_python_law_in_a_secure_run(work):
    scenario = short(work, "fig11_frameless_2d.yaml", 3.0)
    distributed(scenario, work / "secure", "--agent-program", LAW, "--secure")
    distributed(scenario, work / "plain")
    secure, plain = sextant.read_run(work / "secure"), sextant.read_run(work / "plain")
    # A secure run always has a topic per agent (permissions name topics, docs/security.md).
    assert secure.summary["topics"] == "per-agent" and plain.summary["topics"] == "shared"
    assert secure.summary["agents_lost"] == []
    assert compare(secure, plain)[0] <= 1e-12


def write_program(path, body):
    path.write_text("#!/usr/bin/python3\nimport numpy as np\nimport sextant, sextant.agent\n"
                    + body + "\nsextant.agent.main(Law)\n")
    path.chmod(path.stat().st_mode | stat.S_IXUSR)
    return path


def test_an_exception_in_the_law_fails_the_agent_with_its_traceback(work):
    program = write_program(work / "broken_law.py", """
class Law(sextant.agent.Controller):
    def command(self, round):
        if round.step == 5 and self.spec.agent == 2:
            return helper(round)
        return np.zeros(self.spec.dimension), None

def helper(round):
    return 1 / 0
""")
    scenario = short(work, "fig11_frameless_2d.yaml", 1.0)
    result = distributed(scenario, work / "broken", "--agent-program", program,
                         "--start-timeout", "30", check=False)
    assert result.returncode == 1, (result.stdout, result.stderr)
    log = agent_logs(work / "broken")["agent-2.log"]
    assert "the controller failed at step 5" in log, log
    assert "Traceback (most recent call last)" in log and "ZeroDivisionError" in log, log
    assert "in helper" in log and "return 1 / 0" in log, log


def test_a_law_that_refuses_the_spec_is_bad_input(work):
    scenario = short(work, "fig09_global_2d.yaml", 1.0)
    result = distributed(scenario, work / "refused", "--agent-program", LAW, check=False)
    assert result.returncode == 1, (result.stdout, result.stderr)
    output = result.stdout + result.stderr
    assert "code 2" in output, output
    for log in agent_logs(work / "refused").values():
        assert "implements law (19) only" in log, log


def test_a_law_returning_nonsense_fails_the_agent(work):
    program = write_program(work / "nonsense_law.py", """
class Law(sextant.agent.Controller):
    def command(self, round):
        return "fast", None
""")
    scenario = short(work, "fig11_frameless_2d.yaml", 1.0)
    result = distributed(scenario, work / "nonsense", "--agent-program", program, check=False)
    assert result.returncode == 1
    log = agent_logs(work / "nonsense")["agent-0.log"]
    assert "command() returned a v that is not a vector of numbers: 'fast'" in log, log
