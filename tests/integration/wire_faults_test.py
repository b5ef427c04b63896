#!/usr/bin/env python3
"""Faults on the wire between two hosts (issue 10), and the table of fault runs of
docs/reliability.md.

The hosts are those of the multihost test (deploy/netns/hosts.py): the world in network
namespace A, the 8 agents of Fig. 12 (gain 2, realtime at 100 Hz) in namespace B, joined by a
veth pair, UDPv4 only (deploy/profiles/udp.xml filled in per host). The faults act on B's
link, from inside B's namespace (tc netem is not available on these machines):

- loss: nftables (family netdev, hooks ingress and egress of B's veth) drops a share of the UDP
  datagrams to and from B, each on its own (`numgen random`), from the start of the clock to
  the end. Asserted: the run succeeds (exit 0, every agent and the world exit 0, no agent lost),
  converges, nft dropped datagrams both ways, and the late + stale commands in summary.json
  exceed those of the same run without loss (run first).
- partition: B's veth goes down at 2 s for a window (5 s, longer than the 3 s participant
  lease, so that both sides also forget each other's participants), then up again. Asserted:
  the run succeeds and converges by the end; events.jsonl has, for every agent, one
  agent_lost (reason liveliness) about the 1 s lease after the link went down, and one
  agent_back after it came up; every agent process served to the end (none restarted or
  left early).

Detection time = agent_lost - link down; back = agent_back - link up; time to converge =
from the end of a fault to the first step after which the bearing and sync errors stay within
the scenario's tolerance (errors.csv). The wall time of a fault is mapped to scenario time by
the clock's start (launch time + startup_s; realtime ticks at 1/dt).

`table` runs both cases and a few scripted faults (docs/scenarios.md: kill with
--kill-processes, drop, delay, freeze; `sextant run` on loopback, and `sextant sim`) and prints
the markdown table of docs/reliability.md.

Exit 77 (ctest: skipped) when network namespaces cannot be made here (not root, no
CAP_NET_ADMIN, no `ip` or `nft`).

usage: wire_faults_test.py loss|partition|secure --sextant BIN --source-dir DIR --work DIR
                           [--domain D]
       wire_faults_test.py table --sextant BIN --source-dir DIR [--work DIR] [--domain D]
"""
import argparse
import datetime
import json
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                                "deploy", "netns"))
from hosts import (SHM, PROFILE_NAME, Failure, Hosts, Process, Run, Skip, State,  # noqa: E402
                   Watcher, check, cleanup)

FIG12 = "deploy/scenarios/fig12_frameless_3d.yaml"
SKIP = 77
AGENTS = 8
OWNER = "wire_faults_test"
LOSS_PERCENT = 25
LOSS_DURATION = 14.0
# (start, length) in scenario seconds; the participant lease is 3 s (deploy/profiles/udp.xml).
PARTITIONS = [(2.0, 2.0), (6.0, 5.0)]
PARTITION_DURATION = 22.0
LEASE = 1.0  # the status writer's liveliness lease (docs/runtime.md)
PARTICIPANT_LEASE = 3.0  # deploy/profiles/udp.xml
ASSERTED_EVERY = LEASE / 4 + 0.1  # agent_node.cpp: lease / 4, polled every 100 ms


class Interrupted(Exception):
    pass


# --- scenario and outputs ----------------------------------------------------------------------

def scenario_file(args, name, duration, faults=()):
    """Fig. 12 with gain 2 (converges in about 10 s instead of 20), realtime at 100 Hz."""
    with open(os.path.join(args.source_dir, FIG12)) as f:
        text = f.read()
    text, n1 = re.subn(r"^control:.*$", "control: {law: frameless, gain: 2.0}", text, flags=re.M)
    text, n2 = re.subn(r"^integration:.*$", f"integration: {{dt: 0.01, duration: {duration!r}}}",
                       text, flags=re.M)
    check(n1 == 1 and n2 == 1, f"{FIG12} has no one-line control and integration blocks")
    text += "runtime: {mode: realtime, rate_hz: 100}\n"
    if faults:
        text += "faults:\n" + "".join(f"  - {f}\n" for f in faults)
    path = os.path.join(args.work, f"{name}.yaml")
    with open(path, "w") as f:
        f.write(text)
    return path


def read_events(out):
    with open(os.path.join(out, "events.jsonl")) as f:
        return [json.loads(line) for line in f if line.strip()]


