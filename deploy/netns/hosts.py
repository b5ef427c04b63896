#!/usr/bin/env python3
"""Hosts on one machine for multi-host runs and faults on the wire (docs/runtime.md "Across
hosts", docs/reliability.md).

A "host" is a network namespace holding only `lo` and one end of a veth pair: two hosts are
joined directly by their pair, more through a bridge in a further "switch" namespace. Each host
has a private address 10.<net>.<x>.<k> (x from the caller's pid), IPv6 off on the link, no
route anywhere else: nothing a process in it sends can leave the namespaces made here.

Faults on the wire, applied inside a host's namespace only (tc netem is not available on these
machines: the kernel has no netem qdisc):
- loss: nftables rules of family netdev on the host's veth (hook ingress: packets to the host,
  hook egress: packets from it) dropping UDP datagrams with `numgen random`. At the device,
  not in the IP stack: a datagram dropped on the inet output path fails the sender's sendto()
  with EPERM, which no network does; on the wire it is simply gone.
- partition: the host's veth set down (`ip link set down`) for a window, then up again.

Also here, shared by the tests that run Sextant's processes on such hosts: the udp.xml profile
filled in per host, processes started in a host (`ip netns exec`, which execs in place: the
pid is the binary's), the /dev/shm files they leave, and an on-disk record of what a test made
so that the next run cleans up after one killed hard.

Needs root or CAP_NET_ADMIN and `ip` (and `nft` for loss); `Skip` is raised otherwise.

    python3 deploy/netns/hosts.py selftest    # 3 hosts: UDP between all, loss, partition
"""
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time

SHM = "/dev/shm"
UDP_PROFILE = "deploy/profiles/udp.xml"
PROFILE_NAME = "sextant_udp"
LETTERS = "abcdefgh"
NFT_TABLE = "sextant_wire"


class Failure(Exception):
    pass


class Skip(Exception):
    pass


def check(condition, message):
    if not condition:
        raise Failure(message)


def sh(*argv, check_rc=True, input_text=None):
    """Runs a short command (ip, nft, ...) and returns its CompletedProcess."""
    result = subprocess.run(list(argv), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, input=input_text)
    if check_rc and result.returncode != 0:
        raise Failure(f"{' '.join(argv)} exited {result.returncode}: {result.stderr.strip()}")
    return result


def has_net_admin():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("CapEff:"):
                return bool(int(line.split()[1], 16) & (1 << 12))  # CAP_NET_ADMIN
    return False


def pid_alive(pid):
    return os.path.exists(f"/proc/{pid}")


def runs(pid, marker):
    """A live process other than this one whose command line contains `marker`."""
    if pid == os.getpid():
        return False
    try:
        with open(f"/proc/{pid}/cmdline", "rb") as f:
            return marker.encode() in f.read()
    except OSError:
        return False


def exe_name(pid):
    try:
        return os.path.basename(os.readlink(f"/proc/{pid}/exe"))
    except OSError:
        return ""


# --- the hosts ---------------------------------------------------------------------------------

