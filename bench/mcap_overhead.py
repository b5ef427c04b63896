#!/usr/bin/env python3
"""What recording run.mcap costs a run (docs/performance.md, "Recording"): `sextant sim` and a
lockstep `sextant run` of one N-agent formation recorded every step, each with run.mcap and
with --no-mcap, in turn (A B A B ...) so that both see the same machine; and the file's size
against the CSVs it accompanies.

  sim: the whole command's wall and CPU time (the recording thread's CPU included)
  run: summary.json's step_wall_us (the world's step: sensing out, every command back,
       integrate, record) and exchange_p50_us, the median exchange

usage: mcap_overhead.py --sextant BIN [--agents 256] [--steps 1000] [--run-steps 300]
                        [--repeats 3] [--domain 83] [--no-run] [--before BIN] [--work DIR]

--before BIN: another build (e.g. of an earlier commit) in the same alternation, with run.mcap:
its times and its file's size beside BIN's (A B C A B C ...; for `run` too unless --no-run).
Each BIN must find its share/sextant (a build tree's coordinator/sextant, or an installed one).
`sextant run` starts DDS participants on --domain: take the machine-wide lock around it
(flock /tmp/sextant-dds.lock python3 bench/mcap_overhead.py ...).
"""
import argparse
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time


def timed(command):
    """Wall and CPU (user + sys of the children) seconds of one command."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.monotonic()
    result = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    wall = time.monotonic() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if result.returncode not in (0, 1):  # 1: not converged is a result, not a failure
        sys.exit(f"{' '.join(command)} failed:\n{result.stdout}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def sizes(out):
    csv = sum(os.path.getsize(os.path.join(out, n)) for n in ("trajectory.csv", "errors.csv"))
    mcap = os.path.join(out, "run.mcap")
    return csv, os.path.getsize(mcap) if os.path.exists(mcap) else 0


def median(values):
    return statistics.median(values) if values else float("nan")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--sextant", required=True)
    parser.add_argument("--agents", type=int, default=256)
    parser.add_argument("--steps", type=int, default=1000, help="steps of the sim runs")
    parser.add_argument("--run-steps", type=int, default=300, help="steps of the lockstep runs")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--domain", type=int, default=83)
    parser.add_argument("--no-run", action="store_true", help="sim only (no DDS)")
    parser.add_argument("--before", help="an earlier build to compare with, in the same run")
    parser.add_argument("--work", help="working directory (default: a temporary one)")
    args = parser.parse_args()
    work = args.work or tempfile.mkdtemp(prefix="sextant-mcap-overhead-")
    os.makedirs(work, exist_ok=True)
    n = args.agents
    scenarios = {}
    for name, steps in (("sim", args.steps), ("run", args.run_steps)):
        scenario = os.path.join(work, f"{name}.yaml")
        subprocess.run([args.sextant, "generate", "henneberg", "-n", str(n), "-d", "3", "--seed",
                        "1", "--out", os.path.join(work, f"f{n}.yaml"), "--scenario", scenario,
                        "--duration", str(steps * 0.01), "--record-every", "1"],
                       check=True, stdout=subprocess.DEVNULL)
        scenarios[name] = scenario
    print(f"load average before: {os.getloadavg()}")

    # variant: (binary, extra arguments)
    variants = {"mcap": (args.sextant, []), "no-mcap": (args.sextant, ["--no-mcap"])}
    if args.before:
        variants["before"] = (args.before, [])
    sim = {variant: [] for variant in variants}
    for _ in range(args.repeats):
        for variant, (binary, extra) in variants.items():
            out = os.path.join(work, "sim-" + variant)
            sim[variant].append(timed([binary, "sim", scenarios["sim"], "--out", out,
                                       "--no-plot", "--quiet", *extra]))
    rows = {"sim": {}}
    for variant, runs in sim.items():
        rows["sim"][variant] = {"wall_s": median([w for w, _ in runs]),
                                "cpu_s": median([c for _, c in runs])}
    for variant in [v for v in variants if v != "no-mcap"]:
        csv, mcap = sizes(os.path.join(work, "sim-" + variant))
        prefix = "" if variant == "mcap" else variant + "_"
        rows["sim"][prefix + "wall_ratio"] = (rows["sim"][variant]["wall_s"] /
                                              rows["sim"]["no-mcap"]["wall_s"])
        rows["sim"][prefix + "cpu_ratio"] = (rows["sim"][variant]["cpu_s"] /
                                             rows["sim"]["no-mcap"]["cpu_s"])
        rows["sim"][prefix + "csv_bytes"], rows["sim"][prefix + "mcap_bytes"] = csv, mcap
        rows["sim"][prefix + "size_ratio"] = mcap / csv

    if not args.no_run:
        run = {variant: [] for variant in variants}
        for _ in range(args.repeats):
            for variant, (binary, extra) in variants.items():
                out = os.path.join(work, "run-" + variant)
                shutil.rmtree(out, ignore_errors=True)
                timed([binary, "run", scenarios["run"], "--out", out, "--no-plot",
                       "--quiet", "--domain", str(args.domain), *extra])
                with open(os.path.join(out, "summary.json")) as f:
                    s = json.load(f)
                run[variant].append((s["step_wall_us"], s["exchange_p50_us"]))
        rows["run"] = {}
        for variant, runs in run.items():
            rows["run"][variant] = {"step_wall_us": median([a for a, _ in runs]),
                                    "exchange_p50_us": median([b for _, b in runs]),
                                    "step_wall_us_each": [a for a, _ in runs]}
        for variant in [v for v in variants if v != "no-mcap"]:
            csv, mcap = sizes(os.path.join(work, "run-" + variant))
            prefix = "" if variant == "mcap" else variant + "_"
            rows["run"][prefix + "step_ratio"] = (rows["run"][variant]["step_wall_us"] /
                                                  rows["run"]["no-mcap"]["step_wall_us"])
            rows["run"][prefix + "csv_bytes"], rows["run"][prefix + "mcap_bytes"] = csv, mcap
            rows["run"][prefix + "size_ratio"] = mcap / csv
    print(f"load average after: {os.getloadavg()}")
    print(json.dumps(rows, indent=2))
    if not args.work:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