def read_errors(out):
    rows = []
    with open(os.path.join(out, "errors.csv")) as f:
        next(f)
        for line in f:
            t, bearing, sync = (float(x) for x in line.strip().split(","))
            rows.append((t, bearing, sync))
    return rows


def converged_at(errors, tolerance):
    """The first recorded time from which the bearing and sync errors stay within tolerance
    (None if the last row is not within it)."""
    at = None
    for t, bearing, sync in errors:
        if bearing <= tolerance and sync <= tolerance:
            if at is None:
                at = t
        else:
            at = None
    return at


def wait_for(path, predicate, timeout, what):
    deadline = time.time() + timeout
    while time.time() < deadline:
        try:
            with open(path) as f:
                for line in f:
                    if line.strip() and predicate(json.loads(line)):
                        return json.loads(line)
        except (OSError, ValueError):
            pass
        time.sleep(0.01)
    raise Failure(f"no {what} within {timeout} s")


# --- one run across the two hosts ----------------------------------------------------------------

class WireRun:
    """Makes the hosts, runs the world in A and the agents in B, applies `schedule` (a list of
    (scenario time, label, action(hosts))) on the run's clock, and cleans up everything."""

    def __init__(self, args, name, scenario, schedule, secure=False):
        self.args, self.name, self.scenario, self.schedule = args, name, scenario, schedule
        self.secure = secure  # every process with a credential set of `sextant security init`
        self.work = os.path.join(args.work, name)
        self.out = os.path.join(self.work, "run")
        self.applied = []  # (label, wall time it was applied at)
        self.dropped = {"in": 0, "out": 0}

    def execute(self):
        state_path = os.path.join(self.args.work, f"{self.name}.state.json")
        State.recover(state_path, OWNER)
        shutil.rmtree(self.work, ignore_errors=True)
        os.makedirs(os.path.join(self.out, "logs"))
        hosts = Hosts(2, tag="wf", owner=OWNER)
        shm_before = set(os.listdir(SHM))
        record = State(state_path, OWNER)
        record.save(netns=hosts.all_names(), shm_before=sorted(shm_before))
        run, watcher = Run(), None
        problems = []
        try:
            hosts.create()
            watcher = Watcher([])
            watcher.start()
            self._run(hosts, run, watcher, record)
        finally:
            handlers = {s: signal.signal(s, signal.SIG_IGN)  # let the cleanup finish
                        for s in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)}
            problems = cleanup(hosts, run, watcher, shm_before, record)
            for s, handler in handlers.items():
                signal.signal(s, handler)
        check(not problems, f"cleanup after {self.name}: {'; '.join(problems)}")
        return self

    def _run(self, hosts, run, watcher, record):
        args = self.args
        bin_dir = os.path.dirname(os.path.realpath(args.sextant))
        world_bin = os.path.join(bin_dir, "sextant-world")
        agent_bin = os.path.join(bin_dir, "sextant-agent")
        for b in (world_bin, agent_bin):
            check(os.access(b, os.X_OK), f"{b} is not an executable")
        made_by = "wire_faults_test.py"
        profile_a = hosts.profile("a", args.source_dir, os.path.join(self.work, "host-a.xml"),
                                  made_by)
        profile_b = hosts.profile("b", args.source_dir, os.path.join(self.work, "host-b.xml"),
                                  made_by)
        run_id = str(random.SystemRandom().randrange(1, 2 ** 63))
        # As `sextant run` passes them: participant ids world 0, agent i -> i + 1.
        common = ["--domain", str(args.domain), "--run-id", run_id, "--max-peer-id",
                  str(AGENTS)]
        if self.secure:
            creds = os.path.join(self.work, "credentials")
            r = subprocess.run([args.sextant, "security", "init", creds, "--agents",
                                str(AGENTS)], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                               text=True)
            check(r.returncode == 0, f"sextant security init: {r.stdout}")
            common += ["--secure", creds]  # each process takes the identity of its role
        common.append("--profile-file")
        logs = os.path.join(self.out, "logs")
        launch_ns = time.time_ns()
        self.world = Process("world", hosts.names["a"],
                             [world_bin, self.scenario, "--out", self.out, "--launch-time-ns",
                              str(launch_ns), "--start-timeout", "40", "--quiet", *common,
                              profile_a, "--profile", PROFILE_NAME],
                             os.path.join(logs, "world.log"), self.work)
        run.processes.append(self.world)
        watcher.add(self.world)
        for i in range(AGENTS):
            p = Process(f"agent {i}", hosts.names["b"],
                        [agent_bin, "--agent", str(i), *common, profile_b, "--profile",
                         PROFILE_NAME], os.path.join(logs, f"agent-{i}.log"), self.work)
            run.processes.append(p)
            watcher.add(p)
            time.sleep(0.005)  # stagger start-up a little, as `sextant run` does
        record.save(pids=[p.pid for p in run.processes])
        self.agents = run.processes[1:]

        matched = wait_for(os.path.join(self.out, "events.jsonl"),
                           lambda e: e.get("event") == "all_matched", 45, "all_matched event")
        clock0 = launch_ns / 1e9 + matched["startup_s"]  # wall time of scenario time 0
        for t, label, action in sorted(self.schedule, key=lambda s: s[0]):
            delay = clock0 + t - time.time()
            if delay > 0:
                time.sleep(delay)
            self.applied.append((label, time.time()))  # from the command on
            action(hosts)
        self.clock0 = clock0
        duration = self._duration()
        deadline = clock0 + duration + 30
        while self.world.running():
            check(time.time() < deadline, f"{self.name}: the world did not finish within 30 s "
                                          f"of the scenario's end:\n{self.world.log_tail()}")
            time.sleep(0.05)
        self.dropped = hosts.dropped("b")  # the loss rules stay until the hosts go
        # An agent whose world left stops by itself.
        grace = time.time() + 3.0
        while any(a.running() for a in self.agents) and time.time() < grace:
            time.sleep(0.05)
        self.late = [a.label for a in self.agents if a.running()]
        self.agent_codes = {a.label: a.popen.poll() for a in self.agents}
        self.world_code = self.world.popen.returncode
        self.inodes = {p.label: p.netns_inode for p in run.processes}
        self.host_inodes = {h: hosts.inode(h) for h in hosts.hosts}
        self.summary = json.load(open(os.path.join(self.out, "summary.json")))
        self.events = read_events(self.out)
        self.errors = read_errors(self.out)

    def _duration(self):
        with open(self.scenario) as f:
            return float(re.search(r"duration: ([0-9.]+)", f.read()).group(1))

    def check_ran_well(self):
        """Exit 0 of the world and of every agent (each left by itself when the world did),
        every process in its host, no agent lost at the end, converged."""
        check(self.world_code == 0, f"{self.name}: the world exited {self.world_code}:\n"
                                    f"{self.world.log_tail()}")
        check(not self.late, f"{self.name}: agents still running 3 s after the world left: "
                             f"{self.late}")
        for a in self.agents:
            check(a.popen.returncode == 0,
                  f"{self.name}: {a.label} exited {a.popen.returncode}:\n{a.log_tail()}")
        check(self.inodes["world"] == self.host_inodes["a"] and
              all(self.inodes[a.label] == self.host_inodes["b"] for a in self.agents),
              f"{self.name}: processes outside their hosts: {self.inodes} {self.host_inodes}")
        s = self.summary
        check(s["agents_lost"] == [] and s["mode"] == "realtime" and s["agents"] == AGENTS,
              f"{self.name}: summary {s}")
        check(s["converged"], f"{self.name}: not converged: final bearing error "
                              f"{s['final_bearing_error']}, sync {s['final_sync_error']}")

    def fault_time(self, label):
        """Wall time (Unix seconds) at which the fault `label` was applied."""
        return next(t for name, t in self.applied if name == label)

    def scenario_time(self, wall):
        """The scenario time at wall time `wall`, from the nearest event that has both (the
        world stamps agent_lost / agent_back with the wall time it noticed them): a realtime
        world that fell behind (overruns) runs late against the clock's start."""
        stamped = [e for e in self.events if "unix_time" in e]
        if not stamped:
            return wall - self.clock0
        e = min(stamped, key=lambda e: abs(e["unix_time"] - wall))
        return e["t"] - (e["unix_time"] - wall)

    def converged_at(self):
        return converged_at(self.errors, self.summary["convergence_tolerance"])

    def counts(self):
        s = self.summary
        return {k: s.get(k, 0) for k in ("late_commands", "stale_commands", "missing_commands")}