class Hosts:
    """Namespaces sextant-<tag>-<pid>-<h> for h in a, b, ...; host h's veth is s<tag><pid><h>
    with address 10.<net>.<x>.<k> (k = 1, 2, ...). Two hosts: one veth pair between them.
    More: each host's pair ends in the namespace sextant-<tag>-<pid>-sw (s<tag><pid><h>s),
    on a bridge there.

    `owner` is a string in the command line of the program that makes them (its script name):
    namespaces of this tag whose pid no longer runs it are left from a run killed hard, and
    create() removes them."""

    def __init__(self, count=2, tag="mh", owner="multihost_test", net=231):
        check(2 <= count <= len(LETTERS), f"hosts: {count} hosts, 2..{len(LETTERS)} possible")
        check(re.fullmatch(r"[a-z]{1,4}", tag) is not None, f"hosts: tag {tag!r}")
        pid = os.getpid()
        self.tag, self.owner = tag, owner
        self.hosts = list(LETTERS[:count])
        self.names = {h: f"sextant-{tag}-{pid}-{h}" for h in self.hosts}
        self.ifaces = {h: f"s{tag}{pid}{h}" for h in self.hosts}
        x = pid % 250 + 1
        self.addresses = {h: f"10.{net}.{x}.{k + 1}" for k, h in enumerate(self.hosts)}
        self.switch = f"sextant-{tag}-{pid}-sw" if count > 2 else None
        self.created = []

    def all_names(self):
        return list(self.names.values()) + ([self.switch] if self.switch else [])

    def remove_stale(self):
        """Namespaces of an earlier run killed hard (its pid no longer runs `owner`): end the
        world and agents still in them (started by that run), then delete them."""
        pattern = re.compile(rf"^sextant-{self.tag}-(\d+)-(?:[{LETTERS}]|sw)$")
        listing = sh("ip", "netns", "list", check_rc=False).stdout
        for line in listing.splitlines():
            name = line.split()[0] if line.split() else ""
            m = pattern.match(name)
            if not m or runs(int(m.group(1)), self.owner):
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

    def _add_netns(self, name):
        r = sh("ip", "netns", "add", name, check_rc=False)
        if r.returncode != 0:
            if not self.created:
                raise Skip(f"ip netns add is not permitted here: {r.stderr.strip()}")
            raise Failure(f"ip netns add {name}: {r.stderr.strip()}")
        self.created.append(name)

    def create(self):
        if shutil.which("ip") is None:
            raise Skip("no `ip` binary (iproute2) on PATH")
        if not has_net_admin():
            raise Skip("no CAP_NET_ADMIN (not root?): cannot create network namespaces")
        self.remove_stale()
        for h in self.hosts:
            self._add_netns(self.names[h])
        # Every pair is born inside the namespaces: it never exists in the caller's namespace.
        if self.switch is None:
            a, b = self.hosts
            sh("ip", "link", "add", self.ifaces[a], "netns", self.names[a], "type", "veth",
               "peer", "name", self.ifaces[b], "netns", self.names[b])
        else:
            self._add_netns(self.switch)
            sw = self.switch
            sh("ip", "-n", sw, "link", "add", "br0", "type", "bridge")
            sh("ip", "netns", "exec", sw, "sysctl", "-q", "-w",
               "net.ipv6.conf.br0.disable_ipv6=1", check_rc=False)
            for h in self.hosts:
                port = self.ifaces[h] + "s"
                sh("ip", "link", "add", self.ifaces[h], "netns", self.names[h], "type", "veth",
                   "peer", "name", port, "netns", sw)
                sh("ip", "netns", "exec", sw, "sysctl", "-q", "-w",
                   f"net.ipv6.conf.{port}.disable_ipv6=1", check_rc=False)
                sh("ip", "-n", sw, "link", "set", port, "master", "br0")
                sh("ip", "-n", sw, "link", "set", port, "up")
            sh("ip", "-n", sw, "link", "set", "br0", "up")
        for h in self.hosts:
            ns = self.names[h]
            sh("ip", "-n", ns, "link", "set", "lo", "up")
            sh("ip", "-n", ns, "addr", "add", self.addresses[h] + "/24", "dev", self.ifaces[h])
            # No IPv6 on the link: the kernel's own IPv6 multicast (neighbour discovery)
            # would hide that a run itself sends no multicast.
            sh("ip", "netns", "exec", ns, "sysctl", "-q", "-w",
               f"net.ipv6.conf.{self.ifaces[h]}.disable_ipv6=1", check_rc=False)
            sh("ip", "-n", ns, "link", "set", self.ifaces[h], "up")
        self.wait_up(self.hosts)

    def wait_up(self, hosts, timeout=5.0):
        deadline = time.time() + timeout
        while not all(self.link(h)["operstate"] == "UP" for h in hosts):
            check(time.time() < deadline, f"the veths of {hosts} did not come up within "
                                          f"{timeout} s")
            time.sleep(0.02)

    def link(self, h):
        """`ip -s -j link show` of host h's veth, inside its namespace."""
        out = sh("ip", "-n", self.names[h], "-s", "-j", "link", "show", "dev",
                 self.ifaces[h]).stdout
        return json.loads(out)[0]

    def counters(self, h):
        stats = self.link(h)["stats64"]
        return {"rx_bytes": stats["rx"]["bytes"], "rx_packets": stats["rx"]["packets"],
                "tx_bytes": stats["tx"]["bytes"], "tx_packets": stats["tx"]["packets"]}

    def ip_counters(self, h):
        """Counters of the IP stack inside host h's namespace: Udp of /proc/net/snmp
        (InDatagrams: datagrams delivered to a socket there, not those to closed ports:
        NoPorts) and IpExt of /proc/net/netstat (OutMcastPkts, OutBcastPkts)."""
        out = sh("ip", "netns", "exec", self.names[h], "cat", "/proc/net/snmp",
                 "/proc/net/netstat").stdout
        counters = {}
        for group in ("Udp:", "IpExt:"):
            rows = [line.split()[1:] for line in out.splitlines() if line.startswith(group)]
            check(len(rows) == 2, f"no {group} counters in /proc/net of {self.names[h]}")
            counters.update({k: int(v) for k, v in zip(rows[0], rows[1])})
        return counters

    def inode(self, h):
        return os.stat(f"/run/netns/{self.names[h]}").st_ino

    # --- faults on the wire -------------------------------------------------------------------

    def set_loss(self, h, percent, direction="both"):
        """Drops `percent` % of the UDP datagrams through host h's veth, each on its own
        (nftables numgen random): to the host (`in`), from it (`out`) or both. Replaces the
        host's earlier loss rules."""
        check(0 <= percent <= 100 and percent == int(percent), f"loss {percent} %: 0..100")
        check(direction in ("in", "out", "both"), f"loss direction {direction!r}")
        if shutil.which("nft") is None:
            raise Skip("no `nft` binary (nftables) on PATH")
        self.clear_loss(h)
        dev = self.ifaces[h]
        hooks = {"in": ["ingress"], "out": ["egress"], "both": ["ingress", "egress"]}[direction]
        rules = [f"table netdev {NFT_TABLE} {{"]
        for hook in hooks:
            rules += [f"  chain {hook} {{",
                      f'    type filter hook {hook} device "{dev}" priority 0; policy accept;',
                      f"    ip protocol udp numgen random mod 100 < {int(percent)} counter drop",
                      "  }"]
        rules.append("}")
        r = sh("ip", "netns", "exec", self.names[h], "nft", "-f", "-", check_rc=False,
               input_text="\n".join(rules) + "\n")
        if r.returncode != 0:
            raise Failure(f"nft in {self.names[h]}: {r.stderr.strip()}")

    def clear_loss(self, h):
        sh("ip", "netns", "exec", self.names[h], "nft", "delete", "table", "netdev", NFT_TABLE,
           check_rc=False)

    def dropped(self, h):
        """Datagrams dropped so far by host h's loss rules: {"in": n, "out": n}."""
        r = sh("ip", "netns", "exec", self.names[h], "nft", "-j", "list", "table", "netdev",
               NFT_TABLE, check_rc=False)
        counts = {"in": 0, "out": 0}
        if r.returncode != 0:
            return counts
        for item in json.loads(r.stdout)["nftables"]:
            rule = item.get("rule")
            if not rule:
                continue
            for expr in rule["expr"]:
                if "counter" in expr:
                    side = "in" if rule["chain"] == "ingress" else "out"
                    counts[side] += expr["counter"]["packets"]
        return counts

    def link_down(self, h):
        """Partitions host h: its veth goes down (its peer loses carrier)."""
        sh("ip", "-n", self.names[h], "link", "set", self.ifaces[h], "down")

    def link_up(self, h, timeout=5.0):
        """Heals a partition: host h's veth up again (the kernel restores its routes), back
        once it is UP."""
        sh("ip", "-n", self.names[h], "link", "set", self.ifaces[h], "up")
        self.wait_up([h], timeout)

    def destroy(self):
        for h in self.hosts:
            if self.names[h] in self.created:
                sh("ip", "-n", self.names[h], "link", "del", self.ifaces[h],
                   check_rc=False)  # the peer goes with it
        if self.switch in self.created:
            sh("ip", "-n", self.switch, "link", "del", "br0", check_rc=False)
        for name in self.created:
            sh("ip", "netns", "del", name, check_rc=False)
        left = [n for n in self.created if os.path.exists(f"/run/netns/{n}")]
        self.created = []
        check(not left, f"network namespaces left: {left}")

    # --- a participant profile per host --------------------------------------------------------

    def profile(self, h, source_dir, path, made_by):
        """deploy/profiles/udp.xml for host h: its address and the other hosts' filled in."""
        return udp_profile(source_dir, self.addresses[h],
                           [self.addresses[p] for p in self.hosts if p != h], path, made_by)


