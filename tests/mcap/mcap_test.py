#!/usr/bin/env python3
"""run.mcap of `sim`, `run` and `campaign`, read by an independent reader (docs/recording.md).

Each case runs the real `sextant` and hands the files to tests/mcap/check_run.js, which reads
them with the MCAP project's own reader (@mcap/core), validates the JSON messages against
Foxglove's published schemas and decodes the /dds channels with Foxglove's IDL parser and CDR
reader, comparing every value with the run's CSVs. Cases without DDS carry the ctest label
cli; those that start `sextant run` are integration;dds, each on its own domain, and clean up
as dds_runtime_test.py's cases do (its helpers are used here).

usage: mcap_test.py CASE --sextant BIN --source-dir DIR --work DIR [--domain D] [--node NODE]
"""
import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "integration"))
sys.path.insert(0, os.path.join(HERE, "..", "support"))
import dds_runtime_test as dds  # noqa: E402  (the run helpers: watched_run, RunWatcher, ...)
from dds_runtime_test import Failure, check  # noqa: E402
from shm_files import remove_stale_ports  # noqa: E402

FIG12 = "deploy/scenarios/fig12_frameless_3d.yaml"
FIG09 = "deploy/scenarios/fig09_global_2d.yaml"
# Faults that change the agents' status: a kill with its restart, a freeze, sensing drops.
STATUS_FAULTS = """
faults:
  - {at: 1.0, kill: 3, restart_after: 0.5}
  - {at: 2.0, until: 2.5, freeze: 5}
  - {at: 0.5, until: 3.0, drop: 0.2, topic: sensing}
"""


def node_check(args, *command):
    """check_run.js COMMAND ...: its JSON facts; a failed check fails with its reasons."""
    script = os.path.join(HERE, "check_run.js")
    result = subprocess.run([args.node, script, *command], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, timeout=600)
    if result.returncode == 2 and "is missing" in result.stderr:
        raise Failure("the tests' MCAP reader is not installed: " + result.stderr.strip())
    check(result.returncode == 0,
          f"check_run.js {' '.join(command)} failed:\n{result.stderr}{result.stdout}")
    return json.loads(result.stdout.strip().splitlines()[-1])


def sextant(args, *argv, timeout=300):
    return subprocess.run([args.sextant, *argv], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                          text=True, timeout=timeout)


def sim(args, scenario, out, *extra):
    result = sextant(args, "sim", scenario, "--out", out, "--quiet", *extra)
    check(result.returncode == 0, f"sextant sim {scenario} failed:\n{result.stdout}")


def scenario_file(args, name, base=FIG12, integration=None, extra=""):
    with open(os.path.join(args.source_dir, base)) as f:
        text = f.read()
    if integration is not None:
        lines = [("integration: " + integration) if line.startswith("integration:") else line
                 for line in text.splitlines()]
        check(any(line.startswith("integration: " + integration) for line in lines),
              f"{base} has no one-line integration block")
        text = "\n".join(lines) + "\n"
    path = os.path.join(args.work, name + ".yaml")
    with open(path, "w") as f:
        f.write(text + extra)
    return path


def read(path):
    with open(path, "rb") as f:
        return f.read()


def csv_bytes(out):
    return sum(os.path.getsize(os.path.join(out, n)) for n in ("trajectory.csv", "errors.csv"))


# --- cases without DDS (label cli) ---------------------------------------------------------

