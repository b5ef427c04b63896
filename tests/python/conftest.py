"""What the Python tests share: where the build's programs and the source tree are (set by ctest,
tests/CMakeLists.txt), and running the `sextant` command as a user would."""
import os
import subprocess

import pytest

SOURCE_DIR = os.environ.get("SEXTANT_SOURCE_DIR",
                            os.path.normpath(os.path.join(os.path.dirname(__file__), "..", "..")))
SEXTANT = os.environ.get("SEXTANT_CLI", "sextant")
SCENARIOS = os.path.join(SOURCE_DIR, "deploy", "scenarios")
FORMATIONS = os.path.join(SOURCE_DIR, "deploy", "formations")


def sextant(*args, check=True, timeout=300, env=None):
    """Runs the `sextant` program; returns the CompletedProcess (stdout and stderr as text)."""
    result = subprocess.run([SEXTANT, *map(str, args)], capture_output=True, text=True,
                            timeout=timeout, env=env)
    if check and result.returncode != 0:
        raise AssertionError(f"sextant {' '.join(map(str, args))} exited {result.returncode}:\n"
                             f"{result.stdout}\n{result.stderr}")
    return result


@pytest.fixture
def work(tmp_path):
    return tmp_path
