#!/usr/bin/env python3
"""Uses an installed Sextant prefix as a user would, with nothing else of the project there.

install_test.py copies this file out of the source tree and runs it, where permitted, inside a
mount namespace in which the source and the build tree are hidden under empty tmpfs mounts:
whatever works here works from the installed prefix alone. Standard library only.

usage: run_from_prefix.py CASE --prefix P --work DIR --domain D [--hidden DIR...]
                          [--example DIR --cmake CMAKE] [--law PROGRAM]
"""
import argparse
import json
import os
import shutil
import subprocess
import sys


class Failure(Exception):
    pass


def check(condition, message):
    if not condition:
        raise Failure(message)


def run(command, expect=0, env=None, timeout=300):
    """Runs `command`; its combined output. Fails unless it exits `expect`."""
    print("+", " ".join(command), flush=True)
    result = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            env=env, timeout=timeout)
    check(result.returncode == expect,
          f"{' '.join(command)} exited {result.returncode}, expected {expect}:\n{result.stdout}")
    return result.stdout


def summary(out):
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def check_hidden(hidden):
    for path in hidden:
        check(os.path.isdir(path) and not os.listdir(path),
              f"{path} is not hidden (empty) in this namespace")


def case_relocatable(args):
    """sim, run, analyze --plot and plot from the moved prefix; SEXTANT_DATA_DIR for a program
    with no data beside it."""
    sextant = os.path.join(args.prefix, "bin", "sextant")
    data = os.path.join(args.prefix, "share", "sextant")
    scenario = os.path.join(data, "scenarios", "fig11_frameless_2d.yaml")
    env = {k: v for k, v in os.environ.items() if k != "SEXTANT_DATA_DIR"}

    sim_out = os.path.join(args.work, "sim")
    run([sextant, "sim", scenario, "--out", sim_out, "--quiet"], env=env)
    check(summary(sim_out)["converged"], f"sim did not converge: {summary(sim_out)}")
    check(os.path.exists(os.path.join(sim_out, "run.png")), "sim drew no run.png")

    run_out = os.path.join(args.work, "run")
    run([sextant, "run", scenario, "--out", run_out, "--domain", str(args.domain), "--quiet"],
        env=env, timeout=180)
    s = summary(run_out)
    check(s["converged"] and s["mode"] == "lockstep" and s["agents"] == 4, f"run: {s}")
    with open(os.path.join(run_out, "trajectory.csv"), "rb") as a, \
            open(os.path.join(sim_out, "trajectory.csv"), "rb") as b:
        check(a.read() == b.read(), "lockstep run from the prefix differs from its sim")
    png = os.path.join(run_out, "run.png")
    check(os.path.exists(png), "run drew no run.png")

    os.remove(png)
    run([sextant, "plot", run_out], env=env)
    check(os.path.exists(png), "plot drew no run.png")

    formation = os.path.join(data, "formations", "fig6_bowtie.yaml")
    picture = os.path.join(args.work, "bowtie.png")
    run([sextant, "analyze", formation, "--plot", picture], env=env)
    check(os.path.exists(picture), "analyze --plot drew nothing")

    # A copy of the program alone, no share/sextant beside it: its data only through
    # SEXTANT_DATA_DIR.
    lonely = os.path.join(args.work, "lonely", "bin")
    os.makedirs(lonely)
    shutil.copy2(sextant, lonely)
    lonely_sextant = os.path.join(lonely, "sextant")
    picture = os.path.join(args.work, "lonely.png")
    output = run([lonely_sextant, "analyze", formation, "--plot", picture], expect=1, env=env)
    check(not os.path.exists(picture) and "SEXTANT_DATA_DIR" in output,
          "without its data directory the program should say so and draw nothing:\n" + output)
    run([lonely_sextant, "analyze", formation, "--plot", picture],
        env=dict(env, SEXTANT_DATA_DIR=data))
    check(os.path.exists(picture), "SEXTANT_DATA_DIR did not lead to the plot scripts")


def norms(field):
    values = [float(x) for x in field.split()] if field else []
    return sum(x * x for x in values) ** 0.5