def case_sim(args):
    """`sim` of the 3-D law (19) and 2-D law (8) gallery scenarios, of faults that change the
    agents' status, and of a recording period: every file valid, every value the CSV's; the
    fig12 file at most half the size of its CSVs."""
    runs = {
        "fig12": os.path.join(args.source_dir, FIG12),
        "fig09": os.path.join(args.source_dir, FIG09),
        "faults": scenario_file(args, "faults", integration="{dt: 0.01, duration: 4.0}",
                                extra=STATUS_FAULTS),
        "every7": scenario_file(args, "every7",
                                integration="{dt: 0.01, duration: 3.0, record_every: 7}"),
    }
    for name, scenario in runs.items():
        out = os.path.join(args.work, name)
        sim(args, scenario, out, "--no-plot")
        facts = node_check(args, "check", out)
        print(f"{name}: {facts}")
        if name == "fig12":
            ratio = os.path.getsize(os.path.join(out, "run.mcap")) / csv_bytes(out)
            check(ratio <= 0.5, f"fig12: run.mcap is {ratio:.3f} of the CSVs (at most 0.5)")
            check(facts["chunks"] >= 4, f"fig12: {facts['chunks']} chunks (the seek needs several)")
        if name == "faults":
            # kill/restart of 3 and the freeze of 5 on top of every agent ready at t = 0
            check(facts["status"] == 8 + 4, f"faults: {facts['status']} status messages")
        if name == "every7":
            check(facts["rows"] == 300 // 7 + 2, f"record_every 7: {facts['rows']} rows")


def case_no_mcap(args):
    """--no-mcap writes no run.mcap (and removes one an earlier run left), and the CSV and
    JSON outputs are the same bytes with and without the recording."""
    scenario = os.path.join(args.source_dir, FIG12)
    with_mcap, without = os.path.join(args.work, "with"), os.path.join(args.work, "without")
    sim(args, scenario, with_mcap, "--no-plot")
    sim(args, scenario, without, "--no-plot")
    check(os.path.exists(os.path.join(without, "run.mcap")), "sim wrote no run.mcap")
    sim(args, scenario, without, "--no-plot", "--no-mcap")
    check(not os.path.exists(os.path.join(without, "run.mcap")),
          "--no-mcap left a run.mcap in --out")
    for name in ("trajectory.csv", "errors.csv", "events.jsonl", "summary.json"):
        check(read(os.path.join(with_mcap, name)) == read(os.path.join(without, name)),
              f"{name} differs with and without run.mcap")


def case_campaign(args):
    """`campaign` writes one run.mcap per combination (none with --no-mcap)."""
    base = scenario_file(args, "base", integration="{dt: 0.01, duration: 2.0}")
    out = os.path.join(args.work, "campaign")
    result = sextant(args, "campaign", base, "--vary", "control.gain=0.5,1.0",
                     "--vary", "noise.bearing_std_deg=0,1", "--out", out, "--quiet",
                     "--no-plot")
    check(result.returncode == 0, f"campaign failed:\n{result.stdout}")
    runs = sorted(os.listdir(os.path.join(out, "runs")))
    check(runs == ["000", "001", "002", "003"], f"campaign runs: {runs}")
    for run in runs:
        node_check(args, "check", os.path.join(out, "runs", run))
    out = os.path.join(args.work, "campaign-no-mcap")
    result = sextant(args, "campaign", base, "--vary", "control.gain=0.5,1.0", "--out", out,
                     "--quiet", "--no-plot", "--no-mcap")
    check(result.returncode == 0, f"campaign --no-mcap failed:\n{result.stdout}")
    for run in os.listdir(os.path.join(out, "runs")):
        check(not os.path.exists(os.path.join(out, "runs", run, "run.mcap")),
              f"campaign --no-mcap wrote runs/{run}/run.mcap")


def case_bad_out(args):
    """An --out that cannot be made or written: exit 2, a message naming it, nothing started
    (for `run`: no process of the run ever seen on its domain, no logs directory)."""
    blocker = os.path.join(args.work, "a-file")
    with open(blocker, "w") as f:
        f.write("not a directory\n")
    scenario = os.path.join(args.source_dir, FIG12)
    commands = [["sim", scenario, "--quiet"], ["campaign", scenario, "--vary",
                                              "control.gain=1", "--quiet"]]
    if args.domain is not None:
        commands.append(["run", scenario, "--quiet", "--domain", str(args.domain)])
    for bad in (os.path.join(blocker, "out"), "/sys/kernel/sextant-test-out", blocker):
        for command in commands:
            watcher = dds.RunWatcher(args.domain) if command[0] == "run" else None
            if watcher:
                watcher.start()
            started = time.time()
            result = sextant(args, *command, "--out", bad, timeout=60)
            if watcher:
                watcher.stop()
                check(not watcher.pids, f"run --out {bad} started processes: {watcher.pids}")
            check(result.returncode == 2 and bad in result.stdout and "--out" in result.stdout,
                  f"{command[0]} --out {bad}: exit {result.returncode}\n{result.stdout}")
            check(time.time() - started < 30, f"{command[0]} --out {bad} took long to refuse")
    check(not os.path.exists("/sys/kernel/sextant-test-out"), "made /sys/kernel/sextant-test-out")


def case_plot(args):
    """`sextant plot DIR` from run.mcap alone (the CSVs and even summary.json removed) draws
    the same picture as from the CSVs; a directory with neither is refused (exit 2)."""
    out = os.path.join(args.work, "fig11")
    sim(args, os.path.join(args.source_dir, "deploy/scenarios/fig11_frameless_2d.yaml"), out,
        "--format", "svg")
    from_csv = read(os.path.join(out, "run.svg"))
    for name in ("trajectory.csv", "errors.csv", "run.svg"):
        os.remove(os.path.join(out, name))
    result = sextant(args, "plot", out, "--format", "svg")
    check(result.returncode == 0, f"plot from run.mcap failed:\n{result.stdout}")
    check(read(os.path.join(out, "run.svg")) == from_csv,
          "the picture from run.mcap differs from the one from the CSVs")
    os.remove(os.path.join(out, "summary.json"))
    os.remove(os.path.join(out, "run.svg"))
    result = sextant(args, "plot", out, "--format", "svg")
    check(result.returncode == 0 and read(os.path.join(out, "run.svg")) == from_csv,
          f"plot from run.mcap without summary.json:\n{result.stdout}")
    os.remove(os.path.join(out, "run.mcap"))
    result = sextant(args, "plot", out)
    check(result.returncode == 2 and "no run.mcap" in result.stdout,
          f"plot of a directory without CSVs or run.mcap: {result.returncode}\n{result.stdout}")


# --- cases that start `sextant run` (label integration;dds, their own domain) -------------

def case_run_lockstep(args):
    """A lockstep run of fig12 (and one with faults that change the agents' status): its
    file valid with the DDS exchange (decoded by Foxglove's IDL reader, the bearings those of
    the CSV's poses), and equal to `sim`'s on every channel sim has; --no-mcap writes none."""
    plain = scenario_file(args, "plain", integration="{dt: 0.01, duration: 5.0}")
    faults = scenario_file(args, "faults", integration="{dt: 0.01, duration: 4.0}",
                           extra=STATUS_FAULTS)
    idl = os.path.join(args.source_dir, "idl")
    for name, scenario, noiseless in (("plain", plain, True), ("faults", faults, False)):
        run_out, sim_out = os.path.join(args.work, name + "-run"), os.path.join(args.work, name + "-sim")
        dds.watched_run(args, scenario, run_out)
        sim(args, scenario, sim_out, "--no-plot")
        check(read(os.path.join(run_out, "trajectory.csv")) ==
              read(os.path.join(sim_out, "trajectory.csv")), f"{name}: run differs from sim")
        extra = ["--noiseless"] if noiseless else []
        facts = node_check(args, "check", run_out, "--dds", "--idl-dir", idl, *extra)
        print(f"{name} run: {facts}")
        equal = node_check(args, "equal", run_out, sim_out)
        print(f"{name} equal: {equal}")
        if name == "faults":
            check(equal["compared"]["/status"] == 8 + 4, f"faults: /status {equal}")
            check(equal["compared"]["/events"] >= 4, f"faults: /events {equal}")
    out = os.path.join(args.work, "no-mcap")
    dds.watched_run(args, plain, out, "--no-mcap")
    check(not os.path.exists(os.path.join(out, "run.mcap")), "run --no-mcap wrote run.mcap")
    check(os.path.exists(os.path.join(out, "summary.json")), "run --no-mcap: no summary")


def case_run_killed_world(args):
    """The world killed by SIGKILL mid-run: run.mcap keeps every complete chunk, which the
    MCAP project's own reader reads linearly (only the unfinished tail is lost: at most the
    chunk being filled, and the rows in it), and `sextant plot` draws from it alone."""
    scenario = scenario_file(args, "long", integration="{dt: 0.01, duration: 600.0}")
    out = os.path.join(args.work, "run")
    mcap = os.path.join(out, "run.mcap")
    watcher = dds.RunWatcher(args.domain)
    watcher.start()
    process = dds.start_run(args, scenario, out)
    dds.wait_for_event(out, "all_matched", timeout=60)
    # Until a few chunks are in the file (a chunk is written at the latest a second after
    # its first message: docs/recording.md).
    deadline = time.time() + 60
    while time.time() < deadline and (not os.path.exists(mcap) or os.path.getsize(mcap) < 600_000):
        time.sleep(0.2)
    check(os.path.exists(mcap) and os.path.getsize(mcap) >= 600_000,
          "run.mcap did not grow while the run ran")
    worlds = [pid for pid, argv in dds.run_processes(args.domain).items()
              if os.path.basename(argv[0]) == "sextant-world"]
    check(len(worlds) == 1, f"world processes: {worlds}")
    os.kill(worlds[0], signal.SIGKILL)  # the world of our own run, by its pid
    code, output = dds.finish_run(process, timeout=90)
    watcher.stop()
    check(code != 0, f"a run whose world was killed exited {code}")
    dds.assert_nothing_left(watcher, args.domain)
    facts = node_check(args, "truncated", out)
    print(f"killed world: {facts}")
    # Only the unfinished tail: the chunk being written (at most 4 MiB, docs/recording.md).
    check(facts["tail_bytes"] < 4 * 1024 * 1024, f"{facts['tail_bytes']} bytes unread")
    check(facts["rows"] > 0, "no row recovered")
    # The C++ reader recovers the same rows (its scan) and plots them with the CSVs gone.
    for name in ("trajectory.csv", "errors.csv"):
        os.remove(os.path.join(out, name))
    result = sextant(args, "plot", out, "--format", "svg")
    check(result.returncode == 0, f"plot of the killed world's run.mcap failed:\n{result.stdout}")
    with open(os.path.join(out, "run.svg")) as f:
        check(f.read().count('id="trajectory-') == 8, "the picture has no trajectory of 8 agents")


CASES = {
    "sim": case_sim,
    "no_mcap": case_no_mcap,
    "campaign": case_campaign,
    "bad_out": case_bad_out,
    "plot": case_plot,
    "run_lockstep": case_run_lockstep,
    "run_killed_world": case_run_killed_world,
}


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("case", choices=sorted(CASES))
    parser.add_argument("--sextant", required=True)
    parser.add_argument("--source-dir", required=True)
    parser.add_argument("--work", required=True)
    parser.add_argument("--domain", type=int, help="DDS domain of the cases that run `run`")
    parser.add_argument("--node", default="node", help="the Node.js interpreter")
    args = parser.parse_args()
    args.work = os.path.join(args.work, args.case)
    shutil.rmtree(args.work, ignore_errors=True)
    os.makedirs(args.work)
    os.environ.pop("SEXTANT_DOMAIN", None)
    if shutil.which(args.node) is None:
        print(f"FAIL {args.case}: no Node.js interpreter {args.node} (deploy/install-deps.sh)")
        return 1
    if not os.path.isdir(os.path.join(HERE, "node_modules")):
        print(f"FAIL {args.case}: {HERE}/node_modules is missing: install the tests' MCAP "
              "reader with `npm ci --prefix tests/mcap` (deploy/install-deps.sh does)")
        return 1
    if args.domain is not None:
        remove_stale_ports(args.domain)
    started = time.time()
    try:
        CASES[args.case](args)
    except Failure as e:
        print(f"FAIL {args.case}: {e}")
        return 1
    print(f"PASS {args.case} ({time.time() - started:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
