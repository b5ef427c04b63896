#!/usr/bin/env python3
"""The Debian packages installed where nothing else was (docs/install.md, "How this is tested"):
a Debian root made by debootstrap from Debian's packages alone (--variant=minbase: the
Essential packages and apt), into which apt installs ./sextant_*.deb and what it asks for.

  1. apt-get install --no-install-recommends ./sextant_*.deb: the Depends alone. `sextant run`
     of the built-in scenario (Fig. 12, 8 agent processes) converges, `campaign` and `analyze`
     run, each with --no-plot; `analyze --plot` says clearly that it cannot draw.
  2. apt-get purge --autoremove sextant (the root is as debootstrap left it), then apt-get
     install ./sextant_*.deb as apt does by default, with its Recommends: `run` and `campaign`
     draw their pictures, `analyze --plot` draws the framework, openssl is there (`run
     --secure`).
  3. apt-get install ./sextant-dev_*.deb: examples/custom_law configures and builds against it
     with nothing but its Depends (and build-essential, cmake).

The programs run in the root under a new network namespace with only its own loopback up and
a /dev/shm of their own, so they touch no other interface and no other run's segments.
Needs root, debootstrap and access to the Debian mirror the host's apt uses (or --mirror).
Measured on the 2-core development machine: see docs/install.md.

usage: chroot_test.py --debs DIR [--work DIR] [--mirror URI] [--source-dir S] [--keep]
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

SUITE = "bookworm"
DDS_LOCK = "/tmp/sextant-dds.lock"  # taken around every DDS run, as by the tests
HERE = os.path.dirname(os.path.abspath(__file__))


class Failure(Exception):
    pass


def check(condition, message):
    if not condition:
        raise Failure(message)


def run(command, expect=0, timeout=1800, **kwargs):
    print("+", " ".join(command), flush=True)
    result = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            timeout=timeout, **kwargs)
    check(result.returncode == expect,
          f"{' '.join(command)} exited {result.returncode}, expected {expect}:\n{result.stdout}")
    return result.stdout


def host_mirror():
    """The Debian mirror this machine's apt installs bookworm from."""
    policy = run(["apt-cache", "policy"])
    m = re.search(r"^\s*\d+\s+(\S+)\s+" + SUITE + r"/main\s", policy, flags=re.M)
    check(m, f"apt knows no {SUITE}/main source; give --mirror")
    return m.group(1)


class Root:
    """A debootstrapped root with /proc, /dev/pts and /dev/shm mounted while in use."""

    def __init__(self, path):
        self.path = path
        self.mounts = []

    def mount(self):
        for kind, target in (("proc", "proc"), ("devpts", "dev/pts"), ("tmpfs", "dev/shm")):
            where = os.path.join(self.path, target)
            os.makedirs(where, exist_ok=True)
            run(["mount", "-t", kind, kind, where])
            self.mounts.append(where)
        shutil.copy("/etc/resolv.conf", os.path.join(self.path, "etc", "resolv.conf"))

    def unmount(self):
        for where in reversed(self.mounts):
            subprocess.run(["umount", "-l", where])
        self.mounts = []

    def chroot(self, *command, expect=0, timeout=1800, isolated=False):
        """`command` in the root; `isolated`: in a new network namespace whose only interface is
        its loopback, up (the programs' DDS traffic stays there), holding the machine's DDS
        test lock as every run of DDS tests does."""
        env = {"PATH": "/usr/sbin:/usr/bin:/sbin:/bin", "HOME": "/root", "LANG": "C.UTF-8",
               "DEBIAN_FRONTEND": "noninteractive"}
        inner = ["chroot", self.path, *command]
        if isolated:
            inner = ["flock", DDS_LOCK, "unshare", "--net", "--", "sh", "-c",
                     'ip link set lo up && exec "$@"', "sh", *inner]
        return run(inner, expect=expect, timeout=timeout, env=env)

    def installed(self):
        listing = self.chroot("dpkg-query", "-W", "-f", "${Package}\n")
        return set(listing.split())


