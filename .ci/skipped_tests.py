#!/usr/bin/env python3
"""After a ctest run: every skipped test, counted and explained, and a failure when one was
skipped that this machine can run (CI runs as root on Debian with ip, nft and openssl).

ctest's own output (its "***Skipped" lines and "The following tests did not run" list) says
which tests skipped; a test says why (GoogleTest's GTEST_SKIP message, a script's "SKIP name:
reason" line before its exit 77) in its output, which ctest keeps in
Testing/Temporary/LastTest.log (where a skipped test reads "Test Passed.").
Each reason is matched to what it says is missing, and that is probed here, independently of
the test's own probe (a broken probe must not excuse itself): a skip whose reason is unknown,
or whose missing thing this machine has, fails. The security, multi-host and wire-fault
families are counted by name, skipped or not.

usage: skipped_tests.py BUILD_DIR CTEST_OUTPUT [--sanitized]
"""
import glob
import os
import re
import shutil
import subprocess
import sys

# (what a skip reason says, the capability it names as missing)
REASONS = [
    (r"matplotlib not available", "matplotlib"),
    (r"under AddressSanitizer", "unsanitized build"),
    (r"SEXTANT_BUILD_BENCHMARKS=OFF", "benchmarks built"),
    (r"built without the DDS runtime", "DDS built"),
    (r"openssl is not installed|no DDS-Security plugins", "DDS-Security"),
    (r"ip netns add is not permitted|no `ip` binary|no CAP_NET_ADMIN", "network namespaces"),
    (r"no `nft` binary", "nftables"),
    (r"cannot hide the trees", "mount namespaces"),
]
FAMILIES = [("security", r"^security\."), ("multi-host", r"^dds_runtime\.multihost"),
            ("wire faults", r"^wire_faults\."), ("network hosts", r"^netns\."),
            ("installed tree", r"^install\.")]


def succeeds(command):
    try:
        return subprocess.run(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                              timeout=30).returncode == 0
    except (OSError, subprocess.TimeoutExpired):
        return False


def cache_value(build, name):
    try:
        with open(os.path.join(build, "CMakeCache.txt")) as f:
            for line in f:
                if line.startswith(name + ":"):
                    return line.split("=", 1)[1].strip()
    except OSError:
        pass
    return ""


def capabilities(build, sanitized):
    """What this machine and build have, each probed on its own."""
    root = os.geteuid() == 0
    security = False
    if shutil.which("openssl") or os.path.exists("/usr/bin/openssl"):
        for library in glob.glob("/usr/lib/*/libfastrtps.so*"):
            with open(library, "rb") as f:
                security = security or b"builtin.PKI-DH" in f.read()
    probe = f"sextant-ci-probe-{os.getpid()}"
    netns = root and shutil.which("ip") is not None and succeeds(["ip", "netns", "add", probe])
    if netns:
        subprocess.run(["ip", "netns", "delete", probe])
    return {
        "matplotlib": succeeds(["/usr/bin/python3", "-c", "import matplotlib"]),
        "unsanitized build": not sanitized,
        "benchmarks built": cache_value(build, "SEXTANT_BUILD_BENCHMARKS") == "ON",
        "DDS built": cache_value(build, "SEXTANT_BUILD_DDS") == "ON",
        "DDS-Security": security,
        "network namespaces": netns,
        "nftables": shutil.which("nft") is not None,
        "mount namespaces": root and succeeds(["unshare", "--mount", "true"]),
    }


def test_outputs(log):
    """name -> output of every test in ctest's LastTest.log."""
    tests = {}
    for block in re.split(r"^(?=\d+/\d+ Testing: )", log, flags=re.M):
        name = re.match(r"\d+/\d+ Testing: (\S+)", block)
        if name:
            output = re.search(r"^Output:\n-{58}\n(.*?)^<end of output>", block,
                               flags=re.M | re.S)
            tests[name.group(1)] = output.group(1) if output else ""
    return tests


def skipped_in(console):
    """The tests ctest's console output reports skipped, and how many tests it ran."""
    skipped = set(re.findall(r"^\s*\d+/\d+ Test\s+#\d+: (\S+) \.*\s*\*\*\*Skipped", console,
                             flags=re.M))
    skipped |= set(re.findall(r"^\s*\d+ - (\S+) \(Skipped\)", console, flags=re.M))
    total = re.search(r"tests passed, \d+ tests? failed out of (\d+)", console)
    return skipped, int(total.group(1)) if total else None


def skip_reason(output):
    """The reason a test gave for skipping: the line after GoogleTest's "Skipped", or a
    script's "SKIP name: reason"."""
    m = re.search(r": Skipped\n(.+)", output) or re.search(r"^SKIP[^:\n]*: (.+)$", output,
                                                            flags=re.M)
    return m.group(1).strip() if m else ""


def main(argv):
    if len(argv) < 2 or argv[0].startswith("-"):
        sys.exit(__doc__)
    build, console_path, sanitized = argv[0], argv[1], "--sanitized" in argv[2:]
    with open(console_path, errors="replace") as f:
        names, total = skipped_in(f.read())
    if total is None:
        sys.exit(f"skipped_tests: {console_path} holds no ctest summary")
    path = os.path.join(build, "Testing", "Temporary", "LastTest.log")
    with open(path, errors="replace") as f:
        outputs = test_outputs(f.read())
    have = capabilities(build, sanitized)
    skipped = {n: skip_reason(outputs.get(n, "")) for n in names}
    problems = []
    print(f"skipped_tests: {len(skipped)} of {total} tests skipped in {build}")
    for name, reason in sorted(skipped.items()):
        missing = [cap for pattern, cap in REASONS if re.search(pattern, reason)]
        if not missing:
            problems.append(f"{name}: skipped for a reason not known here: {reason!r}")
        elif all(have[cap] for cap in missing):
            problems.append(f"{name}: skipped ({reason}), but this machine has "
                            f"{', '.join(missing)}: it can run it")
        print(f"  skipped {name}: {reason or '(no reason given)'}")
    for family, pattern in FAMILIES:
        members = [n for n in outputs if re.search(pattern, n)]
        if members:
            gone = [n for n in members if n in skipped]
            print(f"  {family}: {len(members) - len(gone)} ran, {len(gone)} skipped")
    print("  this machine: " + ", ".join(f"{k} {'yes' if v else 'no'}" for k, v in have.items()))
    for problem in problems:
        print("FAIL " + problem)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
