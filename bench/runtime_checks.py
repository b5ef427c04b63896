#!/usr/bin/env python3
"""Long and large runs of `sextant run` that a benchmark program cannot hold (issue 20;
docs/reliability.md and docs/performance.md give the figures and these command lines):

  soak      the resident memory (VmRSS, /proc/PID/status) of the world and of every agent
            process, sampled every --every seconds while one run goes: growth after the first
            minute per process, and the largest; the run's own numbers from summary.json.
  fairness  how the late and missing commands of a realtime run spread over its agents
            (command_totals of events.jsonl): the worst agent's share against the mean.
  storm     `run --kill-processes` with K of N agents killed at once and restarted R s later:
            how long after its restart each came back (agent_back), and whether the run
            converged.

Every run is a generated 3-D Henneberg formation (`sextant generate henneberg`), on its own
domain (--domain, below 102). Results are printed as JSON (and written to --json).

  runtime_checks.py soak --sextant build/coordinator/sextant --agents 16 --mode realtime
      --duration 1800 --domain 93 --work /tmp/soak
  runtime_checks.py soak ... --agents 8 --mode lockstep --steps 1000000
  runtime_checks.py fairness ... --agents 64 --duration 60 --runs 5
  runtime_checks.py storm ... --agents 64 --kill 16 --at 5 --restart-after 1 --duration 30
"""
import argparse
import json
import os
import subprocess
import sys
import threading
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests",
                                "integration"))
from dds_runtime_test import run_processes  # noqa: E402


def processes_of(domain):
    """pid -> (name, agent or None) of the sextant-world / sextant-agent processes on `domain`
    (dds_runtime_test's scan of /proc, the one the tests use)."""
    found = {}
    for pid, argv in run_processes(domain).items():
        agent = int(argv[argv.index("--agent") + 1]) if "--agent" in argv else None
        found[pid] = (os.path.basename(argv[0]), agent)
    return found


def rss_kb(pid):
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
    except OSError:
        return None
    return None


def scenario(args, work, duration, dt=0.01, record_every=None, faults=""):
    formation = os.path.join(work, "formation.yaml")
    path = os.path.join(work, "scenario.yaml")
    command = [args.sextant, "generate", "henneberg", "--agents", str(args.agents),
               "--dimension", "3", "--seed", str(args.seed), "--out", formation, "--scenario",
               path, "--duration", repr(duration), "--dt", repr(dt)]
    if record_every:
        command += ["--record-every", str(record_every)]
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
    with open(path, "a") as f:
        f.write(f"\nruntime: {{mode: {args.mode}}}\n")
        if faults:
            f.write("faults:\n" + faults)
    return path


def run(args, path, out, *extra):
    command = [args.sextant, "run", path, "--out", out, "--domain", str(args.domain),
               "--no-plot", "--quiet", *extra]
    return subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def summary_of(out):
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def events_of(out):
    with open(os.path.join(out, "events.jsonl")) as f:
        return [json.loads(line) for line in f if line.strip()]