def udp_profile(source_dir, this, peers, path, made_by):
    """deploy/profiles/udp.xml as the runtime docs say to use it on a host: this host's
    address and the peers' filled in (the PEER_1 locator repeated for each peer); the SHM
    transport removed (hosts share no memory). Written to `path`."""
    with open(os.path.join(source_dir, UDP_PROFILE)) as f:
        text = f.read()
    check("THIS_HOST_ADDRESS" in text and "PEER_1_ADDRESS" in text,
          f"{UDP_PROFILE} no longer has the THIS_HOST_ADDRESS / PEER_1_ADDRESS placeholders")
    _, sep, body = text.partition("-->\n")
    check(sep, f"{UDP_PROFILE}: no leading comment")
    peer_block = re.search(r"[ \t]*<locator>\s*<udpv4>\s*<address>PEER_1_ADDRESS</address>"
                           r"\s*</udpv4>\s*</locator>\n", body)
    check(peer_block is not None, f"{UDP_PROFILE}: no PEER_1_ADDRESS locator")
    body = body.replace(peer_block.group(0), "".join(
        peer_block.group(0).replace("PEER_1_ADDRESS", p) for p in peers))
    text = (f'<?xml version="1.0" encoding="UTF-8"?>\n<!-- Made by {made_by} from '
            f'{UDP_PROFILE} for the host {this} (peers {", ".join(peers)}), without SHM. -->\n' +
            body.replace("THIS_HOST_ADDRESS", this))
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


