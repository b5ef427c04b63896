#!/usr/bin/env python3
"""A distributed run across two "hosts": two network namespaces joined by a veth pair.

The world runs in namespace A, the 8 agents of Fig. 12 in namespace B, all with a UDPv4-only
participant profile derived from deploy/profiles/udp.xml (addresses filled in per host, the
SHM transport removed: separate hosts share no memory). Nothing can leave the two namespaces:
they hold only `lo` and their end of the veth, with no route elsewhere; no multicast is used.

Asserted:
- the run converges and its trajectory.csv equals `sextant sim`'s byte for byte (lockstep);
- the world and every agent ran in the namespaces made here (their /proc/PID/ns/net inodes),
  the world in A, the agents in B;
- the data went over the veth: each veth end sent and received at least one packet (of at
  least 86 bytes) per sensing and per command sample (steps * agents each way), and in each
  namespace at least that many UDP datagrams reached a socket (the world is alone in A);
  neither namespace sent a multicast or broadcast packet;
- no shared memory connected the two sides (both namespaces see the same /dev/shm): no
  process maps a fast_datasharing_* file of the other side, the Fast DDS host ids (GUID prefix
  bytes 2-3) differ between the sides, and no SHM transport file is used;
- afterwards no process, namespace, veth or /dev/shm file of the test is left.

Exit 77 (ctest: skipped) when network namespaces cannot be made here (not root, no
CAP_NET_ADMIN, no `ip`).

usage: multihost_test.py --sextant BIN --source-dir DIR --work DIR [--domain 149] [--steps N]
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
import threading
import time

FIG12 = "deploy/scenarios/fig12_frameless_3d.yaml"
UDP_PROFILE = "deploy/profiles/udp.xml"
PROFILE_NAME = "sextant_udp"
SHM = "/dev/shm"
SKIP = 77
AGENTS = 8
# Ethernet + IPv4 + UDP headers (42 bytes) + RTPS header (20) + the smallest DATA
# submessage header (24): a lower bound on the wire size of one sample in its own packet.
MIN_SAMPLE_BYTES = 42 + 20 + 24


class Failure(Exception):
    pass


class Skip(Exception):
    pass


class Interrupted(Exception):
    pass


def check(condition, message):
    if not condition:
        raise Failure(message)


def sh(*argv, check_rc=True):
    """Runs a short command (ip ...) and returns its stdout."""
    result = subprocess.run(list(argv), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    if check_rc and result.returncode != 0:
        raise Failure(f"{' '.join(argv)} exited {result.returncode}: {result.stderr.strip()}")
    return result


# --- the two "hosts" ---------------------------------------------------------------------

def has_net_admin():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("CapEff:"):
                return bool(int(line.split()[1], 16) & (1 << 12))  # CAP_NET_ADMIN
    return False


def pid_alive(pid):
    return os.path.exists(f"/proc/{pid}")


def is_this_test(pid):
    """A live process running this test, other than this one."""
    if pid == os.getpid():
        return False
    try:
        with open(f"/proc/{pid}/cmdline", "rb") as f:
            return b"multihost_test" in f.read()
    except OSError:
        return False


def exe_name(pid):
    try:
        return os.path.basename(os.readlink(f"/proc/{pid}/exe"))
    except OSError:
        return ""


class Netns:
    """Namespaces sextant-mh-<pid>-a/b, veth smh<pid>a (in A, .1) <-> smh<pid>b (in B, .2)."""

    PATTERN = re.compile(r"^sextant-mh-(\d+)-[ab]$")

    def __init__(self):
        pid = os.getpid()
        self.names = {"a": f"sextant-mh-{pid}-a", "b": f"sextant-mh-{pid}-b"}
        self.ifaces = {"a": f"smh{pid}a", "b": f"smh{pid}b"}
        x = pid % 250 + 1
        self.addresses = {"a": f"10.231.{x}.1", "b": f"10.231.{x}.2"}
        self.created = []

    @staticmethod
    def remove_stale():
        """Namespaces of an earlier run of this test that was killed hard (its pid no longer
        runs this test): end the world and agents still in them (started by that run), then
        delete them."""
        listing = sh("ip", "netns", "list", check_rc=False).stdout
        for line in listing.splitlines():
            name = line.split()[0] if line.split() else ""
            m = Netns.PATTERN.match(name)
            if not m or is_this_test(int(m.group(1))):
                continue
            pids = [int(p) for p in sh("ip", "netns", "pids", name, check_rc=False).stdout.split()]
            for pid in pids:
                if exe_name(pid) in ("sextant-world", "sextant-agent"):
                    try:
                        os.kill(pid, signal.SIGKILL)  # a process of that earlier run, by pid
                    except OSError:
                        pass
            sh("ip", "netns", "del", name, check_rc=False)
            print(f"removed the stale namespace {name} of an earlier run ({len(pids)} processes)")

    def create(self):
        if shutil.which("ip") is None:
            raise Skip("no `ip` binary (iproute2) on PATH")
        if not has_net_admin():
            raise Skip("no CAP_NET_ADMIN (not root?): cannot create network namespaces")
        Netns.remove_stale()
        for side in "ab":
            r = sh("ip", "netns", "add", self.names[side], check_rc=False)
            if r.returncode != 0:
                if not self.created:
                    raise Skip(f"ip netns add is not permitted here: {r.stderr.strip()}")
                raise Failure(f"ip netns add {self.names[side]}: {r.stderr.strip()}")
            self.created.append(self.names[side])
        # The pair is born inside the namespaces: it never exists in the caller's namespace.
        sh("ip", "link", "add", self.ifaces["a"], "netns", self.names["a"], "type", "veth",
           "peer", "name", self.ifaces["b"], "netns", self.names["b"])
        for side in "ab":
            ns = self.names[side]
            sh("ip", "-n", ns, "link", "set", "lo", "up")
            sh("ip", "-n", ns, "addr", "add", self.addresses[side] + "/24", "dev",
               self.ifaces[side])
            # No IPv6 on the link: the kernel's own IPv6 multicast (neighbour discovery)
            # would hide that the run itself sends no multicast.
            sh("ip", "netns", "exec", ns, "sysctl", "-q", "-w",
               f"net.ipv6.conf.{self.ifaces[side]}.disable_ipv6=1", check_rc=False)
            sh("ip", "-n", ns, "link", "set", self.ifaces[side], "up")
        deadline = time.time() + 5
        while not all(self.link(side)["operstate"] == "UP" for side in "ab"):
            check(time.time() < deadline, "the veth pair did not come up within 5 s")
            time.sleep(0.05)

    def link(self, side):
        """`ip -s -j link show` of this side's veth, inside its namespace."""
        out = sh("ip", "-n", self.names[side], "-s", "-j", "link", "show", "dev",
                 self.ifaces[side]).stdout
        return json.loads(out)[0]

    def counters(self, side):
        stats = self.link(side)["stats64"]
        return {"rx_bytes": stats["rx"]["bytes"], "rx_packets": stats["rx"]["packets"],
                "tx_bytes": stats["tx"]["bytes"], "tx_packets": stats["tx"]["packets"]}

    def ip_counters(self, side):
        """Counters of the IP stack inside this side's namespace: Udp of /proc/net/snmp
        (InDatagrams: datagrams delivered to a socket there, not those to closed ports:
        NoPorts) and IpExt of /proc/net/netstat (OutMcastPkts, OutBcastPkts)."""
        out = sh("ip", "netns", "exec", self.names[side], "cat", "/proc/net/snmp",
                 "/proc/net/netstat").stdout
        counters = {}
        for group in ("Udp:", "IpExt:"):
            rows = [line.split()[1:] for line in out.splitlines() if line.startswith(group)]
            check(len(rows) == 2, f"no {group} counters in /proc/net of {self.names[side]}")
            counters.update({k: int(v) for k, v in zip(rows[0], rows[1])})
        return counters

    def inode(self, side):
        return os.stat(f"/run/netns/{self.names[side]}").st_ino

    def destroy(self):
        for side in "ab":
            if self.names[side] in self.created:
                sh("ip", "-n", self.names[side], "link", "del", self.ifaces[side],
                   check_rc=False)  # the peer goes with it
        for name in self.created:
            sh("ip", "netns", "del", name, check_rc=False)
        left = [n for n in self.created if os.path.exists(f"/run/netns/{n}")]
        self.created = []
        check(not left, f"network namespaces left: {left}")