def sextant_checks(root, plots):
    """run (the built-in scenario), campaign and analyze in the root; with `plots` the
    pictures must be drawn, without them the commands must still succeed."""
    out = "/tmp/sextant-out-" + ("plots" if plots else "bare")
    no_plot = [] if plots else ["--no-plot"]
    scenarios = "/usr/share/sextant/scenarios"
    root.chroot("rm", "-rf", out)
    started = time.time()
    text = root.chroot("sextant", "run", f"{scenarios}/fig12_frameless_3d.yaml", "--out",
                       f"{out}/fig12", "--quiet", *no_plot, isolated=True, timeout=600)
    run_s = time.time() - started
    with open(os.path.join(root.path, out.lstrip("/"), "fig12", "summary.json")) as f:
        summary = json.load(f)
    check(summary["converged"] and summary["mode"] == "lockstep" and summary["agents"] == 8,
          f"sextant run of Fig. 12 in the root: {summary}\n{text}")
    root.chroot("sextant", "campaign", f"{scenarios}/fig04a_two_agents_2d.yaml", "--vary",
                "control.gain=1,2", "--out", f"{out}/campaign", "--quiet", *no_plot,
                isolated=True, timeout=600)
    formation = "/usr/share/sextant/formations/fig2_trapezoid.yaml"
    if plots:
        root.chroot("sextant", "analyze", formation, "--plot", f"{out}/analyze.png")
    else:
        root.chroot("sextant", "analyze", formation, "--json")
    pictures = {p: os.path.isfile(os.path.join(root.path, out.lstrip("/"), p))
                for p in ("fig12/run.png", "campaign/campaign.png", "analyze.png")}
    if plots:
        check(all(pictures.values()), f"pictures drawn with the Recommends installed: {pictures}")
    else:
        check(not any(pictures.values()), f"pictures without --plot: {pictures}")
    print(f"{'with' if plots else 'without'} Recommends: run (Fig. 12, 8 agents) converged in "
          f"{run_s:.1f} s, campaign and analyze done; pictures {pictures}", flush=True)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--debs", required=True, help="directory of sextant_*.deb, sextant-dev_*.deb")
    parser.add_argument("--work", default="/tmp/sextant-chroot")
    parser.add_argument("--mirror", help="Debian mirror URI (default: the host apt's)")
    parser.add_argument("--source-dir", default=os.path.dirname(os.path.dirname(HERE)))
    parser.add_argument("--keep", action="store_true", help="keep the root afterwards")
    args = parser.parse_args()
    signal.signal(signal.SIGTERM, lambda *_: sys.exit("chroot_test: terminated"))  # unmount
    check(os.geteuid() == 0, "needs root (debootstrap, chroot, mount, unshare)")
    check(shutil.which("debootstrap"), "needs debootstrap (apt-get install debootstrap)")
    debs = {name: sorted(glob.glob(os.path.join(args.debs, f"{name}_*.deb")))
            for name in ("sextant", "sextant-dev")}
    check(all(len(d) == 1 for d in debs.values()), f"packages in {args.debs}: {debs}")
    mirror = args.mirror or host_mirror()
    path = os.path.join(args.work, "root")
    shutil.rmtree(args.work, ignore_errors=True)
    os.makedirs(args.work)
    root = Root(path)
    times = {}
    try:
        started = time.time()
        run(["debootstrap", "--variant=minbase", SUITE, path, mirror], timeout=3600)
        times["debootstrap"] = time.time() - started
        print(f"debootstrap: {times['debootstrap']:.0f} s", flush=True)
        root.mount()
        base = root.installed()
        os.makedirs(os.path.join(path, "tmp", "debs"), exist_ok=True)
        for name, (deb,) in debs.items():
            shutil.copy(deb, os.path.join(path, "tmp", "debs"))
        deb_in_root = {n: "/tmp/debs/" + os.path.basename(d[0]) for n, d in debs.items()}
        root.chroot("apt-get", "update", "-q")

        started = time.time()
        root.chroot("apt-get", "install", "-y", "-q", "--no-install-recommends",
                    deb_in_root["sextant"])
        times["install Depends"] = time.time() - started
        depends_only = root.installed() - base
        print(f"the Depends brought {len(depends_only)} packages: "
              f"{' '.join(sorted(depends_only))}", flush=True)
        check("python3-matplotlib" not in depends_only, "matplotlib came with the Depends")
        sextant_checks(root, plots=False)
        # analyze --plot without matplotlib: a clear message, not a crash.
        text = root.chroot("sextant", "analyze",
                           "/usr/share/sextant/formations/fig2_trapezoid.yaml", "--plot",
                           "/tmp/a.png", expect=1)
        check("matplotlib" in text, f"analyze --plot without matplotlib said:\n{text}")

        # Removed with what it brought, then installed as apt does by default: Recommends too.
        root.chroot("apt-get", "purge", "-y", "-q", "--autoremove", "sextant")
        check(root.installed() == base, "purging sextant left packages behind: "
              f"{' '.join(sorted(root.installed() - base))}")
        started = time.time()
        root.chroot("apt-get", "install", "-y", "-q", deb_in_root["sextant"])
        times["install with Recommends"] = time.time() - started
        recommends = root.installed() - base - depends_only
        print(f"the Recommends brought {len(recommends)} more packages", flush=True)
        check({"python3-matplotlib", "python3-numpy", "python3-yaml", "openssl"} <= recommends,
              f"the Recommends brought {sorted(recommends)}")
        sextant_checks(root, plots=True)
        root.chroot("sh", "-c", "command -v openssl")  # run --secure's credentials

        started = time.time()
        root.chroot("apt-get", "install", "-y", "-q", "--no-install-recommends",
                    deb_in_root["sextant-dev"], "build-essential", "cmake")
        times["install sextant-dev"] = time.time() - started
        example = os.path.join(path, "tmp", "custom_law")
        shutil.copytree(os.path.join(args.source_dir, "examples", "custom_law"), example,
                        ignore=shutil.ignore_patterns("build*"))
        started = time.time()
        root.chroot("cmake", "-S", "/tmp/custom_law", "-B", "/tmp/custom_law/build")
        root.chroot("cmake", "--build", "/tmp/custom_law/build", "-j2")
        times["build custom_law"] = time.time() - started
    except (Failure, subprocess.TimeoutExpired) as e:
        print(f"FAIL: {e}", flush=True)
        return 1
    finally:
        root.unmount()
        if not args.keep:
            shutil.rmtree(args.work, ignore_errors=True)
    print("times: " + ", ".join(f"{k} {v:.0f} s" for k, v in times.items()))
    print("PASS", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