# --- processes in the hosts ---------------------------------------------------------------------

def child_env():
    env = dict(os.environ)
    for name in ("SEXTANT_DOMAIN", "FASTRTPS_DEFAULT_PROFILES_FILE",
                 "FASTDDS_DEFAULT_PROFILES_FILE", "ROS_DISCOVERY_SERVER"):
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
    """A program started in a namespace (`ip netns exec NS argv...`), output to `log`."""

    def __init__(self, label, netns, argv, log, cwd):
        self.label = label
        self.binary = os.path.realpath(argv[0])
        self.argv = argv
        self.log_path = log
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

    def log_tail(self, chars=2000):
        with open(self.log_path) as f:
            return f.read()[-chars:]


class Run:
    """The processes of one run, started by the caller and stopped by pid."""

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


class Watcher(threading.Thread):
    """Polls a run's processes: their network namespace and the /dev/shm files they map or
    hold open (data-sharing pools are mapped with their descriptors closed)."""

    def __init__(self, processes):
        super().__init__(daemon=True)
        self.processes = processes
        self.shm = {p.pid: set() for p in processes}
        # pid -> True once its maps showed libfastrtps: the watcher read that process's maps
        # while it ran (an empty self.shm[pid] then means "mapped nothing", not "not looked").
        self.saw_fastdds = {p.pid: False for p in processes}
        self.done = threading.Event()

    def add(self, process):
        self.shm.setdefault(process.pid, set())
        self.saw_fastdds.setdefault(process.pid, False)
        self.processes.append(process)

    def poll_once(self):
        for p in list(self.processes):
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
                        if "libfastrtps" in path:
                            self.saw_fastdds[p.pid] = True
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


