#!/usr/bin/env python3
"""A distributed run across "hosts": network namespaces joined by a veth pair (two hosts) or
by veth pairs on a bridge (more).

The world runs in namespace A, the 8 agents of Fig. 12 in the others (agent i on the
(i mod (hosts - 1))-th of them), all with a UDPv4-only participant profile derived from
deploy/profiles/udp.xml (addresses filled in per host, the SHM transport removed: separate
hosts share no memory). With `--discovery server` the world is the run's discovery server at
its address on A and every agent its client, on a topic per agent, as `sextant run` sets up a
large run (docs/runtime.md, "Across hosts"). Nothing can leave the namespaces: they hold only
`lo` and their end of a veth, with no route elsewhere; no multicast is used.

Asserted:
- the run converges and its trajectory.csv equals `sextant sim`'s byte for byte (lockstep);
- the world and every agent ran in the namespaces made here (their /proc/PID/ns/net inodes),
  the world in A, each agent in its host;
- the data went over the veths: A's veth sent and received at least one packet (of at least
  86 bytes) per sensing and per command sample (steps * agents each way), each agent host's
  veth at least one per sample of its agents, and in each namespace at least that many UDP
  datagrams reached a socket (the world is alone in A); no namespace sent a multicast or
  broadcast packet;
- no shared memory connected the two sides (both namespaces see the same /dev/shm): no
  process maps a fast_datasharing_* pool (data sharing is off in the profiles) and no SHM
  transport file is used, with every process's maps read while it ran;
- afterwards no process, namespace, veth or /dev/shm file of the test is left.

Exit 77 (ctest: skipped) when network namespaces cannot be made here (not root, no
CAP_NET_ADMIN, no `ip`). The namespaces, processes and /dev/shm bookkeeping are
deploy/netns/hosts.py's.

usage: multihost_test.py --sextant BIN --source-dir DIR --work DIR [--domain 49] [--steps N]
                         [--hosts 2..8] [--discovery simple|server]
"""
import argparse
import hashlib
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
                   Watcher, check, cleanup as cleanup_run, port_of_domain)

FIG12 = "deploy/scenarios/fig12_frameless_3d.yaml"
SKIP = 77
AGENTS = 8
OWNER = "multihost_test"
# Ethernet + IPv4 + UDP headers (42 bytes) + RTPS header (20) + the smallest DATA
# submessage header (24): a lower bound on the wire size of one sample in its own packet.
MIN_SAMPLE_BYTES = 42 + 20 + 24


class Interrupted(Exception):
    pass


# --- the two "hosts" (deploy/netns/hosts.py) and the data-sharing ids --------------------

def fastdds_datasharing_id(mac):
    """What Fast DDS 2.9 takes as the default data-sharing domain id on a host whose only
    non-loopback interface has this MAC (utils::default_domain_id: MD5 of the MACs, folded
    into 6 bytes). Two sides with different ids never match by data sharing."""
    digest = hashlib.md5(bytes.fromhex(mac.replace(":", ""))).digest()
    folded = [0] * 6
    for i, b in enumerate(digest):
        folded[i % 6] ^= b
    return bytes(folded).hex()


# --- scenario ------------------------------------------------------------------------------

def scenario_file(args):
    path = os.path.join(args.source_dir, FIG12)
    if args.steps is None:
        return path, 3000
    with open(path) as f:
        text = f.read()
    text, n = re.subn(r"^integration:.*$",
                      f"integration: {{dt: 0.01, duration: {args.steps / 100.0!r}}}", text,
                      flags=re.M)
    check(n == 1, "fig12 scenario has no one-line integration block")
    short = os.path.join(args.work, "fig12-short.yaml")
    with open(short, "w") as f:
        f.write(text)
    return short, args.steps


# --- the case ------------------------------------------------------------------------------

