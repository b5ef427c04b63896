#!/usr/bin/env python3
"""Multi-process tests of the distributed runtime (`sextant run`, issue 4).

Each case runs the real binaries (the world and one process per agent) on its own DDS domain,
confined to loopback by the default profile, so that cases run in parallel (ctest -j2). Every
case also checks that nothing of its run is left afterwards: no process of the run (found by
its --domain argument in /proc) and no Fast DDS shared-memory file of the run (the files its
processes held open while running, and the SHM port files of its domain).

usage: dds_runtime_test.py CASE --sextant BIN --source-dir DIR --domain D --work DIR
"""
import argparse
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from shm_files import port_of_domain, remove_stale_ports  # noqa: E402

FIG12 = "deploy/scenarios/fig12_frameless_3d.yaml"
SHM = "/dev/shm"


class Failure(Exception):
    pass


def check(condition, message):
    if not condition:
        raise Failure(message)


# --- processes and shared memory of one run ---------------------------------------------

def run_processes(domain):
    """pid -> argv of every sextant-world / sextant-agent process serving `domain`."""
    found = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/cmdline", "rb") as f:
                argv = [a.decode(errors="replace") for a in f.read().split(b"\0") if a]
        except OSError:
            continue
        if not argv or not os.path.basename(argv[0]).startswith(("sextant-world",
                                                                "sextant-agent")):
            continue
        for k in range(len(argv) - 1):
            if argv[k] == "--domain" and argv[k + 1] == str(domain):
                found[int(entry)] = argv
    return found


class RunWatcher(threading.Thread):
    """Polls the run's processes: which exist, and which /dev/shm files they hold open."""

    def __init__(self, domain):
        super().__init__(daemon=True)
        self.domain = domain
        self.pids = {}
        self.policy = {}  # pid -> scheduling policy number (/proc/PID/stat field 41)
        self.shm = set()
        self.done = threading.Event()

    def run(self):
        while not self.done.is_set():
            for pid, argv in run_processes(self.domain).items():
                self.pids[pid] = argv
                try:
                    with open(f"/proc/{pid}/stat") as stat:
                        # Fields after the parenthesised command name; policy is field 41.
                        self.policy[pid] = int(stat.read().rsplit(")", 1)[1].split()[38])
                    for fd in os.listdir(f"/proc/{pid}/fd"):
                        target = os.readlink(f"/proc/{pid}/fd/{fd}")
                        if target.startswith(SHM + "/"):
                            self.shm.add(os.path.basename(target))
                    # Data-sharing pools are mapped, their descriptors closed: read the maps.
                    with open(f"/proc/{pid}/maps") as maps:
                        for line in maps:
                            path = line.split(maxsplit=5)[-1].strip()
                            if path.startswith(SHM + "/"):
                                self.shm.add(os.path.basename(path).replace(" (deleted)", ""))
                except OSError:
                    pass
            time.sleep(0.05)

    def stop(self):
        self.done.set()
        self.join()


def segment_files(name):
    """A segment's lock file fastrtps_<16 hex>_el names its segment fastrtps_<16 hex>."""
    m = re.match(r"^(fastrtps_[0-9a-f]{16})(_el)?$", name)
    return [m.group(1), m.group(1) + "_el"] if m else [name]


def assert_nothing_left(watcher, domain):
    deadline = time.time() + 5.0
    while run_processes(domain) and time.time() < deadline:
        time.sleep(0.1)
    left = run_processes(domain)
    check(not left, f"processes of the run left behind: {left}")
    for pid in watcher.pids:
        check(not os.path.exists(f"/proc/{pid}") or pid not in run_processes(domain),
              f"process {pid} of the run still exists")
    leftovers = []
    for name in sorted(watcher.shm):
        leftovers += [f for f in segment_files(name) if os.path.exists(os.path.join(SHM, f))]
    leftovers += [f for f in os.listdir(SHM) if port_of_domain(f, domain)]
    check(not leftovers, f"shared-memory files of the run left in {SHM}: {sorted(set(leftovers))}")
    check(watcher.shm, "the watcher saw no SHM file of the run: the check itself is broken")
    # No topic goes by data sharing (deploy/profiles/topics.xml: a killed agent's held mutex
    # aborted the world), so no run maps a data-sharing pool.
    pools = sorted(n for n in watcher.shm if n.startswith("fast_datasharing_"))
    check(not pools, f"the run mapped data-sharing pools (a topic went by data sharing): {pools}")


# --- scenarios ----------------------------------------------------------------------------

def fig12_text(args):
    with open(os.path.join(args.source_dir, FIG12)) as f:
        return f.read()