# --- /dev/shm -----------------------------------------------------------------------------------

POOL = re.compile(r"^fast_datasharing_((?:[0-9a-f]{2}\.){11}[0-9a-f]{2})_[0-9a-f.]+$")


def guid_prefix(name):
    m = POOL.match(name)
    return m.group(1).split(".") if m else None


def prefix_pid_bits(prefix):
    return int(prefix[4], 16) | (int(prefix[5], 16) << 8)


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


def port_of_domain(name, domain):
    m = re.match(r"^(?:sem\.)?fastrtps_port(\d+)", name)
    base = 7400 + 250 * domain
    return bool(m) and base <= int(m.group(1)) < base + 250


class State:
    """What a test made, on disk in its work directory, so that the next run can clean up
    after a run killed hard (SIGKILL, e.g. a ctest timeout): the namespaces, the pids of the
    processes it started, the /dev/shm listing from before the run. `owner` as for Hosts."""

    def __init__(self, path, owner):
        self.path = path
        self.owner = owner
        self.data = {"owner": os.getpid(), "netns": [], "pids": [], "shm_before": []}

    def save(self, **fields):
        self.data.update(fields)
        tmp = self.path + ".tmp"
        with open(tmp, "w") as f:
            json.dump(self.data, f)
        os.replace(tmp, self.path)

    @staticmethod
    def recover(path, owner):
        try:
            with open(path) as f:
                data = json.load(f)
        except (OSError, ValueError):
            return
        pid = data.get("owner", 0)
        check(not runs(pid, owner), f"another {owner} (pid {pid}) uses this work directory")
        inodes = set()
        for name in data.get("netns", []):
            try:
                inodes.add(os.stat(f"/run/netns/{name}").st_ino)
            except OSError:
                pass
        pids = data.get("pids", [])
        for p in pids:  # still alive only if it outlived its parent-death signal
            try:
                if os.stat(f"/proc/{p}/ns/net").st_ino in inodes:
                    os.kill(p, signal.SIGKILL)  # a process of that run, by its pid
            except OSError:
                pass
        deadline = time.time() + 5
        while any(pid_alive(p) for p in pids) and time.time() < deadline:
            time.sleep(0.05)
        removed = shm_leftovers(set(data.get("shm_before", [])), set(), pids)
        remove_shm(removed)
        for name in data.get("netns", []):
            if os.path.exists(f"/run/netns/{name}"):
                sh("ip", "netns", "del", name, check_rc=False)
        print(f"cleaned up after an earlier run (pid {pid}) killed hard: namespaces "
              f"{data.get('netns', [])}, {len(removed)} /dev/shm files")
        os.remove(path)


def cleanup(hosts, run, watcher, shm_before, record):
    """Processes by pid, then their /dev/shm files, then the namespaces; the record is removed
    when nothing is left. Returns the problems (empty: all clean)."""
    problems = []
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
        hosts.destroy()
    except Failure as e:
        problems.append(str(e))
    left = shm_leftovers(shm_before, seen, pids)
    if left:
        problems.append(f"/dev/shm files of the run left: {left}")
    alive = [pid for pid in pids if pid_alive(pid)]
    if alive:
        problems.append(f"processes of the run left: {alive}")
    if not problems and record is not None:
        os.remove(record.path)
    return problems