def multihost(args, net, state):
    bin_dir = os.path.dirname(os.path.realpath(args.sextant))
    world_bin = os.path.join(bin_dir, "sextant-world")
    agent_bin = os.path.join(bin_dir, "sextant-agent")
    for b in (args.sextant, world_bin, agent_bin):
        check(os.access(b, os.X_OK), f"{b} is not an executable")
    scenario, steps = scenario_file(args)
    out = os.path.join(args.work, "run")
    sim_out = os.path.join(args.work, "sim")
    logs = os.path.join(out, "logs")
    os.makedirs(logs)
    hosts = net.hosts
    profiles = {h: net.profile(h, args.source_dir, os.path.join(args.work, f"host-{h}.xml"),
                               "multihost_test.py") for h in hosts}
    # The world alone on A, agent i on the (i mod (hosts - 1))-th of the others.
    host_of = {i: hosts[1 + i % (len(hosts) - 1)] for i in range(AGENTS)}
    agents_on = {h: sum(1 for i in host_of if host_of[i] == h) for h in hosts}
    agents_on["a"] = AGENTS  # the world talks to every agent

    macs = {side: net.link(side)["address"] for side in hosts}
    ds_ids = {side: fastdds_datasharing_id(macs[side]) for side in hosts}
    for h in hosts:
        print(f"host {h.upper()}: {net.names[h]} {net.ifaces[h]} {net.addresses[h]} mac "
              f"{macs[h]} (data-sharing domain id {ds_ids[h]}), agents "
              f"{[i for i in host_of if host_of[i] == h] if h != 'a' else 'none: the world'}")
    check(len(set(ds_ids.values())) == len(hosts), "two veth ends have the same MAC address")
    before = {side: {**net.counters(side), **net.ip_counters(side)} for side in hosts}

    run_id = str(random.SystemRandom().randrange(1, 2 ** 63))
    # As `sextant run` passes them (coordinator/cmd_run.cpp): participant ids are world 0,
    # agent i -> i + 1, and only those are announced to.
    common = ["--domain", str(args.domain), "--run-id", run_id, "--max-peer-id", str(AGENTS),
              "--profile-file"]
    # The world's discovery server at its address on A, every agent its client (the address
    # as on real machines: docs/runtime.md), on a topic per agent; as `run` sets up above 32.
    world_discovery, agent_discovery = [], []
    if args.discovery == "server":
        world_discovery = ["--discovery", "server", "--discovery-address", net.addresses["a"],
                           "--topics", "per-agent"]
        agent_discovery = ["--discovery", "client", "--discovery-address", net.addresses["a"],
                           "--topics", "per-agent"]
    run = Run()
    state["run"] = run
    started = time.time()
    world = Process("world", net.names["a"],
                    [world_bin, scenario, "--out", out, "--launch-time-ns",
                     str(time.time_ns()), "--start-timeout", "40", "--quiet",
                     *common, profiles["a"], "--profile", PROFILE_NAME, *world_discovery],
                    os.path.join(logs, "world.log"), args.work)
    run.processes.append(world)
    for i in range(AGENTS):
        run.processes.append(Process(f"agent {i}", net.names[host_of[i]],
                                     [agent_bin, "--agent", str(i), *common,
                                      profiles[host_of[i]], "--profile", PROFILE_NAME,
                                      *agent_discovery],
                                     os.path.join(logs, f"agent-{i}.log"), args.work))
        time.sleep(0.005)  # stagger start-up a little, as `sextant run` does
    state["record"].save(pids=[p.pid for p in run.processes])
    watcher = Watcher(run.processes)
    state["watcher"] = watcher
    watcher.start()

    deadline = time.time() + args.timeout
    while world.running():
        check(time.time() < deadline, f"the world did not finish within {args.timeout} s")
        time.sleep(0.05)
    agents = run.processes[1:]
    # An agent whose world left stops by itself; give them a moment, then end the rest.
    grace = time.time() + 3.0
    while any(a.running() for a in agents) and time.time() < grace:
        time.sleep(0.05)
    watcher.stop()
    late = [a.label for a in agents if a.running()]
    run.stop()
    elapsed = time.time() - started
    after = {side: {**net.counters(side), **net.ip_counters(side)} for side in hosts}

    def log_tail(p):
        with open(os.path.join(logs, "world.log" if p is world else
                               f"agent-{p.label.split()[1]}.log")) as f:
            return f.read()[-2000:]

    check(world.popen.returncode == 0,
          f"the world exited {world.popen.returncode}:\n{log_tail(world)}")
    check(not late, f"agents still running 3 s after the world left: {late}")
    for a in agents:
        check(a.popen.returncode == 0, f"{a.label} exited {a.popen.returncode}:\n{log_tail(a)}")

    # The run itself: converged, every agent answered every step, equal to `sim`.
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f)
    check(s["converged"] and s["agents"] == AGENTS and s["steps"] == steps
          and s["mode"] == "lockstep" and s["agents_lost"] == [], f"summary: {s}")
    check(s["discovery"] == args.discovery and
          s["topics"] == ("per-agent" if args.discovery == "server" else "shared"),
          f"summary: discovery {s['discovery']}, topics {s['topics']}")
    result = subprocess.run([args.sextant, "sim", scenario, "--out", sim_out, "--no-plot",
                             "--quiet"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True)
    check(result.returncode == 0, "sextant sim failed:\n" + result.stdout)
    with open(os.path.join(out, "events.jsonl")) as f:
        last = json.loads([line for line in f if line.strip()][-1])
    check(sorted(e["commands"] for e in last.get("agents", [])) == [steps] * AGENTS,
          f"not every agent's command of every step was applied: {last}")
    with open(os.path.join(out, "trajectory.csv"), "rb") as a, \
            open(os.path.join(sim_out, "trajectory.csv"), "rb") as b:
        check(a.read() == b.read(),
              f"trajectory.csv of the {len(hosts)}-host run differs from `sim`'s")

    # The hosts: the world in A, every agent in its host, none in the test's own namespace.
    own = os.stat("/proc/self/ns/net").st_ino
    check(world.netns_inode == net.inode("a"),
          f"world net namespace {world.netns_inode}, namespace A is {net.inode('a')}")
    for i, a in enumerate(agents):
        h = host_of[i]
        check(a.netns_inode == net.inode(h),
              f"{a.label} net namespace {a.netns_inode}, namespace {h.upper()} is {net.inode(h)}")
    inodes = [net.inode(h) for h in hosts]
    check(len(set(inodes)) == len(hosts) and own not in inodes,
          "the namespaces are not distinct")

    # The samples crossed the veths. The world is the only process in A: every command it
    # applied reached it in a UDP datagram of its own through A's veth, and every sensing
    # sample left A the same way to its agent's host. Counted twice: packets through the veth
    # (which also carry discovery announcements to participant ports of the other side, some
    # of them closed) and datagrams delivered to a socket in the namespace (which do not count
    # those).
    delta = {side: {k: after[side][k] - before[side][k] for k in after[side]} for side in hosts}
    samples = steps * AGENTS
    for side in hosts:
        d = delta[side]
        print(f"{net.ifaces[side]}: tx {d['tx_packets']} packets {d['tx_bytes'] / 1e6:.2f} MB, "
              f"rx {d['rx_packets']} packets {d['rx_bytes'] / 1e6:.2f} MB; multicast sent "
              f"{d['OutMcastPkts']}; UDP delivered in "
              f"{net.names[side]} {d['InDatagrams']}, to closed ports {d['NoPorts']}")
    print(f"({samples} sensing samples from A, {samples} commands to A)")
    for side in hosts:
        due = steps * agents_on[side]  # samples each way through this host's veth
        for k in ("tx", "rx"):
            d = delta[side]
            check(d[k + "_packets"] >= due,
                  f"veth {side.upper()} {k}: {d[k + '_packets']} packets < {due} samples")
            check(d[k + "_bytes"] >= due * MIN_SAMPLE_BYTES,
                  f"veth {side.upper()} {k}: {d[k + '_bytes']} bytes < {due} samples of at "
                  f"least {MIN_SAMPLE_BYTES} bytes")
        check(delta[side]["OutMcastPkts"] == 0 and delta[side]["OutBcastPkts"] == 0,
              f"{net.names[side]} sent {delta[side]['OutMcastPkts']} multicast and "
              f"{delta[side]['OutBcastPkts']} broadcast packets")
        check(delta[side]["InDatagrams"] >= due,
              f"{net.names[side]}: {delta[side]['InDatagrams']} UDP datagrams delivered < "
              f"{due} samples")

    # No shared memory between the hosts (both namespaces see the same /dev/shm): no process
    # maps a data-sharing pool at all (the profiles turn data sharing off: topics.xml) nor an
    # SHM transport file (below). The watcher read every process's maps while it ran.
    for p in run.processes:
        check(watcher.saw_fastdds.get(p.pid), f"{p.label}: the watcher never read its maps "
                                              f"(no libfastrtps seen): the check itself is blind")
        pools = sorted(n for n in watcher.shm[p.pid] if n.startswith("fast_datasharing_"))
        check(not pools, f"{p.label} mapped data-sharing pools: {pools}")
    shm_transport = [n for n in set().union(*watcher.shm.values()) if n.startswith("fastrtps_")]
    shm_transport += [n for n in os.listdir(SHM) if port_of_domain(n, args.domain)]
    check(not shm_transport, f"SHM transport files used by the run: {sorted(shm_transport)}")
    print("no data-sharing pool and no SHM transport file mapped by any process of the run")
    print(f"run: {steps} steps, startup {s['startup_s']:.2f} s, world + agents {elapsed:.1f} s, "
          f"sensing resent {s.get('sensing_resent')}")


def cleanup(net, state, shm_before):
    """Processes by pid, then their /dev/shm files, then the namespaces; returns problems."""
    return cleanup_run(net, state.get("run"), state.get("watcher"), shm_before,
                       state.get("record"))


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--sextant", required=True)
    parser.add_argument("--source-dir", required=True)
    parser.add_argument("--work", required=True)
    parser.add_argument("--domain", type=int, default=49)
    parser.add_argument("--steps", type=int, default=None,
                        help="shorten the scenario to this many steps (default: all 3000)")
    parser.add_argument("--hosts", type=int, default=2, help="hosts: A for the world, the "
                        "agents on the others (default 2)")
    parser.add_argument("--discovery", choices=("simple", "server"), default="simple",
                        help="simple (default), or the world as the run's discovery server")
    parser.add_argument("--timeout", type=float, default=120.0,
                        help="seconds the world may take from start to exit")
    args = parser.parse_args()
    args.sextant = os.path.abspath(args.sextant)
    args.source_dir = os.path.abspath(args.source_dir)
    args.work = os.path.join(os.path.abspath(args.work), "multihost")
    state_path = os.path.join(args.work, "state.json")

    def on_signal(signum, _frame):
        raise Interrupted(f"signal {signum}")

    for s in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(s, on_signal)

    started = time.time()
    if not 2 <= args.hosts <= 8:
        parser.error("--hosts: 2..8")
    net = Hosts(args.hosts, tag="mh", owner=OWNER)
    state = {}
    failure = None
    try:
        try:
            State.recover(state_path, OWNER)
            shutil.rmtree(args.work, ignore_errors=True)
            os.makedirs(args.work)
            shm_before = set(os.listdir(SHM))
            state["record"] = State(state_path, OWNER)
            state["record"].save(netns=list(net.names.values()), shm_before=sorted(shm_before))
            net.create()
            multihost(args, net, state)
        finally:
            for s in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
                signal.signal(s, signal.SIG_IGN)  # let the cleanup finish
            problems = cleanup(net, state, shm_before) if "record" in state else []
    except Skip as e:
        print(f"SKIP multihost: {e}")
        return SKIP if not problems else 1
    except Failure as e:
        failure = str(e)
    except Interrupted as e:
        failure = f"interrupted ({e})"
    for p in problems:
        print(f"FAIL multihost: cleanup: {p}")
    if failure is not None:
        print(f"FAIL multihost: {failure}")
    if failure is not None or problems:
        return 1
    print(f"PASS multihost ({time.time() - started:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