def fastdds_datasharing_id(mac):
    """What Fast DDS 2.9 takes as the default data-sharing domain id on a host whose only
    non-loopback interface has this MAC (utils::default_domain_id: MD5 of the MACs, folded
    into 6 bytes). Two sides with different ids never match by data sharing."""
    digest = hashlib.md5(bytes.fromhex(mac.replace(":", ""))).digest()
    folded = [0] * 6
    for i, b in enumerate(digest):
        folded[i % 6] ^= b
    return bytes(folded).hex()


# --- profiles and scenario ----------------------------------------------------------------

def host_profile(args, this, peer, path):
    """deploy/profiles/udp.xml as the runtime docs say to use it on a host: this host's
    address and the peer's filled in; the SHM transport removed (hosts share no memory)."""
    with open(os.path.join(args.source_dir, UDP_PROFILE)) as f:
        text = f.read()
    check("THIS_HOST_ADDRESS" in text and "PEER_1_ADDRESS" in text,
          f"{UDP_PROFILE} no longer has the THIS_HOST_ADDRESS / PEER_1_ADDRESS placeholders")
    _, sep, body = text.partition("-->\n")
    check(sep, f"{UDP_PROFILE}: no leading comment")
    text = (f'<?xml version="1.0" encoding="UTF-8"?>\n<!-- Made by multihost_test.py from '
            f'{UDP_PROFILE} for the host {this} (peer {peer}), without SHM. -->\n' +
            body.replace("THIS_HOST_ADDRESS", this).replace("PEER_1_ADDRESS", peer))
    text, n = re.subn(r"(<userTransports>.*?)\s*<transport_id>sextant_shm</transport_id>",
                      r"\1", text, flags=re.S)
    check(n == 1, f"{UDP_PROFILE}: no sextant_shm transport in userTransports to remove")
    text, n = re.subn(r"\s*<transport_descriptor>\s*<transport_id>sextant_shm</transport_id>"
                      r".*?</transport_descriptor>", "", text, flags=re.S)
    check(n == 1, f"{UDP_PROFILE}: no sextant_shm transport descriptor to remove")
    check("SHM" not in text.split("-->", 1)[-1] and "ADDRESS" not in text,
          f"the profile made from {UDP_PROFILE} still has SHM or a placeholder:\n{text}")
    check(f'profile_name="{PROFILE_NAME}"' in text, f"{UDP_PROFILE}: no profile {PROFILE_NAME}")
    with open(path, "w") as f:
        f.write(text)
    return path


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


