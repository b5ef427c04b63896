#!/usr/bin/env python3
"""What DDS-Security costs a run, protection kind by protection kind (docs/performance.md,
"Secure cost").

For each agent count N it runs `sextant run` of the benchmark formation (the one of
dds_bench's LockstepStep: random 3-D positions, every agent joined to the three before it)
plain and secure under each governance variant below, in turn, `--repeat` times, and prints
one table: the lockstep step (`step_wall_us`), the start-up until every agent matched
(`startup_s`) in lockstep and in realtime, whether the run used data sharing, and how many
datagrams the kernel dropped at the run's UDP sockets (discovery and metatraffic). The plain
baseline is measured in the same invocation, interleaved with the secure runs.

A variant is a governance (docs/security.md): the script makes one credential set per N with
`sextant security init`, then for each variant rewrites governance.xml and signs it again with
the set's CA (`openssl smime -sign -text`, as a user would by hand), and runs `run --secure
DIR`. Every run holds the machine-wide DDS lock (/tmp/sextant-dds.lock) while it runs.

usage: secure_cost.py --sextant BIN [--agents 8,32,64] [--variants shipped,...]
                      [--steps 1000] [--repeat 1] [--domain 80] [--work DIR] [--modes ...]
                      [--profile-file FILE]
"""
import argparse
import fcntl
import json
import os
import random
import shutil
import statistics
import subprocess
import sys
import time

LOCK = "/tmp/sextant-dds.lock"

# Governance variants: (rtps, discovery, liveliness, metadata, data) protection kinds, the
# per-topic discovery/liveliness protection following discovery/liveliness (NONE: off).
VARIANTS = {
    # What `security init` made before issue 20: every layer protected, RTPS messages signed.
    "all": ("SIGN", "ENCRYPT", "ENCRYPT", "ENCRYPT", "ENCRYPT"),
    "no_rtps": ("NONE", "ENCRYPT", "ENCRYPT", "ENCRYPT", "ENCRYPT"),
    "rtps_sign_payload": ("SIGN", "NONE", "NONE", "NONE", "ENCRYPT"),
    "sign_meta_payload": ("NONE", "SIGN", "SIGN", "SIGN", "ENCRYPT"),
    "payload_only": ("NONE", "NONE", "NONE", "NONE", "ENCRYPT"),
    "rtps_sign_only": ("SIGN", "NONE", "NONE", "NONE", "NONE"),
    # Authentication and access control with no cryptographic transform at all: the floor
    # (data sharing stays on), and what it leaves readable (docs/security.md).
    "access_only": ("NONE", "NONE", "NONE", "NONE", "NONE"),
}


def formation_scenario(n, steps, mode):
    """The benchmark formation of dds_bench (LockstepStep), n agents, `steps` steps."""
    rng = random.Random(1234 + n)
    lines = [f"name: bench-{n}", "formation:", "  dimension: 3", "  positions:"]
    lines += [f"    - [{rng.random()!r}, {rng.random()!r}, {rng.random()!r}]" for _ in range(n)]
    edges = [f"[{j}, {i}]" for i in range(1, n) for j in range(max(0, i - 3), i)]
    lines.append("  edges: [" + ", ".join(edges) + "]")
    lines += ["control: {law: frameless, gain: 1.0}",
              "initial:",
              "  positions: {random: {seed: 7, spread: 2.0}}",
              "  orientations: {random: {seed: 8, max_angle_deg: 60}}",
              f"integration: {{dt: 0.01, duration: {steps * 0.01!r}}}",
              f"runtime: {{mode: {mode}}}"]
    return "\n".join(lines) + "\n"