# --- the cases ----------------------------------------------------------------------------------

def case_loss(args):
    """LOSS_PERCENT % of the UDP datagrams to and from the agents' host lost, whole run."""
    clean = WireRun(args, "loss-baseline", scenario_file(args, "loss", LOSS_DURATION), []).execute()
    clean.check_ran_well()
    label = f"loss {LOSS_PERCENT} %"
    lossy = WireRun(args, "loss", scenario_file(args, "loss", LOSS_DURATION),
                    [(0.0, label, lambda h: h.set_loss("b", LOSS_PERCENT))]).execute()
    lossy.check_ran_well()
    a, b = clean.counts(), lossy.counts()
    print(f"without loss: {a}, converged at {clean.converged_at()} s, final bearing error "
          f"{clean.summary['final_bearing_error']:.3g}")
    print(f"with {label} both ways on host B (nft dropped {lossy.dropped['in']} datagrams to B, "
          f"{lossy.dropped['out']} from B): {b}, converged at {lossy.converged_at()} s, final "
          f"bearing error {lossy.summary['final_bearing_error']:.3g}")
    check(lossy.dropped["in"] > 0 and lossy.dropped["out"] > 0,
          f"nft dropped nothing: {lossy.dropped}")
    check(b["late_commands"] + b["stale_commands"] > a["late_commands"] + a["stale_commands"],
          f"late + stale commands with loss {b} not above those without {a}")
    lost = [e for e in lossy.events if e.get("event") in ("agent_lost", "agent_back")]
    print(f"agent_lost / agent_back under loss: {len(lost)}")
    return clean, lossy