# --- processes ------------------------------------------------------------------------------

def child_env():
    env = dict(os.environ)
    for name in ("SEXTANT_DOMAIN", "SEXTANT_PROFILES_FILE", "SEXTANT_PROFILE",
                 "FASTRTPS_DEFAULT_PROFILES_FILE", "FASTDDS_DEFAULT_PROFILES_FILE",
                 "ROS_DISCOVERY_SERVER", "SEXTANT_TEST_DROP_SENSING_EVERY"):
        env.pop(name, None)
    return env


def _child_setup():
    # Own process group (a Ctrl-C reaches the test only, which stops the run), and die with
    # the test if it is killed hard. `ip netns exec` execs the binary in place (same pid), so
    # both survive into the binary.
    os.setpgid(0, 0)
    try:
        import ctypes
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except Exception:
        pass


class Process:
    def __init__(self, label, netns, argv, log, cwd):
        self.label = label
        self.binary = os.path.realpath(argv[0])
        self.argv = argv
        self.log = open(log, "w")
        self.popen = subprocess.Popen(["ip", "netns", "exec", netns, *argv], stdout=self.log,
                                      stderr=subprocess.STDOUT, cwd=cwd, env=child_env(),
                                      preexec_fn=_child_setup)
        self.pid = self.popen.pid
        self.netns_inode = None  # of the binary itself, once `ip` has exec'ed it

    def running(self):
        return self.popen.poll() is None

    def is_binary(self):
        try:
            return os.path.realpath(f"/proc/{self.pid}/exe") == self.binary
        except OSError:
            return False