def governance_xml(rtps, discovery, liveliness, metadata, data):
    on = lambda kind: "false" if kind == "NONE" else "true"  # noqa: E731
    return f"""<?xml version="1.0" encoding="utf-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="omg_shared_ca_domain_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>232</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>{discovery}</discovery_protection_kind>
      <liveliness_protection_kind>{liveliness}</liveliness_protection_kind>
      <rtps_protection_kind>{rtps}</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>{on(discovery)}</enable_discovery_protection>
          <enable_liveliness_protection>{on(liveliness)}</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>{metadata}</metadata_protection_kind>
          <data_protection_kind>{data}</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
"""


def sh(argv, **kw):
    r = subprocess.run(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **kw)
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(argv)} exited {r.returncode}:\n{r.stdout[-3000:]}")
    return r.stdout


def set_governance(directory, variant):
    """Rewrites the set's governance (variant None: the one `security init` ships) and signs it
    with the set's CA."""
    if variant != "shipped":
        with open(os.path.join(directory, "governance.xml"), "w") as f:
            f.write(governance_xml(*VARIANTS[variant]))
    sh(["openssl", "smime", "-sign", "-in", os.path.join(directory, "governance.xml"), "-text",
        "-out", os.path.join(directory, "governance.p7s"), "-signer",
        os.path.join(directory, "ca.pem"), "-inkey", os.path.join(directory, "ca.key")])


def shm_pools():
    return {n for n in os.listdir("/dev/shm") if n.startswith("fast_datasharing_")}


def udp_drops(domain):
    """Datagrams the kernel dropped at each UDP socket bound to one of the domain's ports
    (7400 + 250 * domain and the 249 after it: every participant's discovery and metatraffic
    ports), from /proc/net/udp: {socket inode: drops}. Sockets of a run are new, so their count
    is the run's (docs/security.md, "Start-up of a secure run")."""
    first = 7400 + 250 * domain
    drops = {}
    try:
        with open("/proc/net/udp") as f:
            next(f)
            for line in f:
                fields = line.split()
                port = int(fields[1].split(":")[1], 16)
                if first <= port < first + 250:
                    drops[fields[9]] = int(fields[12])
    except OSError:
        pass
    return drops