def partition_windows(run, windows, detected_within=LEASE + 1.0):
    """The world's record of the partitions of the agents' host, `windows` a list of (link down,
    link up) labels: in each window every agent lost once by liveliness about the lease after
    the link went down, and back once (the same process) after it came up, before the next
    window (`detected_within` seconds after it went down at the latest). Returns each window's
    measures (wall times of the detections)."""
    measures = []
    for k, (label_down, label_up) in enumerate(windows):
        down_wall, up_wall = run.fault_time(label_down), run.fault_time(label_up)
        next_down = run.fault_time(windows[k + 1][0]) if k + 1 < len(windows) else float("inf")
        down, up = run.scenario_time(down_wall), run.scenario_time(up_wall)
        during = [e for e in run.events if "unix_time" in e and
                  down_wall <= e["unix_time"] < next_down]
        lost = [e for e in during if e.get("event") == "agent_lost"]
        back = [e for e in during if e.get("event") == "agent_back"]
        window = f"link down {down:.2f} s - up {up:.2f} s"
        check(sorted(e["agent"] for e in lost) == list(range(AGENTS)),
              f"{window}: agent_lost events {lost}")
        check(all(e.get("reason") == "liveliness" for e in lost), f"agent_lost reasons: {lost}")
        check(sorted(e["agent"] for e in back) == list(range(AGENTS)),
              f"{window}: agent_back events {back}")
        detection = [e["unix_time"] - down_wall for e in lost]
        returned = [e["unix_time"] - up_wall for e in back]
        # About the lease after the agent's last assertion (nothing else tells the world): an
        # agent asserts every lease / 4, at its next main-loop poll (ASSERTED_EVERY), so the
        # lease ran out between that long and not at all before the link went down; and
        # within a second of it.
        check(all(LEASE - ASSERTED_EVERY - 0.05 <= d <= detected_within for d in detection),
              f"{window}: agent_lost {detection} s after the link went down (lease {LEASE} s, "
              f"expected within {detected_within} s)")
        check(all(0.0 <= r <= 5.0 for r in returned),
              f"{window}: agent_back {returned} s after the link came up")
        pids = {e["agent"]: e["pid"] for e in lost}
        for e in back:
            check(e.get("pid") in (None, pids[e["agent"]]),
                  f"{window}: agent {e['agent']} came back as another process: {e}")
        measures.append({"down": down, "up": up, "window": up_wall - down_wall,
                         "detection": (min(detection), max(detection)),
                         "back": (min(returned), max(returned))})
    at = run.converged_at()
    up = measures[-1]["up"]
    check(at is not None and at > up, f"converged at {at} s, the link came up last at {up:.2f} s")
    measures[-1]["converged_at"] = at
    measures[-1]["after_heal"] = at - up
    return measures


