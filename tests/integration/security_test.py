#!/usr/bin/env python3
"""DDS-Security runs (`sextant run --secure`, docs/security.md), each case on its own domain.

Reuses the helpers of dds_runtime_test.py (runs, the watcher of a run's processes and shared
memory, sim, summaries). Exit 77 (skipped) where the Fast DDS library has no security plugins
or openssl is missing.

usage: security_test.py CASE --sextant BIN --intruder BIN --source-dir DIR --domain D --work DIR
"""
import argparse
import glob
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from dds_runtime_test import (Failure, RunWatcher, assert_nothing_left, check, events,  # noqa
                              finish_run, sim, start_run, summary, watched_run)

FIG11 = "deploy/scenarios/fig11_frameless_2d.yaml"
SKIP = 77


def same_bytes(a, b):
    with open(a, "rb") as x, open(b, "rb") as y:
        return x.read() == y.read()


def security_init(args, name, agents):
    directory = os.path.join(args.work, name)
    result = subprocess.run([args.sextant, "security", "init", directory, "--agents", str(agents)],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    check(result.returncode == 0, "security init failed:\n" + result.stdout)
    return directory


def fig11_agents(args):
    return 4


def realtime_fig11(args):
    with open(os.path.join(args.source_dir, FIG11)) as f:
        text = f.read()
    path = os.path.join(args.work, "fig11_realtime.yaml")
    with open(path, "w") as f:
        f.write(text + "\nruntime: {mode: realtime, rate_hz: 500, max_command_age_s: 0.05}\n")
    return path


def run_beside(args, scenario, out, intruders, *extra):
    """A watched secure run with `intruders` on its domain: the intruders (which never learn
    that the run ended: they receive nothing) are stopped before the check that nothing of the
    domain is left. Returns each intruder's exit code, report and output, and the run's output
    (the world's log)."""
    watcher = RunWatcher(args.domain)
    watcher.start()
    try:
        code, output = finish_run(start_run(args, scenario, out, *extra))
    finally:
        watcher.stop()
        results = [stop_intruder(intruder) for intruder in intruders]
    check(code == 0, f"sextant run exited {code}:\n{output}")
    assert_nothing_left(watcher, args.domain)
    return results, output


def start_intruder(args, *extra):
    return subprocess.Popen([args.intruder, "--domain", str(args.domain), "--timeout", "120",
                             *extra], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def stop_intruder(intruder):
    """SIGTERM our own child; its last JSON line is its report (a secure participant logs its
    counts of refused participants after it, when it goes)."""
    if intruder.poll() is None:
        intruder.send_signal(signal.SIGTERM)
    try:
        output, _ = intruder.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        intruder.kill()
        output, _ = intruder.communicate()
    for line in reversed(output.strip().splitlines()):
        if line.startswith("{"):
            try:
                return intruder.returncode, json.loads(line), output
            except ValueError:
                break
    raise Failure("the intruder printed no report:\n" + output)


# --- cases --------------------------------------------------------------------------------

def case_lockstep_equals_sim(args):
    """Fig. 11 secure in lockstep with the run's own credentials: converges, trajectory.csv
    equals `sim`'s byte for byte, no data sharing, and the run's credentials are gone
    afterwards."""
    scenario = os.path.join(args.source_dir, FIG11)
    run_out, sim_out = os.path.join(args.work, "run"), os.path.join(args.work, "sim")
    watcher, _ = watched_run(args, scenario, run_out, "--secure")
    # Fast DDS does not data-share protected topics: no process of the run maps a pool.
    pools = [n for n in watcher.shm if n.startswith("fast_datasharing_")]
    check(not pools, f"a secure run used data sharing: {pools}")
    sim(args, scenario, sim_out)
    s = summary(run_out)
    check(s["converged"], f"secure lockstep run did not converge: {s}")
    check(s["mode"] == "lockstep" and s["agents_lost"] == [], str(s))
    check(same_bytes(os.path.join(run_out, "trajectory.csv"),
                     os.path.join(sim_out, "trajectory.csv")),
          "trajectory.csv of the secure run differs from `sim`'s")
    check(s.get("rejected_samples", 0) == 0, str(s.get("rejections")))
    left = glob.glob(os.path.join(run_out, "credentials.*"))
    check(not left, f"the run's credentials were left: {left}")


def case_keep_credentials(args):
    """--keep-credentials keeps the set the run made (mode 0700, keys 0600)."""
    scenario = os.path.join(args.source_dir, FIG11)
    out = os.path.join(args.work, "run")
    watched_run(args, scenario, out, "--secure", "--keep-credentials", "--quiet")
    kept = glob.glob(os.path.join(out, "credentials.*"))
    check(len(kept) == 1, f"kept credentials: {kept}")
    check(os.stat(kept[0]).st_mode & 0o777 == 0o700, "credentials dir not 0700")
    keys = glob.glob(os.path.join(kept[0], "identities", "*.key"))
    check(len(keys) == fig11_agents(args) + 2, f"keys kept: {keys}")
    check(all(os.stat(k).st_mode & 0o077 == 0 for k in keys), "a key is readable by others")


def case_realtime_converges(args):
    """Fig. 11 secure in realtime with a set of `security init`, watched by a secure monitor
    (telemetry only): converges within tolerance."""
    directory = security_init(args, "creds", fig11_agents(args))
    scenario = realtime_fig11(args)
    out = os.path.join(args.work, "run")
    monitor = subprocess.Popen([args.sextant, "monitor", "--domain", str(args.domain),
                                "--secure", directory, "--period", "0.5", "--timeout", "60"],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        watcher = RunWatcher(args.domain)
        watcher.start()
        code, output = finish_run(start_run(args, scenario, out, "--secure", directory))
        watcher.stop()
        monitor_code, monitor_output = finish_run(monitor, timeout=60)
    finally:
        if monitor.poll() is None:
            monitor.kill()  # our own child, by its pid
            monitor.wait()
    check(code == 0, f"sextant run exited {code}:\n{output}")
    assert_nothing_left(watcher, args.domain)
    check(monitor_code == 0 and "the run finished" in monitor_output,
          "secure monitor output:\n" + monitor_output)
    s = summary(out)
    check(s["mode"] == "realtime", str(s))
    check(s["final_bearing_error"] < 5e-3 and s["final_sync_error"] < 1e-3,
          f"secure realtime run did not converge within tolerance: {s}")
    check(os.path.exists(os.path.join(directory, "ca.key")), "a given set is left as it was")


JOIN_LINE = re.compile(r"security: (sextant-[a-z0-9-]+) refused (\d+) participants "
                       r"without credentials and (\d+) whose authentication failed; (\d+) "
                       r"authenticated")


def join_counts(text):
    """{participant name: (refused without credentials, failed authentication, authenticated)}
    from the lines every secure participant logs when it leaves (common/dds join_watch.cpp)."""
    return {m.group(1): tuple(int(m.group(k)) for k in (2, 3, 4))
            for m in JOIN_LINE.finditer(text)}


def run_join_counts(run_out, run_output, agents):
    """The world's counts (its lines are in `sextant run`'s output) and every agent's (its
    log); a Failure naming the participant whose line is missing."""
    counts = join_counts(run_output)
    for i in range(agents):
        with open(os.path.join(run_out, "logs", f"agent-{i}.log")) as f:
            counts.update(join_counts(f.read()))
    for name in ["sextant-world"] + [f"sextant-agent-{i}" for i in range(agents)]:
        check(name in counts, f"{name} logged no count of the participants it refused "
                              f"(not a secure participant?)")
    return counts


def case_unauthenticated_intruder(args):
    """A participant without credentials on the run's domain, on the secure run's topic names,
    tries everything from its start, before and without learning the run's nonce: it writes
    forged commands, sensing, a spec (as a world) and a READY status (as agent 0), and reads
    the spec, sensing, commands and status of agent 0 and the telemetry. The world and every
    agent refuse its participant at the door (each logs exactly one participant refused for
    coming without credentials, and every agent authenticated), none of its writers or readers
    is ever matched, nothing it wrote reaches the world's checks (no rejected sample: the
    forged samples never arrive, so are not even rejected), it receives nothing, commands.csv
    holds exactly the agents' own commands, and the run equals `sim` byte for byte."""
    scenario = os.path.join(args.source_dir, FIG11)
    agents = fig11_agents(args)
    run_out, sim_out = os.path.join(args.work, "run"), os.path.join(args.work, "sim")
    intruder = start_intruder(args, "--blind", "--topics", "per-agent", "--expect-nothing")
    [(code, report, output)], run_output = run_beside(args, scenario, run_out, [intruder],
                                                      "--secure", "--record-commands")
    print(f"unauthenticated intruder: {report}")
    check(code == 0, f"the intruder received samples of the secure run:\n{output}")
    check(report["received"] == {"spec": 0, "telemetry": 0, "sensing": 0, "command": 0,
                                 "status": 0}, str(report))
    # It really tried: every kind written, many times, over the whole run.
    check(all(report[k] > 10 for k in ("commands", "sensing", "specs", "status")),
          f"the intruder did not write every kind: {report}")
    check(report["matched"] == {"readers": 0, "writers": 0},
          f"an endpoint of the intruder was matched: {report['matched']}")
    counts = run_join_counts(run_out, run_output, agents)
    print(f"refused / failed authentication / authenticated: {counts}")
    check(counts["sextant-world"] == (1, 0, agents),
          f"the world refused {counts['sextant-world']} (without credentials, failed, "
          f"authenticated): expected the intruder alone and the {agents} agents")
    for i in range(agents):
        check(counts[f"sextant-agent-{i}"] == (1, 0, 1),
              f"agent {i} refused {counts[f'sextant-agent-{i}']}: expected the intruder alone "
              f"and the world authenticated")
    s = summary(run_out)
    check(s.get("rejected_samples", 0) == 0, f"rejections: {s.get('rejections')}")
    totals = events(run_out)[-1]
    check(all(a.get("rejected_by_agent", 0) == 0 for a in totals["agents"]),
          f"an agent rejected samples: {totals['agents']}")
    with open(os.path.join(run_out, "commands.csv")) as f:
        rows = f.read().splitlines()
    check(len(rows) > 1, "commands.csv is empty")
    header = rows[0].split(",")
    v_B = header.index("v_B")
    check(not any(float(r.split(",")[v_B].split()[0]) == 5.0 for r in rows[1:]),
          "an injected command (v = 5) was applied")
    check(len(rows) - 1 == agents * s["steps"], f"{len(rows) - 1} applied commands for "
          f"{s['steps']} steps of {agents} agents: one per agent and step, nothing else")
    sim(args, scenario, sim_out)
    check(same_bytes(os.path.join(run_out, "trajectory.csv"),
                     os.path.join(sim_out, "trajectory.csv")),
          "trajectory.csv of the secure run differs from `sim`'s")


def case_permissions(args):
    """An identity of the run's CA holding permissions that do not name it is refused before
    its participant is made (exit 2). During a secure run that still equals `sim`: agent 1's
    identity posing as agent 0 has every endpoint on agent 0's topics and the telemetry
    refused and receives nothing; a participant with a whole credential set of another CA
    posing as the world fails authentication with the world and with every agent (each counts
    it once), is matched nothing and receives nothing."""
    agents = fig11_agents(args)
    directory = security_init(args, "creds", agents)
    other = security_init(args, "other", agents)
    result = subprocess.run([args.sextant, "security", "add-identity", directory, "stranger"],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    check(result.returncode == 0, result.stdout)
    shutil.copy(os.path.join(directory, "identities", "agent-0.permissions.p7s"),
                os.path.join(directory, "identities", "stranger.permissions.p7s"))
    stranger = subprocess.run([args.intruder, "--domain", str(args.domain), "--secure", directory,
                               "--identity", "stranger", "--timeout", "5"],
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    check(stranger.returncode == 2 and "grants nothing to the identity stranger" in stranger.stdout,
          f"an identity not in its permissions was not refused ({stranger.returncode}):\n"
          + stranger.stdout)
    scenario = os.path.join(args.source_dir, FIG11)
    run_out, sim_out = os.path.join(args.work, "run"), os.path.join(args.work, "sim")
    foreign = start_intruder(args, "--secure", other, "--identity", "world", "--blind",
                             "--expect-nothing")
    intruder = start_intruder(args, "--secure", directory, "--identity", "agent-1",
                              "--target", "0", "--blind", "--expect-nothing")
    [(code, report, output), (foreign_code, foreign_report, foreign_output)], run_output = \
        run_beside(args, scenario, run_out, [intruder, foreign], "--secure", directory)
    check(code == 0, f"agent 1's identity received agent 0's samples:\n{output}")
    expected = {f"{way} sextant/{topic}/0" for way in ("read", "write")
                for topic in ("formation_spec", "sensing", "command", "agent_status")}
    expected.add("read sextant/telemetry")
    check(set(report["refused"]) == expected, f"refused: {sorted(report['refused'])}")
    check(foreign_code == 0 and foreign_report["matched"] == {"readers": 0, "writers": 0},
          f"the participant of another CA received or matched something:\n{foreign_output}")
    # Posing as the world, it writes what a world writes (its own set grants that).
    check(foreign_report["specs"] > 10 and foreign_report["sensing"] > 10,
          f"the participant of another CA wrote no specs or sensing: {foreign_report}")
    # Agent 1's identity is valid: the world and every agent authenticated it (and matched
    # nothing of it: every endpoint it asked for was refused). The other CA's failed with all:
    # of each pair, the side that answers the handshake request (the larger participant key,
    # PKIDH.cpp validate_remote_identity; security.h handshake_prefix) finds the other's
    # certificate invalid and counts it; the other waits for an answer that never comes.
    # The other CA's participant fails with agent 1's identity (the other intruder) as well:
    # N + 2 pairs, each counted once, by the side that answers.
    counts = run_join_counts(run_out, run_output, agents)
    theirs = join_counts(foreign_output).get("sextant-test-intruder")
    posing = join_counts(output).get("sextant-test-intruder")
    print(f"refused / failed authentication / authenticated: {counts}; another CA's: {theirs}; "
          f"agent 1's identity: {posing}")
    check(theirs is not None and theirs[0] == 0 and theirs[2] == 0,
          f"the participant of another CA authenticated someone: {theirs}")
    check(posing is not None, f"agent 1's identity logged no count:\n{output}")
    failed = theirs[1] + posing[1] + sum(c[1] for c in counts.values())
    check(failed == agents + 2, f"failed authentications between the other CA's participant and "
                                f"the run's {agents + 1} and agent 1's identity: {failed} "
                                f"({counts}, theirs {theirs}, agent 1's identity {posing})")
    check(all(c[0] == 0 for c in counts.values()), f"refused without credentials: {counts}")
    check(counts["sextant-world"][2] == agents + 1, f"world: {counts['sextant-world']}")
    for i in range(agents):
        check(counts[f"sextant-agent-{i}"][2] == 2, f"agent {i}: {counts[f'sextant-agent-{i}']}")
    check(summary(run_out).get("rejected_samples", 0) == 0, "a sample was rejected")
    sim(args, scenario, sim_out)
    check(same_bytes(os.path.join(run_out, "trajectory.csv"),
                     os.path.join(sim_out, "trajectory.csv")), "the run differs from `sim`")
    print(f"stranger: exit 2; agent-1 posing as agent 0: {report}; another CA's world: "
          f"{foreign_report}")


def expect_bad(args, command, path, reason):
    result = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            timeout=60)
    check(result.returncode == 2, f"exit {result.returncode}, expected 2:\n{result.stdout}")
    check(path in result.stdout and reason in result.stdout,
          f"the message does not name {path} ({reason}):\n{result.stdout}")


def case_bad_credentials(args):
    """A certificate of another CA, an expired one, a missing key, permissions not signed by
    the run's CA, permissions of another identity: `run --secure DIR` exits 2 naming the file
    before any process starts, and so does a process (sextant-agent) given such a set
    directly."""
    agents = fig11_agents(args)
    scenario = os.path.join(args.source_dir, FIG11)
    other = security_init(args, "other", agents)
    agent = os.path.join(os.path.dirname(args.sextant), "..", "agent", "sextant-agent")
    agent = next((p for p in [agent, os.path.join(os.path.dirname(args.sextant), "sextant-agent")]
                  if os.path.exists(p)), None)
    check(agent is not None, "no sextant-agent beside sextant")

    def fresh(name):
        return security_init(args, name, agents)

    def run(directory):
        return [args.sextant, "run", scenario, "--out", os.path.join(args.work, "out"),
                "--domain", str(args.domain), "--no-plot", "--quiet", "--secure", directory]

    d = fresh("another_ca")
    for ext in ("pem", "key"):
        shutil.copy(os.path.join(other, "identities", f"agent-1.{ext}"),
                    os.path.join(d, "identities", f"agent-1.{ext}"))
    cert = os.path.join(d, "identities", "agent-1.pem")
    expect_bad(args, run(d), cert, "unable to get local issuer certificate")
    expect_bad(args, [agent, "--agent", "1", "--domain", str(args.domain), "--secure", d],
               cert, "unable to get local issuer certificate")

    d = fresh("expired")
    result = subprocess.run([args.sextant, "security", "add-identity", d, "agent-2", "--days",
                             "0"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    check(result.returncode == 0, result.stdout)
    time.sleep(1.1)
    expect_bad(args, run(d), os.path.join(d, "identities", "agent-2.pem"),
               "certificate has expired")

    d = fresh("missing")
    os.remove(os.path.join(d, "identities", "agent-3.key"))
    expect_bad(args, run(d), os.path.join(d, "identities", "agent-3.key"), "does not exist")

    d = fresh("foreign_permissions")
    for name in ("world", "agent-0"):
        shutil.copy(os.path.join(other, "identities", f"{name}.permissions.p7s"),
                    os.path.join(d, "identities", f"{name}.permissions.p7s"))
    expect_bad(args, run(d), os.path.join(d, "identities", "world.permissions.p7s"),
               "not signed by the CA")
    expect_bad(args, [agent, "--agent", "0", "--domain", str(args.domain), "--secure", d],
               os.path.join(d, "identities", "agent-0.permissions.p7s"), "not signed by the CA")

    d = fresh("permissions_of_another")  # agent 1 holding agent 2's permissions (same CA)
    shutil.copy(os.path.join(d, "identities", "agent-2.permissions.p7s"),
                os.path.join(d, "identities", "agent-1.permissions.p7s"))
    expect_bad(args, run(d), os.path.join(d, "identities", "agent-1.permissions.p7s"),
               "grants nothing to the identity agent-1")
    check(not os.path.exists(os.path.join(args.work, "out", "summary.json")),
          "a run with bad credentials wrote a summary")


CASES = {
    "lockstep_equals_sim": case_lockstep_equals_sim,
    "keep_credentials": case_keep_credentials,
    "realtime_converges": case_realtime_converges,
    "unauthenticated_intruder": case_unauthenticated_intruder,
    "permissions": case_permissions,
    "bad_credentials": case_bad_credentials,
}


def plugins_missing():
    """Why DDS-Security cannot run here, or None."""
    if shutil.which("openssl") is None and not os.path.exists("/usr/bin/openssl"):
        return "openssl is not installed"
    libraries = glob.glob("/usr/lib/*/libfastrtps.so*") + glob.glob("/usr/lib/libfastrtps.so*")
    for library in libraries:
        with open(library, "rb") as f:
            if b"builtin.PKI-DH" in f.read():
                return None
    return "the Fast DDS library has no DDS-Security plugins (builtin.PKI-DH)"


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("case", choices=sorted(CASES))
    parser.add_argument("--sextant", required=True)
    parser.add_argument("--intruder", required=True)
    parser.add_argument("--source-dir", required=True)
    parser.add_argument("--domain", type=int, required=True)
    parser.add_argument("--work", required=True)
    args = parser.parse_args()
    missing = plugins_missing()
    if missing:
        print(f"SKIP {args.case}: {missing}")
        return SKIP
    args.work = os.path.join(args.work, args.case)
    shutil.rmtree(args.work, ignore_errors=True)
    os.makedirs(args.work)
    os.environ.pop("SEXTANT_DOMAIN", None)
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