def soak(args):
    work = os.path.abspath(args.work)
    os.makedirs(work, exist_ok=True)
    if args.mode == "lockstep":
        duration = args.steps * 0.01
        record_every = max(1, args.steps // 1000)
    else:
        duration = args.duration
        record_every = 100  # a row a second at dt = 0.01
    path = scenario(args, work, duration, record_every=record_every)
    out = os.path.join(work, "run")
    samples = {}  # pid -> [(t, rss_kb)]
    names = {}
    done = threading.Event()

    def sampler():
        t0 = time.time()
        while not done.is_set():
            for pid, who in processes_of(args.domain).items():
                r = rss_kb(pid)
                if r is not None:
                    names[pid] = who
                    samples.setdefault(pid, []).append((time.time() - t0, r))
            done.wait(args.every)

    thread = threading.Thread(target=sampler, daemon=True)
    started = time.time()
    process = run(args, path, out)
    thread.start()
    output, _ = process.communicate()
    done.set()
    thread.join()
    wall = time.time() - started
    per_process = []
    for pid, series in samples.items():
        name, agent = names[pid]
        # From the first sample after the first minute of the run's steps (start-up excluded:
        # the world's all_matched is the start of the clock) to the last.
        if len(series) < 3:
            continue
        t_start = series[0][0]
        later = [(t, r) for t, r in series if t >= t_start + args.warmup]
        if len(later) < 2:
            continue
        per_process.append({
            "process": name if agent is None else f"agent {agent}", "pid": pid,
            "rss_first_mb": round(series[0][1] / 1024, 2),
            "rss_after_warmup_mb": round(later[0][1] / 1024, 2),
            "rss_last_mb": round(later[-1][1] / 1024, 2),
            "rss_max_mb": round(max(r for _, r in series) / 1024, 2),
            "growth_after_warmup_mb": round((later[-1][1] - later[0][1]) / 1024, 3),
            "largest_rise_after_warmup_mb": round(
                (max(r for _, r in later) - later[0][1]) / 1024, 3),
            # A step (a buffer grown once) or a slope (a leak): the growth over the second
            # half of the measured span alone.
            "growth_second_half_mb": round(
                (later[-1][1] - later[len(later) // 2][1]) / 1024, 3),
            "samples": len(series),
        })
    s = summary_of(out)
    agents = [p for p in per_process if p["process"].startswith("agent ")]
    world = [p for p in per_process if p["process"] == "sextant-world"]
    report = {
        "check": "soak", "mode": args.mode, "agents": args.agents, "exit": process.returncode,
        "steps": s["steps"], "wall_s": round(wall, 1), "step_wall_us": s.get("step_wall_us"),
        "warmup_s": args.warmup,
        "world": world[0] if world else None,
        "agents_growth_after_warmup_mb": {
            "max": max((p["growth_after_warmup_mb"] for p in agents), default=None),
            "mean": round(sum(p["growth_after_warmup_mb"] for p in agents) / len(agents), 3)
            if agents else None,
            "largest_rise": max((p["largest_rise_after_warmup_mb"] for p in agents),
                                default=None),
            "second_half_max": max((p["growth_second_half_mb"] for p in agents),
                                   default=None)},
        "agents_rss_last_mb": {"max": max((p["rss_last_mb"] for p in agents), default=None)},
        "outputs_mb": round(sum(os.path.getsize(os.path.join(out, f)) for f in os.listdir(out)
                                if os.path.isfile(os.path.join(out, f))) / 2**20, 2),
        "load_average_at_end": [round(x, 2) for x in os.getloadavg()],
    }
    if process.returncode != 0:
        report["output"] = output[-2000:]
    return report, per_process


def late_share(out):
    """Per agent late + stale + missing, from command_totals."""
    totals = [e for e in events_of(out) if e.get("event") == "command_totals"][-1]["agents"]
    return [a["late"] + a["stale"] + a["missing"] for a in totals]


def fairness(args):
    work = os.path.abspath(args.work)
    os.makedirs(work, exist_ok=True)
    path = scenario(args, work, args.duration, record_every=100)
    rows = []
    for k in range(args.runs):
        out = os.path.join(work, f"run-{k}")
        process = run(args, path, out)
        output, _ = process.communicate()
        s = summary_of(out)
        counts = late_share(out)
        mean = sum(counts) / len(counts)
        rows.append({"run": k, "exit": process.returncode,
                     "late_or_missing_fraction": s["late_or_missing_fraction"],
                     "mean_per_agent": round(mean, 1), "worst": max(counts),
                     "worst_agent": counts.index(max(counts)),
                     "worst_over_mean": round(max(counts) / mean, 2) if mean > 0 else None,
                     "achieved_rate_hz": s.get("achieved_rate_hz"),
                     "first_quarter_share": round(sum(counts[:len(counts) // 4]) /
                                                  max(1, sum(counts)), 3),
                     "last_quarter_share": round(sum(counts[-len(counts) // 4:]) /
                                                 max(1, sum(counts)), 3)})
        print(json.dumps(rows[-1]), flush=True)
    report = {"check": "fairness", "agents": args.agents, "duration_s": args.duration,
              "runs": rows,
              "worst_over_mean_max": max((r["worst_over_mean"] or 0) for r in rows),
              "load_average_at_end": [round(x, 2) for x in os.getloadavg()]}
    return report, rows


def storm(args):
    work = os.path.abspath(args.work)
    os.makedirs(work, exist_ok=True)
    victims = list(range(0, args.agents, max(1, args.agents // args.kill)))[:args.kill]
    faults = "".join(f"  - {{at: {args.at}, kill: {i}, restart_after: {args.restart_after}}}\n"
                     for i in victims)
    path = scenario(args, work, args.duration, record_every=10, faults=faults)
    out = os.path.join(work, "run")
    process = run(args, path, out, "--kill-processes")
    output, _ = process.communicate()
    ev = events_of(out)
    restart_t = args.at + args.restart_after
    back = {e["agent"]: e for e in ev if e.get("event") == "agent_back" and
            e.get("agent") in victims and e["t"] >= restart_t - 1e-9}
    restarted = {e["agent"]: e for e in ev if e.get("event") == "agent_restarted"}
    # Wall time from the restart (the world's event, scenario time) to agent_back: both are
    # events of the world; their unix_time is the wall clock when it noticed.
    delays = {}
    for i in victims:
        if i in back and i in restarted:
            delays[i] = round(back[i]["t"] - restarted[i]["t"], 3)
    s = summary_of(out)
    report = {"check": "storm", "agents": args.agents, "killed": victims,
              "at_s": args.at, "restart_after_s": args.restart_after, "exit": process.returncode,
              "back": len(delays), "back_after_restart_s": {
                  "max": max(delays.values(), default=None),
                  "min": min(delays.values(), default=None)},
              "not_back": [i for i in victims if i not in delays],
              "converged": s.get("converged"), "final_bearing_error": s.get("final_bearing_error"),
              "agents_lost": s.get("agents_lost"),
              "late_or_missing_fraction": s.get("late_or_missing_fraction"),
              "achieved_rate_hz": s.get("achieved_rate_hz"),
              "load_average_at_end": [round(x, 2) for x in os.getloadavg()]}
    if process.returncode != 0:
        report["output"] = output[-2000:]
    return report, delays


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("check", choices=["soak", "fairness", "storm"])
    parser.add_argument("--sextant", required=True)
    parser.add_argument("--agents", type=int, default=16)
    parser.add_argument("--mode", choices=["realtime", "lockstep"], default="realtime")
    parser.add_argument("--duration", type=float, default=60.0, help="scenario seconds")
    parser.add_argument("--steps", type=int, default=1000000, help="soak, lockstep: steps")
    parser.add_argument("--every", type=float, default=5.0, help="soak: seconds between samples")
    parser.add_argument("--warmup", type=float, default=60.0,
                        help="soak: growth counted from this long after a process is first seen")
    parser.add_argument("--runs", type=int, default=1, help="fairness: runs")
    parser.add_argument("--kill", type=int, default=16, help="storm: agents killed at once")
    parser.add_argument("--at", type=float, default=5.0, help="storm: when (scenario s)")
    parser.add_argument("--restart-after", type=float, default=1.0)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--domain", type=int, required=True)
    parser.add_argument("--work", required=True)
    parser.add_argument("--json")
    args = parser.parse_args()
    report, detail = {"soak": soak, "fairness": fairness, "storm": storm}[args.check](args)
    print(json.dumps(report, indent=2))
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"report": report, "detail": detail}, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