class Watcher(threading.Thread):
    """Polls the run's processes: their network namespace and the /dev/shm files they map or
    hold open (data-sharing pools are mapped with their descriptors closed)."""

    def __init__(self, processes):
        super().__init__(daemon=True)
        self.processes = processes
        self.shm = {p.pid: set() for p in processes}
        self.done = threading.Event()

    def poll_once(self):
        for p in self.processes:
            if not p.is_binary():
                continue
            try:
                p.netns_inode = os.stat(f"/proc/{p.pid}/ns/net").st_ino
                for fd in os.listdir(f"/proc/{p.pid}/fd"):
                    target = os.readlink(f"/proc/{p.pid}/fd/{fd}")
                    if target.startswith(SHM + "/"):
                        self.shm[p.pid].add(os.path.basename(target))
                with open(f"/proc/{p.pid}/maps") as maps:
                    for line in maps:
                        path = line.split(maxsplit=5)[-1].strip()
                        if path.startswith(SHM + "/"):
                            name = os.path.basename(path).replace(" (deleted)", "")
                            self.shm[p.pid].add(name)
            except OSError:
                pass

    def run(self):
        while not self.done.is_set():
            self.poll_once()
            self.done.wait(0.1)

    def stop(self):
        self.done.set()
        self.join()


POOL = re.compile(r"^fast_datasharing_((?:[0-9a-f]{2}\.){11}[0-9a-f]{2})_[0-9a-f.]+$")


def guid_prefix(name):
    m = POOL.match(name)
    return m.group(1).split(".") if m else None


def prefix_pid_bits(prefix):
    return int(prefix[4], 16) | (int(prefix[5], 16) << 8)


def prefix_host_id(prefix):
    return prefix[2] + prefix[3]


class Run:
    """The world and the agents of one run, started by this test and stopped by pid."""

    def __init__(self):
        self.processes = []

    def stop(self, grace=2.0):
        for p in self.processes:
            if p.running():
                try:
                    os.kill(p.pid, signal.SIGTERM)  # our own child, by its pid
                except OSError:
                    pass
        deadline = time.time() + grace
        while any(p.running() for p in self.processes) and time.time() < deadline:
            time.sleep(0.05)
        for p in self.processes:
            if p.running():
                print(f"{p.label} (pid {p.pid}) did not stop within {grace} s; killing it")
                try:
                    os.kill(p.pid, signal.SIGKILL)  # our own child, by its pid
                except OSError:
                    pass
                p.popen.wait()
        for p in self.processes:
            p.log.close()


def shm_in_use():
    """/dev/shm files mapped or held open by any live process."""
    used = set()
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/maps") as maps:
                for line in maps:
                    path = line.split(maxsplit=5)[-1].strip()
                    if path.startswith(SHM + "/"):
                        used.add(os.path.basename(path).replace(" (deleted)", ""))
            for fd in os.listdir(f"/proc/{entry}/fd"):
                target = os.readlink(f"/proc/{entry}/fd/{fd}")
                if target.startswith(SHM + "/"):
                    used.add(os.path.basename(target))
        except OSError:
            pass
    return used