def case_custom_law(args):
    """examples/custom_law built against the prefix with find_package(sextant), run as every
    agent of the gallery's Fig. 12 in lockstep: converges, every command within its bounds,
    the bounds reached (the law is the example's, not the paper's)."""
    build = os.path.join(args.work, "example-build")
    generator = ["-G", "Ninja"] if shutil.which("ninja") else []
    run([args.cmake, "-S", args.example, "-B", build, *generator, "-DCMAKE_BUILD_TYPE=Release",
         "-DCMAKE_PREFIX_PATH=" + args.prefix])
    with open(os.path.join(build, "CMakeCache.txt")) as f:
        found = [line.strip() for line in f if line.startswith("sextant_DIR:")]
    check(found == ["sextant_DIR:PATH=" + os.path.join(args.prefix, "lib", "cmake", "sextant")],
          f"find_package(sextant) found {found}, expected the prefix {args.prefix}")
    run([args.cmake, "--build", build, "-j2"], timeout=600)
    program = os.path.join(build, "sextant-agent-saturated")
    check(os.access(program, os.X_OK), f"{program} was not built")

    sextant = os.path.join(args.prefix, "bin", "sextant")
    scenarios = os.path.join(args.prefix, "share", "sextant", "scenarios")
    out = os.path.join(args.work, "run")
    run([sextant, "run", os.path.join(scenarios, "fig12_frameless_3d.yaml"), "--out", out,
         "--domain", str(args.domain), "--agent-program", program, "--record-commands",
         "--no-plot", "--quiet"], timeout=180)
    s = summary(out)
    check(s["converged"] and s["agents_lost"] == [] and s["mode"] == "lockstep",
          f"the custom law did not converge: {s}")
    v_max = w_max = 1.0  # the program's defaults
    largest_v = largest_w = 0.0
    with open(os.path.join(out, "commands.csv")) as f:
        check(next(f).strip() == "step,stage,agent,v_B,w_B", "commands.csv header")
        for line in f:
            _, _, _, v, w = line.rstrip("\n").split(",")
            largest_v, largest_w = max(largest_v, norms(v)), max(largest_w, norms(w))
    check(largest_v <= v_max * (1 + 1e-12) and largest_w <= w_max * (1 + 1e-12),
          f"a command exceeds its bound: |v| {largest_v}, |w| {largest_w}")
    check(largest_v > v_max * (1 - 1e-9), f"|v| never reached its bound ({largest_v}): the "
                                          "paper's law, not the example's, ran?")
    print(f"custom law: converged, final bearing error {s['final_bearing_error']:.3g}, "
          f"largest |v| {largest_v:.6g}, |w| {largest_w:.6g}")

    # A scenario under the global law (8), which the example does not implement: each agent
    # exits 2 naming the law, and the run fails (1) saying so, without waiting out the start.
    out = os.path.join(args.work, "global")
    output = run([sextant, "run", os.path.join(scenarios, "fig10_global_3d.yaml"), "--out",
                  out, "--domain", str(args.domain), "--agent-program", program, "--no-plot",
                  "--start-timeout", "60"], expect=1, timeout=60)
    check("every agent process exited by itself" in output and "code 2: agents 0" in output,
          "the run should name the agents' exit:\n" + output)
    with open(os.path.join(out, "logs", "agent-0.log")) as f:
        log = f.read()
    check("frameless" in log, "agent 0's log should say which law it implements:\n" + log)


PYTHON_CHECK = """
import json, os, sys
import sextant
prefix = sys.argv[1]
inside = lambda path: os.path.commonpath([os.path.realpath(path), prefix]) == prefix
assert inside(sextant.__file__), sextant.__file__
assert inside(sextant.data_dir()), sextant.data_dir()
scenario = os.path.join(sextant.data_dir(), "scenarios", "fig11_frameless_2d.yaml")
run = sextant.simulate(sextant.load_scenario(scenario))
assert run.converged, run.summary
distributed = sextant.read_run(sys.argv[2])
assert distributed.summary["mode"] == "lockstep", distributed.summary
assert distributed.positions.tobytes() == run.positions.tobytes(), "run != simulate"
assert distributed.attitudes.tobytes() == run.attitudes.tobytes(), "run != simulate"
print(json.dumps({"module": sextant.__file__, "rows": len(run.t)}))
"""


def case_python(args):
    """`import sextant` from the moved prefix (PYTHONPATH=P/lib/python3/dist-packages, Debian's
    python3): the package and its data found inside it; a lockstep run whose every agent is the
    Python law (examples/python_law, copied out) equals the module's in-process simulate."""
    sextant = os.path.join(args.prefix, "bin", "sextant")
    data = os.path.join(args.prefix, "share", "sextant")
    scenario = os.path.join(data, "scenarios", "fig11_frameless_2d.yaml")
    env = {k: v for k, v in os.environ.items() if k not in ("SEXTANT_DATA_DIR", "PYTHONPATH")}
    env["PYTHONPATH"] = os.path.join(args.prefix, "lib", "python3", "dist-packages")
    run(["/usr/bin/python3", "-c", "import sextant"], env=env)
    out = os.path.join(args.work, "python-law")
    run([sextant, "run", scenario, "--out", out, "--no-plot", "--quiet", "--domain",
         str(args.domain), "--agent-program", args.law], env=env)
    with open(os.path.join(out, "logs", "agent-0.log")) as f:
        log = f.read()
    check(os.path.basename(args.law) + ": law in Python" in log,
          "agent 0 was not the Python law:\n" + log)
    print(run(["/usr/bin/python3", "-c", PYTHON_CHECK, os.path.realpath(args.prefix), out],
              env=env))


CASES = {"relocatable": case_relocatable, "custom_law": case_custom_law, "python": case_python}


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("case", choices=sorted(CASES))
    parser.add_argument("--prefix", required=True)
    parser.add_argument("--work", required=True)
    parser.add_argument("--domain", type=int, required=True)
    parser.add_argument("--hidden", nargs="*", default=[])
    parser.add_argument("--example")
    parser.add_argument("--cmake")
    parser.add_argument("--law")
    args = parser.parse_args()
    os.environ["SEXTANT_DOMAIN"] = str(args.domain)
    try:
        check_hidden(args.hidden)
        CASES[args.case](args)
    except (Failure, subprocess.TimeoutExpired) as e:
        print(f"FAIL {args.case}: {e}", flush=True)
        return 1
    print(f"PASS {args.case}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