def variant(args, name, integration=None, runtime=None, initial=None):
    """fig12 with other integration / runtime / initial blocks, written into the work dir."""
    text = fig12_text(args)
    if integration is not None:
        text, n = re.subn(r"^integration:.*$", "integration: " + integration, text, flags=re.M)
        check(n == 1, "fig12 scenario has no one-line integration block")
    if initial is not None:
        text, n = re.subn(r"^initial:\n(?:  .*\n)+", initial, text, flags=re.M)
        check(n == 1, "fig12 scenario has no initial block")
    if runtime is not None:
        text += "\nruntime: " + runtime + "\n"
    path = os.path.join(args.work, name + ".yaml")
    with open(path, "w") as f:
        f.write(text)
    return path


def start_run(args, scenario, out, *extra):
    command = [args.sextant, "run", scenario, "--out", out, "--domain", str(args.domain),
               "--no-plot", *extra]
    return subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def finish_run(process, timeout=120):
    try:
        output, _ = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        process.kill()  # our own child, by its pid
        output, _ = process.communicate()
        raise Failure("sextant run timed out:\n" + output)
    return process.returncode, output


def exits(out):
    """How every process of the run ended, as the launcher recorded it (logs/exits.jsonl)."""
    with open(os.path.join(out, "logs", "exits.jsonl")) as f:
        return [json.loads(line) for line in f if line.strip()]


def check_no_crash(out, output, allowed=()):
    """No process of the run ended by a signal nobody sent it (an abort inside the middleware
    among them), and none printed that it ended by one after its outputs were complete
    (common/app's last resort, docs/reliability.md): the order of leaving keeps Fast DDS off
    its racing path. `allowed`: (process, signal) pairs the test itself caused."""
    ended = exits(out)
    check(any(e["process"] == "world" for e in ended), f"no exit of the world recorded: {ended}")
    crashed = [e for e in ended if e.get("by") == "itself" and
               (e["process"], e["signal"]) not in allowed]
    check(not crashed, f"processes of the run crashed: {crashed}\n{output}")
    logs = [os.path.join(out, "logs", f) for f in os.listdir(os.path.join(out, "logs"))
            if f.endswith(".log")]
    caught = [path for path in logs if "after its outputs were complete" in open(path).read()]
    check(not caught and "after its outputs were complete" not in output,
          f"a process was ended by a signal while leaving: {caught}\n{output}")


def watched_run(args, scenario, out, *extra, expect=0, timeout=120):
    watcher = RunWatcher(args.domain)
    watcher.start()
    process = start_run(args, scenario, out, *extra)
    code, output = finish_run(process, timeout)
    watcher.stop()
    check(code == expect, f"sextant run exited {code}, expected {expect}:\n{output}")
    assert_nothing_left(watcher, args.domain)
    check_no_crash(out, output)
    return watcher, output


def summary(out, output=None):
    """The run's summary.json; a missing one fails with what the run printed (the world's
    output goes to the launcher's), so that a failure far away (CI) says why."""
    path = os.path.join(out, "summary.json")
    if not os.path.exists(path):
        printed = f":\n{output}" if output is not None else ""
        raise Failure(f"the run wrote no {path}{printed}")
    with open(path) as f:
        return json.load(f)


def events(out):
    with open(os.path.join(out, "events.jsonl")) as f:
        return [json.loads(line) for line in f if line.strip()]


def wait_for_event(out, name, timeout=30.0):
    deadline = time.time() + timeout
    while time.time() < deadline:
        try:
            if any(e.get("event") == name for e in events(out)):
                return
        except (OSError, ValueError):
            pass
        time.sleep(0.05)
    raise Failure(f"no {name} event in {out}/events.jsonl within {timeout} s")


def wait_for_steps(out, timeout=30.0):
    """Until the run's trajectory.csv holds a row past t = 0 (the world writes its rows as its
    buffer fills): the clock has started and steps were taken."""
    path = os.path.join(out, "trajectory.csv")
    deadline = time.time() + timeout
    while time.time() < deadline:
        try:
            with open(path) as f:
                next(f, None)  # the header
                for line in f:
                    if line.endswith("\n") and float(line.split(",", 1)[0]) > 0:
                        return
        except (OSError, ValueError):
            pass
        time.sleep(0.05)
    raise Failure(f"no step recorded in {path} within {timeout} s")