def partition_run(args, name, windows, duration):
    """One run with the agents' host partitioned over `windows`, [(start, length)] in scenario
    seconds; checked as partition_windows says. Returns the run and the measures."""
    schedule, labels = [], []
    for k, (at, length) in enumerate(windows):
        labels.append((f"link down {k}", f"link up {k}"))
        schedule += [(at, labels[-1][0], lambda h: h.link_down("b")),
                     (at + length, labels[-1][1], lambda h: h.link_up("b"))]
    run = WireRun(args, name, scenario_file(args, name, duration), schedule).execute()
    run.check_ran_well()
    measures = partition_windows(run, labels)
    for m in measures:
        print(f"partition of host B from {m['down']:.2f} s to {m['up']:.2f} s: agents lost "
              f"{m['detection'][0]:.2f}-{m['detection'][1]:.2f} s after the link went down, "
              f"back {m['back'][0]:.2f}-{m['back'][1]:.2f} s after it came up")
    last = measures[-1]
    print(f"converged at {last['converged_at']:.2f} s ({last['after_heal']:.2f} s after the "
          f"last heal), final bearing error {run.summary['final_bearing_error']:.3g}; "
          f"{run.counts()}")
    return run, measures


def case_partition(args):
    """Two partitions of the agents' host: one shorter than the 3 s participant lease (the
    agents' status writers become alive again), one longer (both sides drop the other's
    participants and discover them again)."""
    return partition_run(args, "partition", PARTITIONS, PARTITION_DURATION)


# Under --secure: loss over the first seconds, then a partition longer than the participant
# lease, so that both sides drop the other's participants and must authenticate again (a new
# PKI-DH handshake and key exchange per agent) before anything matches.
SECURE_LOSS = (0.0, 6.0)
SECURE_PARTITION = (8.0, 5.0)
SECURE_DURATION = 26.0


def secure_run(args, name="secure"):
    """One run of the world and 8 agents with DDS-Security across the two hosts: LOSS_PERCENT %
    of the datagrams to and from the agents' host lost over SECURE_LOSS, then the agents' host
    partitioned over SECURE_PARTITION. Checked: the run succeeds (every process exits 0, no
    agent lost at the end, every one the same process throughout), nft dropped datagrams both
    ways, every agent lost by liveliness in the partition and back after it, converged after
    the heal, and a secure run: on a topic per agent, the world's participant logging the 8
    agents it authenticated (common/dds join_watch.cpp), and no sample rejected."""
    loss_at, loss_until = SECURE_LOSS
    at, length = SECURE_PARTITION
    labels = [("link down 0", "link up 0")]
    dropped = {"in": 0, "out": 0}

    def loss_off(hosts):
        dropped.update(hosts.dropped("b"))  # the rules' counters go with them
        hosts.clear_loss("b")

    schedule = [(loss_at, f"loss {LOSS_PERCENT} %", lambda h: h.set_loss("b", LOSS_PERCENT)),
                (loss_until, "loss off", loss_off),
                (at, labels[0][0], lambda h: h.link_down("b")),
                (at + length, labels[0][1], lambda h: h.link_up("b"))]
    run = WireRun(args, name, scenario_file(args, name, SECURE_DURATION), schedule,
                  secure=True).execute()
    run.check_ran_well()
    s = run.summary
    check(s.get("rejected_samples", 0) == 0, f"{name}: rejections {s.get('rejections')}")
    check(s.get("topics") == "per-agent", f"{name}: topics {s.get('topics')}")
    with open(os.path.join(run.out, "logs", "world.log")) as f:
        joined = re.findall(r"security: sextant-world refused (\d+) participants without "
                            r"credentials and (\d+) whose authentication failed; (\d+) "
                            r"authenticated", f.read())
    check(joined == [("0", "0", str(AGENTS))],
          f"{name}: the world's count of participants refused and authenticated: {joined}")
    run.dropped = dropped
    check(dropped["in"] > 0 and dropped["out"] > 0, f"{name}: nft dropped nothing: {dropped}")
    # Under DDS-Security on the wire the world has noticed the partition only when the agents'
    # participant lease ran out (3.08 s in every run measured, against 0.72-1.0 s by the 1 s
    # liveliness lease of plain runs and of secure ones on one host: docs/reliability.md).
    (m,) = partition_windows(run, labels, detected_within=PARTICIPANT_LEASE + 1.0)
    lost_under_loss = [e for e in run.events if e.get("event") == "agent_lost" and
                       "unix_time" in e and e["unix_time"] < run.fault_time(labels[0][0])]
    print(f"secure: {LOSS_PERCENT} % loss {loss_at:g}-{loss_until:g} s (nft dropped "
          f"{run.dropped['in']} in, {run.dropped['out']} out; agents lost under it: "
          f"{len(lost_under_loss)}), partition {m['down']:.2f}-{m['up']:.2f} s: agents lost "
          f"{m['detection'][0]:.2f}-{m['detection'][1]:.2f} s after the link went down, back "
          f"{m['back'][0]:.2f}-{m['back'][1]:.2f} s after it came up; converged at "
          f"{m['converged_at']:.2f} s ({m['after_heal']:.2f} s after the heal); {run.counts()}")
    return run, m, lost_under_loss


