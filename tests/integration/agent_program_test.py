#!/usr/bin/env python3
"""`sextant run --agent-program PATH` with programs that cannot serve (docs/extending.md):

- a PATH that is not an executable file: exit 2 naming it, before anything starts;
- a program that exits at once (/bin/true): exit 1 soon after, long before --start-timeout,
  the launcher naming the program, the agents and their exit codes and the log directory;
- a program that runs but never becomes ready: exit 1 at --start-timeout, the world naming
  the agents not ready; its processes ended by the launcher.
After each run nothing of it is left: no process, no SHM port file of its domain.

usage: agent_program_test.py --sextant BIN --source-dir DIR --domain D --work DIR
"""
import argparse
import os
import shutil
import stat
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from shm_files import port_of_domain, remove_stale_ports  # noqa: E402

FIG11 = "deploy/scenarios/fig11_frameless_2d.yaml"


class Failure(Exception):
    pass


def check(condition, message):
    if not condition:
        raise Failure(message)


def sextant_run(args, program, *extra, timeout=90):
    out = os.path.join(args.work, "run")
    command = [args.sextant, "run", os.path.join(args.source_dir, FIG11), "--out", out,
               "--domain", str(args.domain), "--no-plot", "--agent-program", program, *extra]
    print("+", " ".join(command), flush=True)
    started = time.monotonic()
    result = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            timeout=timeout)
    elapsed = time.monotonic() - started
    print(result.stdout)
    print(f"exit {result.returncode} after {elapsed:.1f} s", flush=True)
    return result.returncode, result.stdout, elapsed


def processes_with_argv(argv):
    found = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/cmdline", "rb") as f:
                if [a.decode(errors="replace") for a in f.read().split(b"\0") if a] == argv:
                    found.append(int(entry))
        except OSError:
            pass
    return found


def shm_port_files(domain):
    return [name for name in os.listdir("/dev/shm") if port_of_domain(name, domain)]


def case_bad_paths(args):
    for program, why in ((os.path.join(args.work, "no-such-agent"), "missing"),
                         (os.path.join(args.source_dir, FIG11), "not executable"),
                         (args.work, "a directory")):
        code, output, _ = sextant_run(args, program)
        check(code == 2, f"--agent-program {program} ({why}) exited {code}, expected 2")
        check(f"--agent-program {program}: not an executable file" in output,
              f"the message should name {program}:\n{output}")


def case_exits_at_once(args):
    timeout = 30
    code, output, elapsed = sextant_run(args, "/bin/true", "--start-timeout", str(timeout))
    check(code == 1, f"agents that exit at once: run exited {code}, expected 1")
    check(elapsed < timeout / 2, f"the run waited {elapsed:.1f} s for agents long gone")
    expected = ("every agent process exited by itself", "agent program /bin/true",
                "code 0: agents 0, 1, 2, 3", os.path.join(args.work, "run", "logs"))
    for text in expected:
        check(text in output, f"the message should say {text!r}:\n{output}")


def case_never_ready(args):
    program = os.path.join(args.work, "silent-agent")
    marker = ["sleep", f"600.{args.domain}"]  # this test's processes, told apart by argv
    with open(program, "w") as f:
        f.write("#!/bin/sh\n# An agent program that never joins: it ignores its options.\n"
                f"exec {' '.join(marker)}\n")
    os.chmod(program, os.stat(program).st_mode | stat.S_IXUSR)
    code, output, elapsed = sextant_run(args, program, "--start-timeout", "3")
    check(code == 1, f"agents that never become ready: run exited {code}, expected 1")
    check("agents not ready after 3" in output and "0, 1, 2, 3" in output,
          f"the world should name the agents not ready:\n{output}")
    check(elapsed < 30, f"the run took {elapsed:.1f} s")
    deadline = time.time() + 5
    while processes_with_argv(marker) and time.time() < deadline:
        time.sleep(0.1)
    check(not processes_with_argv(marker), "the silent agents' processes were left running")


CASES = [case_bad_paths, case_exits_at_once, case_never_ready]


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--sextant", required=True)
    parser.add_argument("--source-dir", required=True)
    parser.add_argument("--domain", type=int, required=True)
    parser.add_argument("--work", required=True)
    args = parser.parse_args()
    shutil.rmtree(args.work, ignore_errors=True)
    os.makedirs(args.work)
    stale = remove_stale_ports(args.domain)
    if stale:
        print(f"removed port files of domain {args.domain} left by a killed earlier run: {stale}")
    try:
        for case in CASES:
            print(f"--- {case.__name__}", flush=True)
            case(args)
            deadline = time.time() + 5  # the case's processes may still be leaving
            while shm_port_files(args.domain) and time.time() < deadline:
                time.sleep(0.05)
            left = shm_port_files(args.domain)
            check(not left, f"{case.__name__}: SHM files of domain {args.domain} left: {left}")
    except (Failure, subprocess.TimeoutExpired) as e:
        print(f"FAIL: {e}", flush=True)
        return 1
    print("PASS", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