def sim(args, scenario, out):
    result = subprocess.run([args.sextant, "sim", scenario, "--out", out, "--no-plot", "--quiet"],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    check(result.returncode == 0, "sextant sim failed:\n" + result.stdout)


# --- cases --------------------------------------------------------------------------------

def case_lockstep_equals_sim(args):
    """Fig. 12, 8 agent processes, lockstep: converges, and trajectory.csv equals `sim`'s."""
    scenario = os.path.join(args.source_dir, FIG12)
    run_out, sim_out = os.path.join(args.work, "run"), os.path.join(args.work, "sim")
    watcher, _ = watched_run(args, scenario, run_out)
    sim(args, scenario, sim_out)
    s = summary(run_out)
    check(s["converged"], f"lockstep run did not converge: {s}")
    check(s["mode"] == "lockstep" and s["agents"] == 8 and s["agents_lost"] == [], str(s))
    # `--discovery auto`: SIMPLE up to 32 agents (the world's server above).
    check(s["discovery"] == "simple", f"discovery of 8 agents: {s['discovery']}")
    # `--topics auto`: shared command, status and spec topics with SIMPLE discovery.
    check(s["topics"] == "shared" and not any("--topics" in a for a in watcher.pids.values()),
          f"topics of 8 agents: {s['topics']}")
    with open(os.path.join(run_out, "trajectory.csv"), "rb") as a, \
            open(os.path.join(sim_out, "trajectory.csv"), "rb") as b:
        check(a.read() == b.read(), "trajectory.csv of `run` differs from `sim`'s")
    # Each agent is its own process: 8 distinct agent pids, ids 0..7, none the world.
    agents = {pid: argv for pid, argv in watcher.pids.items()
              if os.path.basename(argv[0]) == "sextant-agent"}
    worlds = [pid for pid, argv in watcher.pids.items()
              if os.path.basename(argv[0]) == "sextant-world"]
    ids = sorted(int(argv[argv.index("--agent") + 1]) for argv in agents.values())
    check(ids == list(range(8)), f"agent processes seen: {ids}")
    check(len(worlds) == 1 and worlds[0] not in agents, f"world processes seen: {worlds}")
    check(all(e["commands"] == 3000 for e in events(run_out)[-1]["agents"]),
          "every agent answers every step")
    # Lockstep runs SCHED_BATCH by default (docs/runtime.md): seen by the kernel, as reported.
    check(all(watcher.policy.get(pid) == os.SCHED_BATCH for pid in list(agents) + worlds),
          f"scheduling policies seen: {watcher.policy}")
    check(s["scheduling"] == {"world": "batch", "agents": ["batch"] * 8}, str(s["scheduling"]))


def case_lockstep_discovery_server(args):
    """`run --discovery server`, what a run of more than 32 agents picks: the world is the
    run's discovery server and every agent its client (no SIMPLE discovery), and with it
    (`--topics auto`) every agent has its own command, status and spec topic; the run equals `sim`
    byte for byte, the summary says how it discovered and on which topics, and nothing is
    left. A world that is asked to be a client, an agent asked to be the server, an address
    that is none and a secure run on shared topics are refused with exit 2."""
    scenario = os.path.join(args.source_dir, FIG12)
    run_out, sim_out = os.path.join(args.work, "run"), os.path.join(args.work, "sim")
    watcher, _ = watched_run(args, scenario, run_out, "--discovery", "server")
    sim(args, scenario, sim_out)
    s = summary(run_out)
    check(s["converged"] and s["agents_lost"] == [] and s["discovery"] == "server"
          and s["topics"] == "per-agent", str(s))
    for name in ("trajectory.csv", "errors.csv"):
        with open(os.path.join(run_out, name), "rb") as a, \
                open(os.path.join(sim_out, name), "rb") as b:
            check(a.read() == b.read(), f"{name} of `run --discovery server` differs from `sim`'s")
    roles, topics = {}, {}
    for argv in watcher.pids.values():
        given = argv[argv.index("--discovery") + 1] if "--discovery" in argv else "simple"
        roles.setdefault(os.path.basename(argv[0]), set()).add(given)
        layout = argv[argv.index("--topics") + 1] if "--topics" in argv else "shared"
        topics.setdefault(os.path.basename(argv[0]), set()).add(layout)
    check(roles == {"sextant-world": {"server"}, "sextant-agent": {"client"}},
          f"discovery roles of the processes: {roles}")
    check(topics == {"sextant-world": {"per-agent"}, "sextant-agent": {"per-agent"}},
          f"topic layouts of the processes: {topics}")
    bad = [([args.sextant, "run", scenario, "--discovery", "client"], "--discovery"),
           ([args.sextant, "run", scenario, "--secure", "--topics", "shared"],
            "a secure run has a topic per agent"),
           ([args.sextant, "run", scenario, "--discovery", "server", "--discovery-address",
             "127.0.0"], "is no IPv4 address"),
           ([os.path.join(os.path.dirname(args.sextant), "sextant-world"), scenario, "--out",
             os.path.join(args.work, "refused-world"), "--discovery", "client"],
            "the world is the run's discovery server"),
           ([os.path.join(os.path.dirname(args.sextant), "sextant-agent"), "--agent", "0",
             "--discovery", "server"], "an agent is its client")]
    for command, message in bad:
        if command[1] == "run":
            command += ["--out", os.path.join(args.work, "refused"), "--domain",
                        str(args.domain), "--no-plot"]
        else:
            command += ["--domain", str(args.domain)]
        r = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                           timeout=60)
        check(r.returncode == 2 and message in r.stdout,
              f"{' '.join(command[1:])}: exit {r.returncode}, expected 2 and '{message}':\n"
              f"{r.stdout}")


