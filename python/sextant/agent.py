"""Control laws written in Python, run as agent processes (docs/python.md).

An executable script that calls sextant.agent.main(factory) is an agent program:
`sextant run SCENARIO --agent-program law.py` runs it as every agent, lockstep or realtime,
plain or --secure. The agent library of the C++ SDK does everything but the law: the command
line, the DDS participant, the spec, the validation of every sample, the status and the
liveliness. The names mirror the C++ SDK (sextant/agent/controller.h):

    spec.agent, spec.dimension, spec.law ('frameless' or 'global'), spec.gains.position,
    spec.gains.orientation, spec.targets[k].neighbour, spec.targets[k].g_star
    round.step, round.stage, round.t, round.measurements[k].neighbour, .g_B (the bearing in the
    body frame), .R_B_Bj (the relative attitude), round.R_W_B (compass, global law only, else
    None)

command(round) returns (v, w): v of size d, w of size 3 in 3-D or 1 in 2-D, or None (no
attitude control). An exception in the law fails the agent (exit 1) with its traceback in the
agent's log; a factory raising sextant.InputError refuses the spec (exit 2).
"""
import os
import sys

from . import _sextant
from ._sextant import AgentSpec, SensingRound, skew_coordinates  # noqa: F401

__all__ = ["Controller", "main", "AgentSpec", "SensingRound", "skew_coordinates"]


class Controller:
    """Agent i's law: make one per spec (the factory), answer every round with command().

    command() is called for each sensing round on the middleware's receive thread, one round at
    a time; keep it a pure function of the spec and the rounds, and a lockstep run with it is
    deterministic."""

    def __init__(self, spec):
        self.spec = spec

    def command(self, round):
        raise NotImplementedError("a Controller answers each round with command(round)")


def main(factory, name=None, description="a formation agent with a law written in Python",
         argv=None):
    """Serves as one agent until the world leaves or SIGINT / SIGTERM, then exits the process
    with the agent's exit code (0 done, 1 failed, 2 bad input). `factory(spec)` makes the
    controller of a run (a Controller subclass itself will do). The command line is the C++
    agent's (--agent, --run-id, --domain, --profile-file, ...; see --help)."""
    argv = list(sys.argv if argv is None else argv)
    if name is None:
        name = os.path.basename(argv[0]) if argv and argv[0] else "sextant-agent-python"
    if "--help" not in argv and "-h" not in argv:
        # The agent's log says which program served it and with which Python.
        print(f"{name}: law in Python {sys.version.split()[0]} ({sys.executable})",
              file=sys.stderr, flush=True)
    sys.stdout.flush()
    code = _sextant.agent_main(argv, factory, name, description)
    sys.stdout.flush()
    sys.stderr.flush()
    sys.exit(code)