def shm_leftovers(before, seen, pids):
    """Files in /dev/shm made during the test by its processes (all of them ended): those
    they were seen to map or hold open, and data-sharing files carrying one of their pids in
    the GUID prefix (bytes 4-5: the low 16 bits); none that some live process still uses."""
    bits = {pid & 0xFFFF for pid in pids}
    found = []
    for name in os.listdir(SHM):
        if name in before:
            continue
        prefix = guid_prefix(name)
        stem = re.match(r"^(fastrtps_[0-9a-f]{16})(_el)?$", name)
        if (name in seen or (prefix and prefix_pid_bits(prefix) in bits)
                or (stem and (stem.group(1) in seen or stem.group(1) + "_el" in seen))):
            found.append(name)
    if found:
        used = shm_in_use()
        found = [n for n in found if n not in used]
    return found


def remove_shm(names):
    for name in names:
        try:
            os.remove(os.path.join(SHM, name))
        except OSError:
            pass


class State:
    """What this test made, on disk in its work directory, so that the next run can clean up
    after a run killed hard (SIGKILL, e.g. a ctest timeout): the namespaces, the pids of the
    world and the agents, the /dev/shm listing from before the run."""

    def __init__(self, path):
        self.path = path
        self.data = {"owner": os.getpid(), "netns": [], "pids": [], "shm_before": []}

    def save(self, **fields):
        self.data.update(fields)
        tmp = self.path + ".tmp"
        with open(tmp, "w") as f:
            json.dump(self.data, f)
        os.replace(tmp, self.path)

    @staticmethod
    def recover(path):
        try:
            with open(path) as f:
                data = json.load(f)
        except (OSError, ValueError):
            return
        owner = data.get("owner", 0)
        check(not is_this_test(owner),
              f"another multihost test (pid {owner}) uses this work directory")
        inodes = set()
        for name in data.get("netns", []):
            try:
                inodes.add(os.stat(f"/run/netns/{name}").st_ino)
            except OSError:
                pass
        pids = data.get("pids", [])
        for pid in pids:  # still alive only if it outlived its parent-death signal
            try:
                if os.stat(f"/proc/{pid}/ns/net").st_ino in inodes:
                    os.kill(pid, signal.SIGKILL)  # a process of that run, by its pid
            except OSError:
                pass
        deadline = time.time() + 5
        while any(pid_alive(pid) for pid in pids) and time.time() < deadline:
            time.sleep(0.05)
        removed = shm_leftovers(set(data.get("shm_before", [])), set(), pids)
        remove_shm(removed)
        for name in data.get("netns", []):
            if os.path.exists(f"/run/netns/{name}"):
                sh("ip", "netns", "del", name, check_rc=False)
        print(f"cleaned up after an earlier run (pid {owner}) killed hard: namespaces "
              f"{data.get('netns', [])}, {len(removed)} /dev/shm files")
        os.remove(path)


def port_of_domain(name, domain):
    m = re.match(r"^(?:sem\.)?fastrtps_port(\d+)", name)
    base = 7400 + 250 * domain
    return bool(m) and base <= int(m.group(1)) < base + 250


