#!/usr/bin/env python3
"""The cost of a law written in Python: Fig. 12 in lockstep (8 agents, 3000 steps, law (19))
with every agent a Python process (examples/python_law/frameless_law.py through the module)
against the same run with sextant-agent, measured in one invocation, the two kinds alternated
(C++, Python, C++, Python, ...) so that both see the same machine. Reports per kind the median
over the repetitions of the run's wall time from the start of the clock to the end (summary.json
`wall_s`), the mean wall time of a step (`step_wall_us`) and the agents' mean compute time per
round (`agent_compute_us`), and the ratios Python / C++. Target (issue 18): Python within 3x of
C++ in wall time. Every run's trajectory is also checked equal to the first C++ run's.

usage: python_agents.py [--sextant build/coordinator/sextant] [--repetitions 3] [--domain 92]
       (under `flock /tmp/sextant-dds.lock` on a shared machine; docs/performance.md)
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.normpath(os.path.join(HERE, ".."))


def run(sextant, scenario, out, domain, program=None):
    command = [sextant, "run", scenario, "--out", out, "--domain", str(domain), "--no-plot",
               "--quiet"]
    if program:
        command += ["--agent-program", program]
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    with open(os.path.join(out, "trajectory.csv"), "rb") as f:
        return summary, f.read()


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sextant", default=os.path.join(SOURCE, "build", "coordinator",
                                                          "sextant"))
    parser.add_argument("--scenario",
                        default=os.path.join(SOURCE, "deploy", "scenarios",
                                             "fig12_frameless_3d.yaml"))
    parser.add_argument("--law", default=os.path.join(SOURCE, "examples", "python_law",
                                                      "frameless_law.py"))
    parser.add_argument("--repetitions", type=int, default=3)
    parser.add_argument("--domain", type=int, default=92)
    args = parser.parse_args()
    rows = {"C++": [], "Python": []}
    reference = None
    with tempfile.TemporaryDirectory(prefix="sextant-python-bench-") as work:
        for k in range(args.repetitions):
            for kind, program in (("C++", None), ("Python", args.law)):
                out = os.path.join(work, f"{kind}-{k}")
                summary, trajectory = run(args.sextant, args.scenario, out, args.domain, program)
                if reference is None:
                    reference = trajectory
                if trajectory != reference:
                    sys.exit(f"{kind} run {k}: trajectory.csv differs from the first C++ run's")
                rows[kind].append(summary)
                print(f"{kind:6} run {k}: wall {summary['wall_s']:.2f} s, step "
                      f"{summary['step_wall_us']:.0f} us, agent compute "
                      f"{summary['agent_compute_us']:.1f} us", flush=True)
    load = os.getloadavg()
    median = {kind: {key: statistics.median(s[key] for s in rows[kind])
                     for key in ("wall_s", "step_wall_us", "agent_compute_us")}
              for kind in rows}
    print(f"\nmedians of {args.repetitions} (load average after: {load[0]:.2f} {load[1]:.2f} "
          f"{load[2]:.2f}); trajectories bit-equal in every run")
    print("| agents | wall_s | step_wall_us | agent_compute_us |")
    print("|---|---|---|---|")
    for kind in rows:
        m = median[kind]
        print(f"| {kind} | {m['wall_s']:.2f} | {m['step_wall_us']:.0f} | "
              f"{m['agent_compute_us']:.1f} |")
    ratio = {key: median["Python"][key] / median["C++"][key] for key in median["C++"]}
    print(f"| Python / C++ | {ratio['wall_s']:.2f}x | {ratio['step_wall_us']:.2f}x | "
          f"{ratio['agent_compute_us']:.1f}x |")
    print(f"target: Python within 3x of C++ in wall time: "
          f"{'met' if ratio['wall_s'] <= 3.0 else 'MISSED'}")


if __name__ == "__main__":
    main()