# --- self-test -----------------------------------------------------------------------------------

_UDP_PROBE = r"""
import socket, sys, threading, time
me, port, count = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
peers = sys.argv[4:]
rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
rx.bind((me, port)); rx.settimeout(0.05)
tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
got, done = {}, threading.Event()
def receive():
    idle = 0
    while idle < 10 or not done.is_set():
        try: data, (src, _) = rx.recvfrom(100); got[src] = got.get(src, 0) + 1; idle = 0
        except socket.timeout: idle += 1
receiver = threading.Thread(target=receive); receiver.start()
print("ready", flush=True); sys.stdin.readline()
errors = 0
for k in range(count):
    for p in peers:
        try: tx.sendto(b"x" * 64, (p, port))
        except OSError: errors += 1
    time.sleep(0.001)
done.set(); receiver.join()
print(" ".join(f"{p}={got.get(p, 0)}" for p in peers), f"errors={errors}", flush=True)
"""


def _exchange(hosts, count=400, port=47999):
    """Every host sends `count` datagrams to every other: {(from, to): received}, send errors."""
    procs = {}
    for h in hosts.hosts:
        peers = [hosts.addresses[p] for p in hosts.hosts if p != h]
        procs[h] = subprocess.Popen(
            ["ip", "netns", "exec", hosts.names[h], sys.executable, "-c", _UDP_PROBE,
             hosts.addresses[h], str(port), str(count), *peers],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    for p in procs.values():
        check(p.stdout.readline().strip() == "ready", "udp probe did not start")
    for p in procs.values():
        p.stdin.write("go\n")
        p.stdin.flush()
    by_address = {a: h for h, a in hosts.addresses.items()}
    received, errors = {}, 0
    for h, p in procs.items():
        out, _ = p.communicate(timeout=30)
        for item in out.split():
            key, value = item.split("=")
            if key == "errors":
                errors += int(value)
            else:
                received[(by_address[key], h)] = int(value)
    return received, errors


def selftest():
    hosts = Hosts(3, tag="nst", owner="hosts.py")
    try:
        hosts.create()
        n = 400
        got, errors = _exchange(hosts, n)
        check(all(v == n for v in got.values()) and errors == 0, f"clean: {got} {errors}")
        print(f"3 hosts on a bridge: every datagram of {n} arrived between every pair")
        hosts.set_loss("b", 30)
        got, errors = _exchange(hosts, n)
        dropped = hosts.dropped("b")
        hosts.clear_loss("b")
        check(errors == 0, f"loss made {errors} send errors")
        for (src, dst), v in got.items():
            if "b" in (src, dst):
                check(0.55 * n < v < 0.85 * n, f"{src}->{dst}: {v} of {n} with 30 % loss")
            else:
                check(v == n, f"{src}->{dst}: {v} of {n} without loss on the way")
        print(f"30 % loss on b: {got}, dropped by nft {dropped}")
        hosts.link_down("b")
        got, _ = _exchange(hosts, 50)
        check(all(v == 0 for (s, d), v in got.items() if "b" in (s, d)) and
              all(v == 50 for (s, d), v in got.items() if "b" not in (s, d)),
              f"partition of b: {got}")
        hosts.link_up("b")
        got, errors = _exchange(hosts, 50)
        check(all(v == 50 for v in got.values()), f"after the heal: {got}")
        print("partition of b: nothing to or from b; healed: all again")
    finally:
        hosts.destroy()
    print("PASS hosts selftest")


if __name__ == "__main__":
    if sys.argv[1:] != ["selftest"]:
        print(__doc__)
        sys.exit(2)
    try:
        selftest()
    except Skip as e:
        print(f"SKIP hosts selftest: {e}")
        sys.exit(77)
    except Failure as e:
        print(f"FAIL hosts selftest: {e}")
        sys.exit(1)