def one_run(args, scenario, out, extra):
    """One `sextant run` under the DDS lock; its summary and whether it mapped a data-sharing
    pool (seen by polling /dev/shm while it runs)."""
    shutil.rmtree(out, ignore_errors=True)
    argv = [args.sextant, "run", scenario, "--out", out, "--quiet", "--no-plot", "--domain",
            str(args.domain), *extra]
    if args.profile_file:
        argv += ["--profile-file", args.profile_file]
    with open(LOCK, "a") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        before = shm_pools()
        started = time.time()
        p = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        sharing = False
        drops = {}
        while p.poll() is None:
            sharing = sharing or bool(shm_pools() - before)
            drops.update(udp_drops(args.domain))
            time.sleep(0.05)
        output = p.stdout.read()
        wall = time.time() - started
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(argv)} exited {p.returncode}:\n{output[-3000:]}")
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f)
    s["wall_s"] = wall
    s["data_sharing"] = sharing
    s["udp_drops"] = sum(drops.values())
    return s


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--sextant", required=True)
    parser.add_argument("--agents", default="8,32,64")
    parser.add_argument("--variants", default="shipped," + ",".join(VARIANTS))
    parser.add_argument("--modes", default="lockstep,realtime")
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--realtime-steps", type=int, default=100)
    parser.add_argument("--repeat", type=int, default=1)
    parser.add_argument("--domain", type=int, default=80)
    parser.add_argument("--work", default="/tmp/sextant-secure-cost")
    parser.add_argument("--json", help="write every run's numbers here")
    parser.add_argument("--profile-file", help="the Fast DDS profile of every run (sextant run "
                        "--profile-file; default: the run's own, profiles/loopback.xml)")
    args = parser.parse_args()
    args.sextant = os.path.abspath(args.sextant)
    counts = [int(n) for n in args.agents.split(",")]
    variants = ["plain"] + [v for v in args.variants.split(",") if v]
    modes = args.modes.split(",")
    os.makedirs(args.work, exist_ok=True)
    load = os.getloadavg()
    print(f"secure_cost.py: load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} at the start",
          flush=True)
    results = {}  # (n, variant, mode) -> [summary]
    for n in counts:
        creds = os.path.join(args.work, f"creds-{n}")
        shutil.rmtree(creds, ignore_errors=True)
        sh([args.sextant, "security", "init", creds, "--agents", str(n)])
        scenarios = {}
        for mode in modes:
            steps = args.steps if mode == "lockstep" else args.realtime_steps
            scenarios[mode] = os.path.join(args.work, f"bench-{n}-{mode}.yaml")
            with open(scenarios[mode], "w") as f:
                f.write(formation_scenario(n, steps, mode))
        for rep in range(args.repeat):
            for variant in variants:
                extra = []
                if variant != "plain":
                    set_governance(creds, variant)
                    extra = ["--secure", creds]
                for mode in modes:
                    out = os.path.join(args.work, f"run-{n}-{variant}-{mode}")
                    extra_mode = ["--scheduling", "batch"] if mode == "lockstep" else []
                    try:
                        s = one_run(args, scenarios[mode], out, extra + extra_mode)
                    except RuntimeError as e:
                        print(f"N={n} {variant} {mode}: FAILED {e}", flush=True)
                        s = None
                    results.setdefault((n, variant, mode), []).append(s)
                    if s:
                        print(f"N={n} {variant:18s} {mode:8s} step {s['step_wall_us']:9.1f} us  "
                              f"start-up {s['startup_s']:6.2f} s  data sharing "
                              f"{'yes' if s['data_sharing'] else 'no'}  udp drops "
                              f"{s['udp_drops']:4d}  wall {s['wall_s']:.1f} s",
                              flush=True)
        set_governance(creds, "shipped")
    load = os.getloadavg()
    print(f"\nload average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} at the end; medians of "
          f"{args.repeat} run(s)\n")
    header = ["N", "governance", "rtps / discovery / liveliness / metadata / data",
              "lockstep step", "x plain", "start-up lockstep", "start-up realtime",
              "data sharing", "udp drops per run"]
    print("| " + " | ".join(header) + " |")
    print("|" + "|".join("---" for _ in header) + "|")

    def median(n, variant, mode, key):
        vals = [s[key] for s in results.get((n, variant, mode), []) if s]
        return statistics.median(vals) if vals else None

    for n in counts:
        base = median(n, "plain", "lockstep", "step_wall_us")
        for variant in variants:
            kinds = ("-" if variant == "plain" else
                     "shipped" if variant == "shipped" else " / ".join(VARIANTS[variant]))
            step = median(n, variant, "lockstep", "step_wall_us")
            up_l = median(n, variant, "lockstep", "startup_s")
            up_r = median(n, variant, "realtime", "startup_s")
            runs = [s for m in modes for s in results.get((n, variant, m), []) if s]
            sharing = ("yes" if all(s["data_sharing"] for s in runs) else
                       "no" if not any(s["data_sharing"] for s in runs) else "some") if runs else "-"
            cell = lambda v, fmt: "failed" if v is None else fmt.format(v)  # noqa: E731
            ratio = "-" if step is None or not base else f"{step / base:.2f}x"
            drops = (f"{statistics.median(s['udp_drops'] for s in runs):.0f} "
                     f"(max {max(s['udp_drops'] for s in runs)})") if runs else "-"
            print(f"| {n} | {variant} | {kinds} | {cell(step, '{:.0f} us')} | {ratio} | "
                  f"{cell(up_l, '{:.2f} s')} | {cell(up_r, '{:.2f} s')} | {sharing} | {drops} |")
    if args.json:
        with open(args.json, "w") as f:
            json.dump([{"agents": n, "variant": v, "mode": m, "runs": r}
                       for (n, v, m), r in results.items()], f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