def case_lockstep_lost_samples(args):
    """Lockstep over best-effort sensing/command: every agent is the test-only agent program
    sextant-agent-lossy (`run --agent-program`), which ignores every 101st sensing sample it
    receives, as if lost in transport; the world repeats the round to the silent agents and
    the run still equals `sim` bit for bit."""
    scenario = os.path.join(args.source_dir, FIG12)
    run_out, sim_out = os.path.join(args.work, "run"), os.path.join(args.work, "sim")
    every = 101  # the program's default --drop-every
    watcher, _ = watched_run(args, scenario, run_out, "--agent-program", args.lossy_agent)
    lossy = [argv for argv in watcher.pids.values()
             if os.path.basename(argv[0]) == "sextant-agent-lossy"]
    check(len(lossy) == 8, f"agent processes seen: {[a[0] for a in watcher.pids.values()]}")
    sim(args, scenario, sim_out)
    s = summary(run_out)
    check(s["converged"] and s["agents_lost"] == [] and s["deadlines_missed"] == 0, str(s))
    # Each agent receives at least 3000 samples, so it ignores at least 3000 // 101 of them,
    # and each one ignored is sent again.
    check(s["sensing_resent"] >= 8 * (3000 // every),
          f"sensing_resent = {s['sensing_resent']}, expected at least {8 * (3000 // every)}")
    with open(os.path.join(run_out, "trajectory.csv"), "rb") as a, \
            open(os.path.join(sim_out, "trajectory.csv"), "rb") as b:
        check(a.read() == b.read(), "trajectory.csv of the lossy run differs from `sim`'s")
    check(all(e["commands"] == 3000 for e in events(run_out)[-1]["agents"]),
          "every agent's command of every step was applied")


def case_foreign_participant(args):
    """Sender identity without security: a second participant on the run's domain
    (sextant-test-intruder) learns the run's nonce from the spec and the step from the
    telemetry and writes commands for agent 0 and sensing for agent 0 in the run's name. The
    world rejects every such command (foreign_sender), agent 0 rejects every such sensing
    sample, and the lockstep run still equals `sim` byte for byte. A third participant writes
    the same with a spoiled CDR header, which must crash no reader."""
    scenario = os.path.join(args.source_dir, FIG12)
    run_out, sim_out = os.path.join(args.work, "run"), os.path.join(args.work, "sim")
    intruders = [subprocess.Popen([args.intruder, "--domain", str(args.domain), "--timeout", "90"]
                                  + extra, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                  text=True)
                 for extra in ([], ["--garbage"])]
    try:
        watched_run(args, scenario, run_out)
        for intruder in intruders:
            intruder.send_signal(signal.SIGTERM)
        written, garbage = [json.loads(i.communicate(timeout=30)[0].strip().splitlines()[-1])
                            for i in intruders]
    finally:
        for intruder in intruders:
            if intruder.poll() is None:
                intruder.kill()
                intruder.wait()
    # Payloads with a spoiled CDR header were written too, and nothing crashed (the run
    # exited 0 above with every agent): they are dropped as unreadable.
    check(garbage["commands"] > 0 and garbage["sensing"] > 0, f"garbage written: {garbage}")
    sim(args, scenario, sim_out)
    s = summary(run_out)
    check(written["commands"] > 0 and written["sensing"] > 0, f"the intruder wrote {written}")
    foreign = s["rejections"].get("foreign_sender", 0)
    check(foreign > 0, f"no command was rejected for its sender: {s['rejections']}")
    check(set(s["rejections"]) == {"foreign_sender"}, str(s["rejections"]))
    totals = events(run_out)[-1]
    check(totals["agents"][0]["rejected_by_agent"] > 0,
          f"agent 0 rejected no sensing sample: {totals['agents'][0]}")
    with open(os.path.join(run_out, "trajectory.csv"), "rb") as a, \
            open(os.path.join(sim_out, "trajectory.csv"), "rb") as b:
        check(a.read() == b.read(), "the intruder changed the run: trajectory.csv differs from sim")
    print(f"intruder wrote {written}; world rejected {foreign} commands, agent 0 "
          f"{totals['agents'][0]['rejected_by_agent']} sensing samples")


FAULTS = """
faults:
  - {at: 2.0, kill: 3, restart_after: 1.0}
  - {at: 1.0, until: 4.0, drop: 0.2, topic: sensing}
  - {at: 0.0, until: 10.0, delay_ms: 50, jitter_ms: 10, topic: command}
  - {at: 5.0, until: 6.0, freeze: 2}
  - {at: 6.5, until: 6.6, drop: 1.0, topic: command}
"""

FAULT_EVENTS = ("agent_killed", "agent_restarted", "fault_start", "fault_end")


def case_lockstep_faults_equal_sim(args):
    """The scenario's scripted faults (kill and restart, 20 % sensing drop, 50 +- 10 ms
    command delay, freeze, and ten rounds in which every answer is lost, so no command
    completes them) applied by the distributed world in lockstep exactly as `sim` applies
    them: the same trajectory byte for byte, the same fault events and counts."""
    scenario = os.path.join(args.work, "faults.yaml")
    with open(scenario, "w") as f:
        f.write(fig12_text(args) + FAULTS)
    run_out, sim_out = os.path.join(args.work, "run"), os.path.join(args.work, "sim")
    watched_run(args, scenario, run_out)
    sim(args, scenario, sim_out)
    with open(os.path.join(run_out, "trajectory.csv"), "rb") as a, \
            open(os.path.join(sim_out, "trajectory.csv"), "rb") as b:
        check(a.read() == b.read(), "trajectory.csv of `run` with faults differs from `sim`'s")
    pick = lambda out: [e for e in events(out) if e.get("event") in FAULT_EVENTS]
    check(pick(run_out) and pick(run_out) == pick(sim_out),
          f"fault events differ:\nrun {pick(run_out)}\nsim {pick(sim_out)}")
    s, r = summary(run_out), summary(sim_out)
    check(s["faults"] == r["faults"], f"fault counts differ: {s['faults']} vs {r['faults']}")
    dropped = [f for f in s["faults"] if f.get("kind") == "drop"]
    check(dropped and dropped[0].get("dropped", 0) > 0, f"no sample dropped: {s['faults']}")
    check(s["agents_lost"] == [] and s["deadlines_missed"] == 0, str(s))


def case_realtime_faults(args):
    """Scripted faults on the wall clock (500 Hz): agent 3 killed at 2 s and back at 3 s,
    agent 2 frozen over [5, 6) s, every command delayed 50 +- 10 ms: the killed and the frozen
    agent stand exactly still over their windows, the events and counts are written, and the
    formation still converges."""
    scenario = variant(args, "realtime-faults", runtime="{mode: realtime, rate_hz: 500, "
                                                        "max_command_age_s: 0.05}")
    with open(scenario, "a") as f:
        f.write("""
faults:
  - {at: 2.0, kill: 3, restart_after: 1.0}
  - {at: 0.0, until: 10.0, delay_ms: 50, jitter_ms: 10, topic: command}
  - {at: 5.0, until: 6.0, freeze: 2}
""")
    out = os.path.join(args.work, "run")
    code, output = finish_run(start_run(args, scenario, out))
    check(code == 0, f"sextant run exited {code}:\n{output}")
    s = summary(out)
    check(s["mode"] == "realtime" and len(s["faults"]) == 3 and
          all(f["applied"] for f in s["faults"]), f"fault summary: {s.get('faults')}")
    check(s["final_bearing_error"] < 5e-3 and s["final_sync_error"] < 1e-3,
          f"realtime run with faults did not converge within tolerance: {s}")
    kinds = [e["event"] for e in events(out) if e.get("event") in FAULT_EVENTS]
    for name in ("agent_killed", "agent_restarted", "fault_start", "fault_end"):
        check(name in kinds, f"no {name} event: {kinds}")
    poses = {}
    with open(os.path.join(out, "trajectory.csv")) as f:
        next(f)
        for line in f:
            t, agent, *pose = line.strip().split(",")
            poses.setdefault(int(agent), []).append((round(float(t), 6), pose))

    def still(agent, t0, t1):
        window = [p for t, p in poses[agent] if t0 <= t <= t1]
        check(len(window) > 50, f"agent {agent}: {len(window)} rows in [{t0}, {t1}]")
        check(all(p == window[0] for p in window),
              f"agent {agent} moved in [{t0}, {t1}] s")
        after = [p for t, p in poses[agent] if t1 < t <= t1 + 0.2]
        check(after and after[-1] != window[0], f"agent {agent} never moved after {t1} s")

    still(3, 2.0, 3.0)  # killed at step 200, its command applied again from step 300
    still(2, 5.0, 6.0)  # frozen over steps 500..599


def case_campaign_distributed(args):
    """`sextant campaign --distributed`: every variant (a command delay of 0 and 30 ms) runs as
    world + agent processes in lockstep and equals `sim` of the same variant byte for byte."""
    base = os.path.join(args.work, "base.yaml")
    with open(base, "w") as f:
        f.write(fig12_text(args).replace("duration: 30.0", "duration: 5.0") +
                "\nfaults:\n  - {at: 0.0, until: 100.0, delay_ms: 0, topic: command}\n")
    out = os.path.join(args.work, "campaign")
    result = subprocess.run([args.sextant, "campaign", base, "--vary", "faults.0.delay_ms=0,30",
                             "--distributed", "--domain", str(args.domain), "--out", out,
                             "--no-plot"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, timeout=120)
    check(result.returncode == 0, "campaign failed:\n" + result.stdout)
    with open(os.path.join(out, "campaign.json")) as f:
        table = json.load(f)
    check(table["distributed"] and len(table["variants"]) == 2, str(table))
    trajectories = []
    for name in ("000", "001"):
        variant = os.path.join(out, "variants", name + ".yaml")
        sim_out = os.path.join(args.work, "sim-" + name)
        sim(args, variant, sim_out)
        s = summary(os.path.join(out, "runs", name))
        check(s["mode"] == "lockstep" and s["agents"] == 8, str(s))
        with open(os.path.join(out, "runs", name, "trajectory.csv"), "rb") as a, \
                open(os.path.join(sim_out, "trajectory.csv"), "rb") as b:
            run_bytes = a.read()
            check(run_bytes == b.read(), f"variant {name}: `run` differs from `sim`")
        trajectories.append(run_bytes)
    check(trajectories[0] != trajectories[1], "a 30 ms delay changed nothing")


def case_realtime_converges(args):
    """Fig. 12 on the wall clock (500 Hz, dt 0.01), on a topic per agent: converges within
    tolerance, and `sextant monitor --topics per-agent` sees every agent ready."""
    scenario = variant(args, "realtime", runtime="{mode: realtime, rate_hz: 500, "
                                                 "max_command_age_s: 0.05}")
    out = os.path.join(args.work, "run")
    # `sextant monitor` watches the run from "another terminal" until it finishes.
    monitor = subprocess.Popen([args.sextant, "monitor", "--domain", str(args.domain),
                                "--period", "0.5", "--timeout", "30", "--topics", "per-agent"],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        watcher = RunWatcher(args.domain)
        watcher.start()
        code, output = finish_run(start_run(args, scenario, out, "--topics", "per-agent"))
        watcher.stop()
        monitor_code, monitor_output = finish_run(monitor, timeout=30)
    finally:
        if monitor.poll() is None:
            monitor.kill()  # our own child, by its pid
            monitor.wait()
    check(code == 0, f"sextant run exited {code}:\n{output}")
    check(monitor_code == 0 and "the run finished" in monitor_output
          and "bearing error" in monitor_output and "agents ready 8/8" in monitor_output,
          "monitor output:\n" + monitor_output)
    assert_nothing_left(watcher, args.domain)
    s = summary(out)
    check(s["mode"] == "realtime" and s["topics"] == "per-agent", str(s))
    # Realtime keeps normal scheduling (wake-up latency) unless asked otherwise.
    check(s["scheduling"] == {"world": "normal", "agents": ["normal"] * 8}, str(s["scheduling"]))
    check(all(p == os.SCHED_OTHER for p in watcher.policy.values()), str(watcher.policy))
    check(s["final_bearing_error"] < 5e-3 and s["final_sync_error"] < 1e-3,
          f"realtime run did not converge within tolerance: {s}")
    totals = [e for e in events(out) if e.get("event") == "command_totals"]
    check(len(totals) == 1, "command totals recorded in events.jsonl")
    applied = sum(a["commands"] for a in totals[0]["agents"])
    check(applied > 0.9 * 8 * 3000, f"agents answered only {applied} of 24000 samples")


def quaternion_product(a, b):
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return [aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw]


def rotate(q, p):
    w, x, y, z = q
    r = [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
         [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
         [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]
    return [sum(r[i][k] * p[k] for k in range(3)) for i in range(3)]


def case_frame_rotation(args):
    """Rotating the world frame of a scenario changes no body-frame command: the agents
    cannot see the world frame (law (19) uses g_ij^b = Q_i^T g_ij and Q_i^T Q_j only)."""
    short = variant(args, "short", integration="{dt: 0.01, duration: 1.0}")
    initial_out = os.path.join(args.work, "initial")
    sim(args, short, initial_out)
    with open(os.path.join(initial_out, "trajectory.csv")) as f:
        rows = [line.strip().split(",") for line in f.readlines()[1:9]]
    positions = [[float(v) for v in row[2:5]] for row in rows]
    quaternions = [[float(v) for v in row[5:9]] for row in rows]
    axis = [1.0, -2.0, 0.5]
    norm = math.sqrt(sum(a * a for a in axis))
    angle = 2.1
    q_R = [math.cos(angle / 2)] + [math.sin(angle / 2) * a / norm for a in axis]

    def initial_block(transform):
        ps = [rotate(q_R, p) if transform else p for p in positions]
        qs = [quaternion_product(q_R, q) if transform else q for q in quaternions]
        fmt = lambda v: "[" + ", ".join(repr(x) for x in v) + "]"
        return ("initial:\n  positions: [" + ", ".join(fmt(p) for p in ps) + "]\n"
                "  orientations: [" + ", ".join(fmt(q) for q in qs) + "]\n")

    commands = {}
    for name, transform in (("plain", False), ("rotated", True)):
        scenario = variant(args, name, integration="{dt: 0.01, duration: 1.0}",
                           initial=initial_block(transform))
        out = os.path.join(args.work, name)
        watched_run(args, scenario, out, "--record-commands")
        with open(os.path.join(out, "commands.csv")) as f:
            commands[name] = [line.strip().split(",") for line in f.readlines()[1:]]
        with open(os.path.join(out, "trajectory.csv")) as f:
            commands[name + "_first"] = f.readlines()[1]
    check(len(commands["plain"]) == 8 * 100, f"{len(commands['plain'])} commands recorded")
    check(commands["plain_first"] != commands["rotated_first"], "the world frame was rotated")
    worst = 0.0
    for a, b in zip(commands["plain"], commands["rotated"]):
        check(a[:3] == b[:3], f"command rows differ in step/agent: {a[:3]} vs {b[:3]}")
        va = [float(x) for x in (a[3] + " " + a[4]).split()]
        vb = [float(x) for x in (b[3] + " " + b[4]).split()]
        check(len(va) == 6 and len(vb) == 6, f"v_B and w_B have 3 numbers each: {a}")
        worst = max(worst, max(abs(x - y) for x, y in zip(va, vb)))
    # Equal up to the rounding of the rotated initial state (a few ulps, grown over 100 steps).
    check(worst < 1e-9, f"body-frame commands changed under a world rotation by {worst}")
    print(f"largest body-frame command difference under rotation: {worst:.3g}")


def case_sigint(args):
    """Ctrl-C during a run: outputs closed (interrupted), exit 1, nothing of the run left."""
    out = os.path.join(args.work, "run")
    watcher = RunWatcher(args.domain)
    watcher.start()
    # 30000 steps: still running when its first steps are recorded however fast steps are.
    scenario = variant(args, "sigint", integration="{dt: 0.01, duration: 300.0}")
    process = start_run(args, scenario, out)
    wait_for_event(out, "all_matched")
    wait_for_steps(out)
    process.send_signal(signal.SIGINT)  # our own child, by its pid
    code, output = finish_run(process, timeout=30)
    watcher.stop()
    check(code == 1, f"interrupted run exited {code}, expected 1:\n{output}")
    s = summary(out, output)
    check(s["interrupted"] and 0 < s["steps"] < 30000, f"summary after Ctrl-C: {s}")
    check(any(e.get("event") == "interrupted" for e in events(out)), "interrupted event")
    assert_nothing_left(watcher, args.domain)


def case_agent_crash(args):
    """An agent killed (SIGKILL) mid-run: the world notices by liveliness, finishes without it,
    exits 1 (an agent lost for good), and the dead agent's SHM files are cleaned too."""
    # Long enough (15000 steps, several seconds) that the kill lands mid-run however fast
    # lockstep steps are.
    scenario = variant(args, "crash", integration="{dt: 0.01, duration: 150.0}")
    out = os.path.join(args.work, "run")
    watcher = RunWatcher(args.domain)
    watcher.start()
    process = start_run(args, scenario, out)
    wait_for_event(out, "all_matched")
    wait_for_steps(out)
    victims = [pid for pid, argv in run_processes(args.domain).items()
               if os.path.basename(argv[0]) == "sextant-agent" and
               argv[argv.index("--agent") + 1] == "5"]
    check(len(victims) == 1, f"agent 5 process: {victims}")
    os.kill(victims[0], signal.SIGKILL)  # a process of our own run, by its pid
    code, output = finish_run(process, timeout=60)
    watcher.stop()
    check(code == 1, f"run with a crashed agent exited {code}, expected 1:\n{output}")
    s = summary(out, output)
    check(s["agents_lost"] == [5] and s["steps"] == 15000, f"summary after the crash: {s}")
    lost = [e for e in events(out) if e.get("event") == "agent_lost"]
    check(len(lost) == 1 and lost[0]["agent"] == 5, f"agent_lost events: {lost}")
    assert_nothing_left(watcher, args.domain)
    check_no_crash(out, output, allowed={("agent 5", signal.SIGKILL)})


def case_realtime_process_kill(args):
    """`run --kill-processes`: the scripted kill of agent 3 at 1 s ends its process (SIGKILL)
    and a new process replaces it at the restart (3 s). The world finds the first one lost by
    its liveliness lease and the second back, the second answers again and moves, the run
    succeeds with no agent lost, and nothing of either process is left. In lockstep the flag is
    refused before anything starts."""
    refused = subprocess.run([args.sextant, "run", os.path.join(args.source_dir, FIG12),
                              "--out", os.path.join(args.work, "refused"), "--kill-processes",
                              "--domain", str(args.domain)],
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                             timeout=60)
    check(refused.returncode == 2 and "--kill-processes needs runtime.mode realtime"
          in refused.stdout, f"lockstep --kill-processes: {refused.returncode}\n{refused.stdout}")
    check(not os.path.exists(os.path.join(args.work, "refused", "logs")), "a refused run started")

    scenario = variant(args, "process-kill", integration="{dt: 0.01, duration: 8.0}",
                       runtime="{mode: realtime, rate_hz: 100, max_command_age_s: 0.05}")
    with open(scenario, "a") as f:
        f.write("\nfaults:\n  - {at: 1.0, kill: 3, restart_after: 2.0}\n")
    out = os.path.join(args.work, "run")
    watcher, output = watched_run(args, scenario, out, "--kill-processes")
    agent3 = sorted(pid for pid, argv in watcher.pids.items()
                    if os.path.basename(argv[0]) == "sextant-agent" and
                    argv[argv.index("--agent") + 1] == "3")
    check(len(agent3) == 2, f"agent 3 processes seen: {agent3}\n{output}")
    first, second = agent3  # pids grow (no wrap-around in a few seconds)
    check(f"agent 3 (pid {first}) killed as scripted" in output and
          f"agent 3 restarted as scripted (pid {second})" in output, output)
    s = summary(out)
    check(s["agents_lost"] == [], f"agents lost: {s['agents_lost']}")
    e = [x for x in events(out) if x.get("agent") == 3 and x.get("event") in
         ("agent_killed", "agent_lost", "agent_restarted", "agent_back")]
    names = [x["event"] for x in e]
    check(names == ["agent_killed", "agent_lost", "agent_restarted", "agent_back"],
          f"agent 3 events: {e}")
    check(e[1]["reason"] == "liveliness" and e[1]["pid"] == first and e[3]["pid"] == second,
          f"agent 3 events: {e}")
    back_t = e[3]["t"]
    check(e[0]["t"] == 1.0 and e[2]["t"] == 3.0 and 3.0 < back_t < 6.0, f"agent 3 events: {e}")
    totals = [x for x in events(out) if x.get("event") == "command_totals"][0]["agents"]
    # About 100 commands before the kill; the new process answers for the seconds after it
    # came back.
    check(totals[3]["commands"] > 100 + 100 * (8.0 - back_t) * 0.5, f"agent 3 totals: {totals[3]}")
    with open(os.path.join(out, "logs", "agent-3-2.log")) as f:
        check("spec of run" in f.read(), "the new agent 3 process never got its spec")
    poses = []
    with open(os.path.join(out, "trajectory.csv")) as f:
        next(f)
        for line in f:
            t, agent, *pose = line.strip().split(",")
            if agent == "3" and float(t) > back_t + 0.1:
                poses.append(pose)
    check(len(poses) > 50 and poses[0] != poses[-1], "agent 3 did not move after it came back")


CASES = {
    "lockstep_equals_sim": case_lockstep_equals_sim,
    "lockstep_lost_samples": case_lockstep_lost_samples,
    "lockstep_faults_equal_sim": case_lockstep_faults_equal_sim,
    "realtime_faults": case_realtime_faults,
    "campaign_distributed": case_campaign_distributed,
    "realtime_converges": case_realtime_converges,
    "frame_rotation": case_frame_rotation,
    "sigint_cleanup": case_sigint,
    "agent_crash_cleanup": case_agent_crash,
    "realtime_process_kill": case_realtime_process_kill,
    "foreign_participant": case_foreign_participant,
    "lockstep_discovery_server": case_lockstep_discovery_server,
}


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("case", choices=sorted(CASES))
    parser.add_argument("--sextant", required=True)
    parser.add_argument("--source-dir", required=True)
    parser.add_argument("--domain", type=int, required=True)
    parser.add_argument("--work", required=True)
    parser.add_argument("--intruder", required=True,
                        help="the test-only participant that writes samples in a run's name")
    parser.add_argument("--lossy-agent", required=True,
                        help="the test-only agent program that ignores sensing rounds")
    args = parser.parse_args()
    args.work = os.path.join(args.work, args.case)
    shutil.rmtree(args.work, ignore_errors=True)
    os.makedirs(args.work)
    os.environ.pop("SEXTANT_DOMAIN", None)
    stale = remove_stale_ports(args.domain)
    if stale:
        print(f"removed port files of domain {args.domain} left by a killed earlier run: {stale}")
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