# --- the case ---------------------------------------------------------------------------------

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
    profile_a = host_profile(args, net.addresses["a"], net.addresses["b"],
                             os.path.join(args.work, "host-a.xml"))
    profile_b = host_profile(args, net.addresses["b"], net.addresses["a"],
                             os.path.join(args.work, "host-b.xml"))

    macs = {side: net.link(side)["address"] for side in "ab"}
    ds_ids = {side: fastdds_datasharing_id(macs[side]) for side in "ab"}
    print(f"host A: {net.names['a']} {net.ifaces['a']} {net.addresses['a']} mac {macs['a']} "
          f"(data-sharing domain id {ds_ids['a']})")
    print(f"host B: {net.names['b']} {net.ifaces['b']} {net.addresses['b']} mac {macs['b']} "
          f"(data-sharing domain id {ds_ids['b']})")
    check(ds_ids["a"] != ds_ids["b"], "both veth ends have the same MAC address")
    before = {side: {**net.counters(side), **net.ip_counters(side)} for side in "ab"}

    run_id = str(random.SystemRandom().randrange(1, 2 ** 63))
    # As `sextant run` passes them (coordinator/cmd_run.cpp): participant ids are world 0,
    # agent i -> i + 1, and only those are announced to.
    common = ["--domain", str(args.domain), "--run-id", run_id, "--max-peer-id", str(AGENTS),
              "--profile-file"]
    run = Run()
    state["run"] = run
    started = time.time()
    world = Process("world", net.names["a"],
                    [world_bin, scenario, "--out", out, "--launch-time-ns",
                     str(time.time_ns()), "--start-timeout", "40", "--quiet",
                     *common, profile_a, "--profile", PROFILE_NAME],
                    os.path.join(logs, "world.log"), args.work)
    run.processes.append(world)
    for i in range(AGENTS):
        run.processes.append(Process(f"agent {i}", net.names["b"],
                                     [agent_bin, "--agent", str(i), *common, profile_b,
                                      "--profile", PROFILE_NAME],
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
    after = {side: {**net.counters(side), **net.ip_counters(side)} for side in "ab"}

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
        check(a.read() == b.read(), "trajectory.csv of the two-host run differs from `sim`'s")

    # Two hosts: the world in A, every agent in B, neither in the test's own namespace.
    own = os.stat("/proc/self/ns/net").st_ino
    check(world.netns_inode == net.inode("a"),
          f"world net namespace {world.netns_inode}, namespace A is {net.inode('a')}")
    for a in agents:
        check(a.netns_inode == net.inode("b"),
              f"{a.label} net namespace {a.netns_inode}, namespace B is {net.inode('b')}")
    check(net.inode("a") != net.inode("b") and own not in (net.inode("a"), net.inode("b")),
          "the namespaces are not distinct")

    # The samples crossed the veth. The world is the only process in A: every command it
    # applied reached it in a UDP datagram of its own through A's veth, and every sensing
    # sample left A the same way to B's agents. Counted twice: packets through the veth (which
    # also carry discovery announcements to participant ports of the other side, some of them
    # closed) and datagrams delivered to a socket in the namespace (which do not count those).
    delta = {side: {k: after[side][k] - before[side][k] for k in after[side]} for side in "ab"}
    samples = steps * AGENTS
    for side in "ab":
        d = delta[side]
        print(f"{net.ifaces[side]}: tx {d['tx_packets']} packets {d['tx_bytes'] / 1e6:.2f} MB, "
              f"rx {d['rx_packets']} packets {d['rx_bytes'] / 1e6:.2f} MB; multicast sent "
              f"{d['OutMcastPkts']}; UDP delivered in "
              f"{net.names[side]} {d['InDatagrams']}, to closed ports {d['NoPorts']}")
    print(f"({samples} sensing samples A -> B, {samples} commands B -> A)")
    for side, k in (("a", "tx"), ("a", "rx"), ("b", "tx"), ("b", "rx")):
        d = delta[side]
        check(d[k + "_packets"] >= samples,
              f"veth {side.upper()} {k}: {d[k + '_packets']} packets < {samples} samples")
        check(d[k + "_bytes"] >= samples * MIN_SAMPLE_BYTES,
              f"veth {side.upper()} {k}: {d[k + '_bytes']} bytes < {samples} samples of at "
              f"least {MIN_SAMPLE_BYTES} bytes")
    for side in "ab":
        check(delta[side]["OutMcastPkts"] == 0 and delta[side]["OutBcastPkts"] == 0,
              f"{net.names[side]} sent {delta[side]['OutMcastPkts']} multicast and "
              f"{delta[side]['OutBcastPkts']} broadcast packets")
        check(delta[side]["InDatagrams"] >= samples,
              f"{net.names[side]}: {delta[side]['InDatagrams']} UDP datagrams delivered < "
              f"{samples} samples")

    # No shared memory between the hosts. Every data-sharing file carries the GUID prefix of
    # its owner (a writer's pool, a reader's notification segment); a data-shared sample
    # would have the reader map the writer's pool and the writer map the reader's segment.
    prefixes = {}
    for p in run.processes:
        own_files = [guid_prefix(n) for n in watcher.shm[p.pid]
                     if guid_prefix(n) and prefix_pid_bits(guid_prefix(n)) == p.pid & 0xFFFF]
        check(own_files, f"{p.label} mapped no data-sharing file of its own: the check itself "
                         f"is blind (seen: {sorted(watcher.shm[p.pid])})")
        prefixes[p.pid] = {".".join(x[:8]): prefix_host_id(x) for x in own_files}
    world_prefixes = prefixes[world.pid]
    agent_prefixes = set().union(*(prefixes[a.pid] for a in agents))
    for p in run.processes:
        other = agent_prefixes if p is world else world_prefixes
        foreign = [n for n in watcher.shm[p.pid]
                   if guid_prefix(n) and ".".join(guid_prefix(n)[:8]) in other]
        check(not foreign, f"{p.label} mapped data-sharing files of the other host: {foreign}")
    # The host id is what Fast DDS compares to decide that a locator (SHM) is of its own host;
    # it hashes the host's IPv4 addresses, so each namespace has its own.
    hosts_a = set(world_prefixes.values())
    hosts_b = set().union(*(prefixes[a.pid].values() for a in agents))
    check(len(hosts_a) == 1 and len(hosts_b) == 1 and hosts_a != hosts_b,
          f"Fast DDS host ids (GUID prefix bytes 2-3): world {hosts_a}, agents {hosts_b}")
    shm_transport = [n for n in set().union(*watcher.shm.values()) if n.startswith("fastrtps_")]
    shm_transport += [n for n in os.listdir(SHM) if port_of_domain(n, args.domain)]
    check(not shm_transport, f"SHM transport files used by the run: {sorted(shm_transport)}")
    print(f"Fast DDS host id: world {hosts_a.pop()}, agents {hosts_b.pop()}; no data-sharing "
          f"file mapped across the hosts")
    print(f"run: {steps} steps, startup {s['startup_s']:.2f} s, world + agents {elapsed:.1f} s, "
          f"sensing resent {s.get('sensing_resent')}")


def cleanup(net, state, shm_before):
    """Processes by pid, then their /dev/shm files, then the namespaces; returns problems."""
    problems = []
    run, watcher = state.get("run"), state.get("watcher")
    if watcher is not None and watcher.is_alive():
        watcher.stop()
    pids = []
    if run is not None:
        run.stop()
        pids = [p.pid for p in run.processes]
    seen = set().union(*watcher.shm.values()) if watcher is not None else set()
    removed = shm_leftovers(shm_before, seen, pids)
    remove_shm(removed)
    if removed:
        print(f"removed {len(removed)} /dev/shm files left by the run's processes")
    try:
        net.destroy()
    except Failure as e:
        problems.append(str(e))
    left = shm_leftovers(shm_before, seen, pids)
    if left:
        problems.append(f"/dev/shm files of the run left: {left}")
    alive = [pid for pid in pids if pid_alive(pid)]
    if alive:
        problems.append(f"processes of the run left: {alive}")
    if not problems and "record" in state:
        os.remove(state["record"].path)
    return problems


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--sextant", required=True)
    parser.add_argument("--source-dir", required=True)
    parser.add_argument("--work", required=True)
    parser.add_argument("--domain", type=int, default=149)
    parser.add_argument("--steps", type=int, default=None,
                        help="shorten the scenario to this many steps (default: all 3000)")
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
    net = Netns()
    state = {}
    failure = None
    try:
        try:
            State.recover(state_path)
            shutil.rmtree(args.work, ignore_errors=True)
            os.makedirs(args.work)
            shm_before = set(os.listdir(SHM))
            state["record"] = State(state_path)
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
