#!/usr/bin/env python3
"""Runs of `sextant run` in a row, counting how each process of each run ended (issue 20's
"no abort" target; docs/reliability.md, "Aborts over many runs").

Each run is a generated 3-D Henneberg formation (`sextant generate henneberg`), realtime by
default. A run passes when `sextant run` exits with the code the run earned (0, or 1 for
--crash: an agent lost for good), its summary.json is written, no process of it ended by a
signal that nobody sent it (logs/exits.jsonl, written by the launcher) and none was ended by a
signal while leaving after its outputs were complete (the line common/app prints then). With
--crash, one agent's process is SIGKILLed (by this script, by its pid) one second into the run,
as a crash would end it.

usage: abort_campaign.py --sextant BUILD/coordinator/sextant --runs 200 --agents 64
           --duration 5 [--mode realtime|lockstep] [--crash] [--secure] --domain 57
           --work /tmp/abort-campaign [--json OUT.json]
Run it on its own domain (below 102) and, on a shared machine, under the lock the tests use.
"""
import argparse
import json
import os
import signal
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from dds_runtime_test import run_processes  # noqa: E402

FATAL = {signal.SIGABRT: "SIGABRT", signal.SIGSEGV: "SIGSEGV", signal.SIGBUS: "SIGBUS",
         signal.SIGFPE: "SIGFPE", signal.SIGILL: "SIGILL"}
CAUGHT = "after its outputs were complete"


def agent_pid(domain, agent):
    """The pid of agent `agent`'s process on `domain` (dds_runtime_test's scan of /proc)."""
    for pid, argv in run_processes(domain).items():
        if (os.path.basename(argv[0]) == "sextant-agent" and "--agent" in argv and
                argv[argv.index("--agent") + 1] == str(agent)):
            return pid
    return None


def wait_for_event(out, name, timeout):
    deadline = time.time() + timeout
    path = os.path.join(out, "events.jsonl")
    while time.time() < deadline:
        try:
            with open(path) as f:
                if any(json.loads(line).get("event") == name for line in f if line.strip()):
                    return True
        except (OSError, ValueError):
            pass
        time.sleep(0.05)
    return False


def one_run(args, scenario, k):
    out = os.path.join(args.work, f"run-{k:04d}")
    command = [args.sextant, "run", scenario, "--out", out, "--domain", str(args.domain),
               "--no-plot", "--quiet"]
    if args.secure:
        command.append("--secure")
    started = time.time()
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                               text=True)
    killed = None
    if args.crash:
        if wait_for_event(out, "all_matched", 120):
            time.sleep(1.0)
            killed = agent_pid(args.domain, args.agents // 2)
            if killed:
                os.kill(killed, signal.SIGKILL)  # a process of our own run, by its pid
    try:
        output, _ = process.communicate(timeout=600)
    except subprocess.TimeoutExpired:
        process.kill()  # our own child, by its pid
        output, _ = process.communicate()
        return {"run": k, "ok": False, "why": "timed out", "output": output[-2000:]}
    wall = time.time() - started
    result = {"run": k, "exit": process.returncode, "wall_s": round(wall, 2)}
    expected = 1 if args.crash else 0
    problems = []
    if process.returncode != expected:
        problems.append(f"exit {process.returncode}, earned {expected}")
    if not os.path.exists(os.path.join(out, "summary.json")):
        problems.append("no summary.json")
    ended = []
    try:
        with open(os.path.join(out, "logs", "exits.jsonl")) as f:
            ended = [json.loads(line) for line in f if line.strip()]
    except OSError:
        problems.append("no logs/exits.jsonl")
    crashed = [e for e in ended if e.get("by") == "itself" and
               not (killed and e["pid"] == killed and e["signal"] == signal.SIGKILL)]
    if crashed:
        problems.append(f"crashed: {crashed}")
    result["signals"] = sorted({FATAL.get(e["signal"], str(e["signal"])) for e in crashed})
    caught = []
    logs = os.path.join(out, "logs")
    for name in sorted(os.listdir(logs)) if os.path.isdir(logs) else []:
        if name.endswith(".log"):
            with open(os.path.join(logs, name), errors="replace") as f:
                if CAUGHT in f.read():
                    caught.append(name)
    if CAUGHT in output:
        caught.append("world (launcher output)")
    result["caught_while_leaving"] = caught
    assertions = sorted({line.strip() for line in output.splitlines() if "Assertion" in line})
    result["assertions"] = assertions
    result["ok"] = not problems
    if problems:
        result["why"] = "; ".join(problems)
        result["output"] = output[-3000:]
    elif not args.keep:
        subprocess.run(["rm", "-rf", out], check=False)
    return result


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--sextant", required=True)
    parser.add_argument("--runs", type=int, default=200)
    parser.add_argument("--agents", type=int, default=64)
    parser.add_argument("--duration", type=float, default=5.0)
    parser.add_argument("--mode", choices=["realtime", "lockstep"], default="realtime")
    parser.add_argument("--crash", action="store_true")
    parser.add_argument("--secure", action="store_true")
    parser.add_argument("--domain", type=int, required=True)
    parser.add_argument("--work", required=True)
    parser.add_argument("--json")
    parser.add_argument("--keep", action="store_true", help="keep every run's directory")
    args = parser.parse_args()
    os.makedirs(args.work, exist_ok=True)
    formation = os.path.join(args.work, "formation.yaml")
    scenario = os.path.join(args.work, "scenario.yaml")
    subprocess.run([args.sextant, "generate", "henneberg", "--agents", str(args.agents),
                    "--dimension", "3", "--seed", "1", "--out", formation, "--scenario",
                    scenario, "--duration", str(args.duration), "--record-every", "100"],
                   check=True, stdout=subprocess.DEVNULL)
    with open(scenario, "a") as f:
        f.write(f"\nruntime: {{mode: {args.mode}}}\n")
    results = []
    started = time.time()
    load = os.getloadavg()
    for k in range(args.runs):
        r = one_run(args, scenario, k)
        results.append(r)
        flag = "ok" if r["ok"] else "FAILED: " + r.get("why", "")
        print(f"run {k + 1}/{args.runs}: exit {r.get('exit')} {r.get('wall_s', '')} s "
              f"{flag}", flush=True)
        if not r["ok"] and "output" in r:
            print(r["output"], flush=True)
    failed = [r for r in results if not r["ok"]]
    report = {
        "runs": args.runs, "agents": args.agents, "duration_s": args.duration,
        "mode": args.mode, "crash": args.crash, "secure": args.secure,
        "failed": len(failed),
        "ended_by_a_signal": sum(1 for r in results if r.get("signals")),
        "caught_while_leaving": sum(len(r.get("caught_while_leaving", [])) for r in results),
        "assertions": sorted({a for r in results for a in r.get("assertions", [])}),
        "wall_s": round(time.time() - started, 1),
        "load_average_at_start": [round(x, 2) for x in load],
        "load_average_at_end": [round(x, 2) for x in os.getloadavg()],
    }
    print(json.dumps(report, indent=2))
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"report": report, "runs": results}, f, indent=1)
    return 0 if not failed else 1


if __name__ == "__main__":
    sys.exit(main())