def case_secure(args):
    return secure_run(args)


# --- the table of docs/reliability.md -------------------------------------------------------------

def sextant_cli(args, command, scenario, out, *extra, timeout=180):
    argv = [args.sextant, command, scenario, "--out", out, "--no-plot", "--quiet", *extra]
    r = subprocess.run(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                       timeout=timeout)
    return r.returncode, r.stdout


def table(args):
    """Runs the wire cases and the scripted faults and prints the markdown table."""
    rows = []
    tolerance = None

    def row(fault, where, detection, at, fault_end, summary, notes):
        nonlocal tolerance
        tolerance = summary["convergence_tolerance"]
        if at is None:
            converge = "not converged"
        elif fault_end is None or at <= fault_end:
            converge = f"{at:.2f} s"
        else:
            converge = f"{at:.2f} s ({at - fault_end:.2f} s after the fault)"
        rows.append((fault, where, detection, converge,
                     f"{summary['final_bearing_error']:.2g}", notes))

    def counts(s):
        text = f"late {s.get('late_commands', 0)}, stale {s.get('stale_commands', 0)}"
        return text + (f", overruns {s['overruns']}" if s.get("overruns") else "")

    def span(pair):
        return f"{pair[0]:.2f}-{pair[1]:.2f} s"

    two_hosts = "2 hosts (netns), UDP"
    # The reference: the same scenario in process, no DDS.
    base = scenario_file(args, "baseline", PARTITION_DURATION)
    out = os.path.join(args.work, "baseline-sim")
    code, output = sextant_cli(args, "sim", base, out)
    check(code == 0, f"sextant sim {base}: exit {code}\n{output}")
    s = json.load(open(os.path.join(out, "summary.json")))
    row("none", "sim", "-", converged_at(read_errors(out), s["convergence_tolerance"]), None, s,
        "in process, no DDS")

    # On the wire, between the two hosts.
    clean, lossy = case_loss(args)
    row("none", two_hosts, "-", clean.converged_at(), None, clean.summary,
        counts(clean.summary))
    row(f"loss {LOSS_PERCENT} % of UDP to and from the agents' host, whole run",
        two_hosts + ", nftables", "- (no agent lost)", lossy.converged_at(), None,
        lossy.summary, f"{counts(lossy.summary)}; nft dropped {lossy.dropped['in']} in, "
                       f"{lossy.dropped['out']} out")
    for at, length in ((2.0, 2.0), (2.0, 5.0)):
        run, (m,) = partition_run(args, f"partition-{length:g}s", [(at, length)],
                                  PARTITION_DURATION)
        row(f"partition of the agents' host (link down) {at:g}-{at + length:g} s",
            two_hosts + ", ip link", f"{span(m['detection'])} (agent_lost, 8 agents)",
            m["converged_at"], m["up"], run.summary,
            f"agent_back {span(m['back'])} after the link came up; {counts(run.summary)}")

    run, m, under_loss = secure_run(args)
    loss_at, loss_until = SECURE_LOSS
    at, length = SECURE_PARTITION
    row(f"--secure: loss {LOSS_PERCENT} % {loss_at:g}-{loss_until:g} s, then partition "
        f"{at:g}-{at + length:g} s", two_hosts + ", DDS-Security",
        f"{span(m['detection'])} (agent_lost, 8 agents)", m["converged_at"], m["up"],
        run.summary, f"agent_back (authenticated again) {span(m['back'])} after the link came "
                     f"up; agents lost under loss {len(under_loss)}; {counts(run.summary)}; nft "
                     f"dropped {run.dropped['in']} in, {run.dropped['out']} out")

    # Scripted faults (docs/scenarios.md): `sextant run` on one host over loopback, and `sim`.
    scripted = [
        ("kill agent 3 at 2 s, restart 3 s later (--kill-processes: SIGKILL, new process)",
         "{at: 2.0, kill: 3, restart_after: 3.0}", ["--kill-processes"], 5.0),
        ("drop 30 % of sensing samples, 2-8 s",
         "{at: 2.0, until: 8.0, drop: 0.3, topic: sensing}", [], 8.0),
        ("delay commands 50 +- 10 ms, 2-8 s",
         "{at: 2.0, until: 8.0, delay_ms: 50, jitter_ms: 10, topic: command}", [], 8.0),
        ("freeze agent 2, 2-5 s", "{at: 2.0, until: 5.0, freeze: 2}", [], 5.0),
    ]
    for k, (fault, spec, extra, end) in enumerate(scripted):
        scenario = scenario_file(args, f"scripted-{k}", PARTITION_DURATION, [spec])
        for command in ("run", "sim"):
            if command == "sim" and extra:
                continue  # a process kill is a thing of `run`
            out = os.path.join(args.work, f"scripted-{k}-{command}")
            shutil.rmtree(out, ignore_errors=True)
            opts = [*extra, "--domain", str(args.domain)] if command == "run" else []
            code, output = sextant_cli(args, command, scenario, out, *opts)
            check(code == 0, f"sextant {command} ({fault}): exit {code}\n{output}")
            s = json.load(open(os.path.join(out, "summary.json")))
            ev = read_events(out)
            at = converged_at(read_errors(out), s["convergence_tolerance"])
            detection, notes = "- (scripted: the world applies it)", (
                counts(s) if command == "run" else "in process, no DDS")
            if extra:
                killed = next(e["t"] for e in ev if e.get("event") == "agent_killed")
                lost = [e["t"] for e in ev if e.get("event") == "agent_lost"]
                back = [e["t"] for e in ev if e.get("event") == "agent_back"]
                check(lost and back, f"{fault}: no agent_lost / agent_back in {out}")
                detection = f"{lost[0] - killed:.2f} s (agent_lost)"
                notes = f"agent_back {back[0] - end:.2f} s after the restart; {counts(s)}"
            where = "1 host, loopback (SHM)" if command == "run" else "sim"
            row(fault, where, detection, at, end, s, notes)

    date = datetime.date.today().isoformat()
    print(f"\nFault runs of {date}: Fig. 12 with gain 2 (8 agents, 3-D), realtime at 100 Hz, "
          f"{PARTITION_DURATION:g} s ({LOSS_DURATION:g} s with loss); converged = the bearing and "
          f"sync errors stay within {tolerance:g} from then on.\n")
    header = ("fault", "where", "detection time", "converged at", "final bearing error",
              "notes")
    print("| " + " | ".join(header) + " |")
    print("|" + "|".join("---" for _ in header) + "|")
    for r in rows:
        print("| " + " | ".join(r) + " |")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("case", choices=["loss", "partition", "secure", "table"])
    parser.add_argument("--sextant", required=True)
    parser.add_argument("--source-dir", required=True)
    parser.add_argument("--work", default=None)
    parser.add_argument("--domain", type=int, default=64)
    args = parser.parse_args()
    args.sextant = os.path.abspath(args.sextant)
    args.source_dir = os.path.abspath(args.source_dir)
    if args.work is None:
        args.work = os.path.join(os.path.dirname(os.path.dirname(args.sextant)), "wire_faults")
    args.work = os.path.join(os.path.abspath(args.work), args.case)
    os.makedirs(args.work, exist_ok=True)

    def on_signal(signum, _frame):
        raise Interrupted(f"signal {signum}")

    for s in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(s, on_signal)
    started = time.time()
    try:
        {"loss": case_loss, "partition": case_partition, "secure": case_secure,
         "table": table}[args.case](args)
    except Skip as e:
        print(f"SKIP wire_faults {args.case}: {e}")
        return SKIP
    except Failure as e:
        print(f"FAIL wire_faults {args.case}: {e}")
        return 1
    except Interrupted as e:
        print(f"FAIL wire_faults {args.case}: interrupted ({e})")
        return 1
    print(f"PASS wire_faults {args.case} ({time.time() - started:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
