#!/usr/bin/env python3
"""Tests of the installed and packaged Sextant (issue 11; docs/install.md, docs/extending.md).

relocatable  `cmake --install` into a temporary prefix, the prefix moved elsewhere; no file of
             it holds the source or the build path; then, in a mount namespace with both trees
             hidden under empty tmpfs mounts, `sim`, `run`, `analyze --plot`, `plot` and
             SEXTANT_DATA_DIR work from the moved prefix (run_from_prefix.py). Exit 77
             (skipped) where such a namespace is not permitted, after the other checks.
custom_law   examples/custom_law built against a moved prefix by find_package(sextant) and run
             as every agent of Fig. 12 to convergence (the trees hidden where permitted).
deb          `cpack -G DEB`: the runtime package holds the programs and share/sextant under
             /usr and depends on the Debian package of every library its programs link (Fast
             DDS's among them); the -dev package holds the headers, libraries and the CMake
             package and depends on the package of every CMake package that config finds;
             the extracted packages run `sim` with their data found beside the programs.

usage: install_test.py CASE --source-dir S --build-dir B --cmake CMAKE --cpack CPACK
                       --domain D
"""
import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
SKIPPED = 77


class Failure(Exception):
    pass


def check(condition, message):
    if not condition:
        raise Failure(message)


def run(command, expect=0, timeout=600, **kwargs):
    print("+", " ".join(command), flush=True)
    result = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            timeout=timeout, **kwargs)
    check(result.returncode == expect,
          f"{' '.join(command)} exited {result.returncode}, expected {expect}:\n{result.stdout}")
    return result.stdout


# --- an installed prefix ----------------------------------------------------------------

def install_moved(args, tmp):
    """Installs the build tree into tmp/stage and moves it to tmp/moved/sextant."""
    stage = os.path.join(tmp, "stage")
    run([args.cmake, "--install", args.build_dir, "--prefix", stage])
    prefix = os.path.join(tmp, "moved", "sextant")
    os.makedirs(os.path.dirname(prefix))
    os.rename(stage, prefix)
    return prefix


def expected_files(args):
    """What an installed prefix (or /usr of the packages) must hold, relative to it."""
    files = ["bin/sextant", "bin/sextant-world", "bin/sextant-agent",
             "share/sextant/profiles/loopback.xml", "share/sextant/idl/sensing.idl",
             # the page of `sextant view` and the npm libraries it runs on (docs/view.md)
             "share/sextant/web/index.html", "share/sextant/web/app.js",
             "share/sextant/web/vendor/three.module.js", "share/sextant/web/vendor/uPlot.esm.js",
             "share/sextant/web/vendor/addons/controls/OrbitControls.js",
             "include/sextant/agent/controller.h", "include/sextant/agent/agent_main.h",
             "include/sextant/dds/participant.h", "include/sextant/model/world.h",
             "include/sextant/msg/sensing.h", "include/sextant/msg/sensingPubSubTypes.h",
             "lib/libsextant_agent.a", "lib/libsextant_dds.a", "lib/libsextant_msgs.a",
             "lib/cmake/sextant/sextantConfig.cmake",
             "lib/cmake/sextant/sextantConfigVersion.cmake",
             "lib/cmake/sextant/sextantTargets.cmake",
             "lib/cmake/sextant/FindSuiteSparseQR.cmake"]
    for subdir in ("scenarios", "formations", "plots", "profiles"):
        for name in sorted(os.listdir(os.path.join(args.source_dir, "deploy", subdir))):
            files.append(f"share/sextant/{subdir}/{name}")
    return files


def check_layout(args, prefix):
    missing = [f for f in expected_files(args) if not os.path.isfile(os.path.join(prefix, f))]
    check(not missing, f"missing from {prefix}: {missing}")
    for program in ("sextant", "sextant-world", "sextant-agent"):
        check(os.access(os.path.join(prefix, "bin", program), os.X_OK), f"{program} not executable")
    internal = [f for f in ("lib/libsextant_world.a", "lib/libsextant_launcher.a")
                if os.path.exists(os.path.join(prefix, f))]
    check(not internal, f"internal libraries installed: {internal}")


def tree_path_pattern(path):
    """`path` as a whole path in a file's bytes: not the tail of a longer one (/usr/src)."""
    return re.compile(rb"(?<![\w.\-/])" + re.escape(os.fsencode(path)) + rb"(?![\w.\-])")


def check_no_tree_paths(args, root):
    """No file under `root` (programs, libraries, headers, CMake files, data) names the
    source or the build tree."""
    patterns = {path: tree_path_pattern(path) for path in (args.source_dir, args.build_dir)}
    offenders = []
    scanned = 0
    for directory, _, names in os.walk(root):
        for name in names:
            path = os.path.join(directory, name)
            if os.path.islink(path):
                continue
            with open(path, "rb") as f:
                data = f.read()
            scanned += 1
            offenders += [f"{path} names {tree}" for tree, p in patterns.items() if p.search(data)]
    check(scanned > 50, f"only {scanned} files scanned under {root}")
    check(not offenders, "installed files name the source or build tree:\n" + "\n".join(offenders))
    print(f"{scanned} files under {root}: none names {args.source_dir} or {args.build_dir}")


# --- hiding the trees -------------------------------------------------------------------

def hidden_trees(args):
    """The directories to hide: the source tree, and the build tree unless inside it."""
    trees = [args.source_dir]
    if os.path.commonpath([args.source_dir, args.build_dir]) != args.source_dir:
        trees.append(args.build_dir)
    return trees


def hiding_command(args, trees, tmp):
    """A command prefix that runs what follows in a new mount namespace with `trees` under
    empty read-only tmpfs mounts (unshare(1); needs root or CAP_SYS_ADMIN). None where that is
    not permitted here."""
    mounts = " && ".join(f"mount -t tmpfs -o ro,size=16k sextant-hidden '{t}'" for t in trees)
    prefix = ["unshare", "--mount", "--propagation", "private", "--", "/bin/sh", "-c",
              mounts + ' && cd "$0" && exec "$@"', tmp]
    if shutil.which("unshare") is None:
        return None
    probe = subprocess.run(prefix + ["/bin/true"], stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, text=True)
    if probe.returncode != 0:
        print("cannot hide the trees here (unshare --mount / mount tmpfs not permitted):\n" +
              probe.stdout)
        return None
    return prefix


def run_from_prefix(args, tmp, case, prefix, extra=()):
    """run_from_prefix.py CASE, copied out of the source tree, with the trees hidden where
    permitted; returns whether they were hidden."""
    script = os.path.join(tmp, "run_from_prefix.py")
    shutil.copy2(os.path.join(HERE, "run_from_prefix.py"), script)
    trees = hidden_trees(args)
    hide = hiding_command(args, trees, tmp)
    work = os.path.join(tmp, "work")
    os.makedirs(work, exist_ok=True)
    command = [sys.executable if sys.executable.startswith("/usr/") else "/usr/bin/python3",
               script, case, "--prefix", prefix, "--work", work, "--domain", str(args.domain),
               *extra]
    if hide:
        command = hide + command + ["--hidden", *trees]
    print(run(command, cwd=tmp, timeout=900))
    return hide is not None


# --- cases --------------------------------------------------------------------------------

def case_relocatable(args, tmp):
    prefix = install_moved(args, tmp)
    check_layout(args, prefix)
    check_no_tree_paths(args, prefix)
    hidden = run_from_prefix(args, tmp, "relocatable", prefix)
    return 0 if hidden else SKIPPED


def case_custom_law(args, tmp):
    prefix = install_moved(args, tmp)
    example = os.path.join(tmp, "custom_law")
    shutil.copytree(os.path.join(args.source_dir, "examples", "custom_law"), example,
                    ignore=shutil.ignore_patterns("build*"))
    run_from_prefix(args, tmp, "custom_law", prefix,
                    ["--example", example, "--cmake", args.cmake])
    return 0


def deb_field(deb, field):
    return subprocess.run(["dpkg-deb", "-f", deb, field], stdout=subprocess.PIPE,
                          text=True, check=True).stdout.strip()


def package_names(depends):
    """Package names of a Depends field ("a (>= 1), b | c" -> {a, b, c})."""
    names = set()
    for alternative in re.split(r"[,|]", depends):
        m = re.match(r"\s*([a-z0-9][a-z0-9+.\-]*)", alternative)
        if m:
            names.add(m.group(1))
    return names


def owning_packages(paths):
    """path -> the installed Debian packages holding it (as dpkg knows it: /lib or /usr/lib;
    empty when none does), by one dpkg -S."""
    variants = {}
    for path in paths:
        names = {path, os.path.realpath(path)}
        for name in list(names):
            if name.startswith("/usr/lib/"):
                names.add(name[len("/usr"):])
            elif name.startswith("/lib/"):
                names.add("/usr" + name)
        variants[path] = names
    queried = sorted(set().union(*variants.values())) if variants else []
    listing = subprocess.run(["dpkg", "-S", *queried], stdout=subprocess.PIPE,
                             stderr=subprocess.DEVNULL, text=True).stdout
    holders = {}
    for line in listing.splitlines():
        owners, _, held = line.rpartition(": ")
        holders.setdefault(held, set()).update(o.strip().split(":")[0]
                                               for o in owners.split(","))
    return {path: set().union(*(holders.get(n, set()) for n in names))
            for path, names in variants.items()}


class InstalledPackages:
    """Depends and Provides of every installed package, read once (dpkg-query)."""

    def __init__(self):
        listing = subprocess.run(
            ["dpkg-query", "-W", "-f", "${Package}\t${Depends}, ${Pre-Depends}\t${Provides}\n"],
            stdout=subprocess.PIPE, text=True, check=True).stdout
        self.depends, self.provides = {}, {}
        for line in listing.splitlines():
            name, depends, provides = (line.split("\t") + ["", ""])[:3]
            self.depends[name] = package_names(depends)
            self.provides[name] = package_names(provides)

    def closure(self, names):
        """`names` and every installed package they depend on, transitively."""
        seen, todo = set(), list(names)
        while todo:
            name = todo.pop()
            if name not in seen:
                seen.add(name)
                todo += [n for n in self.depends.get(name, ()) if n not in seen]
        return seen


def case_deb(args, tmp):
    out = os.path.join(tmp, "packages")
    run([args.cpack, "--config", os.path.join(args.build_dir, "CPackConfig.cmake"), "-G", "DEB",
         "-B", out])
    debs = {deb_field(os.path.join(out, f), "Package"): os.path.join(out, f)
            for f in os.listdir(out) if f.endswith(".deb")}
    check(set(debs) == {"sextant", "sextant-dev"}, f"packages made: {sorted(debs)}")
    for name, deb in sorted(debs.items()):
        print(f"{os.path.basename(deb)}: {os.path.getsize(deb)} bytes; Depends: "
              f"{deb_field(deb, 'Depends')}")

    # Contents (dpkg-deb -c) and layout, by component.
    listing = {name: {line.split()[-1].lstrip(".") for line in
                      run(["dpkg-deb", "-c", deb]).splitlines() if line.strip()}
               for name, deb in debs.items()}
    files = ["/usr/" + f for f in expected_files(args)]
    runtime = [f for f in files if f.startswith(("/usr/bin/", "/usr/share/"))]
    development = [f for f in files if f not in runtime]
    check(not [f for f in runtime if f not in listing["sextant"]],
          f"missing from the sextant package: {[f for f in runtime if f not in listing['sextant']]}")
    check(not [f for f in development if f not in listing["sextant-dev"]],
          "missing from sextant-dev: " +
          str([f for f in development if f not in listing["sextant-dev"]]))
    check(not [f for f in listing["sextant"] if f.startswith(("/usr/include/", "/usr/lib/"))],
          "the runtime package holds development files")

    root = os.path.join(tmp, "root")
    for deb in debs.values():
        run(["dpkg-deb", "-x", deb, root])
    check_no_tree_paths(args, root)

    # Runtime: a package for every library the programs link (their NEEDED entries, as
    # dpkg-shlibdeps reads them), Fast DDS's too; a package may be named by what it provides.
    depends = package_names(deb_field(debs["sextant"], "Depends"))
    installed = InstalledPackages()
    library_paths = {}
    for program in ("sextant", "sextant-world", "sextant-agent"):
        path = os.path.join(root, "usr", "bin", program)
        needed = re.findall(r"\(NEEDED\)\s+Shared library: \[(\S+)\]",
                            run(["readelf", "-d", path]))
        resolved = dict(re.findall(r"^\s*(\S+) => (/\S+)", run(["ldd", path]), flags=re.M))
        check(needed and set(needed) <= set(resolved),
              f"{program}: NEEDED {needed}, resolved {sorted(resolved)}")
        library_paths.update({lib: resolved[lib] for lib in needed})
    owners = owning_packages(library_paths.values())
    linked = {lib: set().union(*({o} | installed.provides.get(o, set()) for o in owners[path]))
              if owners[path] else set() for lib, path in library_paths.items()}
    fastrtps = [lib for lib in linked if lib.startswith("libfastrtps.so")]
    check(fastrtps and linked[fastrtps[0]], f"sextant-agent links no packaged libfastrtps: "
                                            f"{linked}")
    unowned = sorted(lib for lib, owners in linked.items() if not owners)
    check(not unowned, f"linked libraries no Debian package holds: {unowned}")
    undeclared = {lib: owners for lib, owners in linked.items() if not owners & depends}
    check(not undeclared, f"linked libraries whose packages are not in Depends: {undeclared}")
    print(f"Depends covers the {len(linked)} libraries linked, Fast DDS's "
          f"({', '.join(sorted(linked[fastrtps[0]]))}) among them")

    # Development: a consumer configured against the extracted packages; the package of every
    # CMake package (and SuiteSparse header) found for it must be in sextant-dev's Depends,
    # directly or through them.
    consumer = os.path.join(tmp, "consumer")
    os.makedirs(consumer)
    with open(os.path.join(consumer, "CMakeLists.txt"), "w") as f:
        f.write("cmake_minimum_required(VERSION 3.22)\nproject(consumer LANGUAGES CXX)\n"
                "find_package(sextant 0.1 REQUIRED)\n"
                "foreach(t sextant::core sextant::dds sextant::agent)\n"
                "  if(NOT TARGET ${t})\n    message(FATAL_ERROR \"no ${t}\")\n  endif()\n"
                "endforeach()\n")
    build = os.path.join(consumer, "build")
    run([args.cmake, "-S", consumer, "-B", build, "-DCMAKE_PREFIX_PATH=" + os.path.join(root, "usr")])
    found = {}
    with open(os.path.join(build, "CMakeCache.txt")) as f:
        for line in f:
            m = re.match(r"^(\w[\w\-]*)_DIR:PATH=(/.*)$", line.strip())
            if m:
                found[m.group(1)] = m.group(2)
    check(found.get("sextant") == os.path.join(root, "usr", "lib", "cmake", "sextant"),
          f"the consumer found sextant at {found.get('sextant')}")
    closure = installed.closure(package_names(deb_field(debs["sextant-dev"], "Depends")) -
                                {"sextant"})
    # /usr/include: a find module's include directory, held by every -dev package.
    checked = {name: path for name, path in found.items()
               if name != "sextant" and not path.startswith(root) and path != "/usr/include"}
    holders = owning_packages(checked.values())
    missing = {}
    for name, path in checked.items():
        check(holders[path], f"{name} found at {path}, which no Debian package holds")
        if not holders[path] & closure:
            missing[name] = sorted(holders[path])
    check(not missing, f"CMake packages found whose Debian packages sextant-dev lacks: {missing}")
    check({"Eigen3", "fastrtps", "yaml-cpp", "SuiteSparseQR_INCLUDE"} <= set(found),
          f"dependencies found: {sorted(found)}")

    # The extracted tree is relocated too: its programs find their data beside them.
    sextant = os.path.join(root, "usr", "bin", "sextant")
    scenario = os.path.join(root, "usr", "share", "sextant", "scenarios", "fig11_frameless_2d.yaml")
    env = {k: v for k, v in os.environ.items() if k != "SEXTANT_DATA_DIR"}
    run([sextant, "sim", scenario, "--out", os.path.join(tmp, "sim"), "--quiet", "--no-plot"],
        env=env)
    return 0


CASES = {"relocatable": case_relocatable, "custom_law": case_custom_law, "deb": case_deb}


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("case", choices=sorted(CASES))
    parser.add_argument("--source-dir", required=True)
    parser.add_argument("--build-dir", required=True)
    parser.add_argument("--cmake", required=True)
    parser.add_argument("--cpack", required=True)
    parser.add_argument("--domain", type=int, required=True)
    args = parser.parse_args()
    args.source_dir = os.path.realpath(args.source_dir)
    args.build_dir = os.path.realpath(args.build_dir)
    os.environ["SEXTANT_DOMAIN"] = str(args.domain)
    # Outside both trees (they are hidden later), removed at the end.
    tmp = tempfile.mkdtemp(prefix=f"sextant-{args.case}-")
    check_outside = [t for t in (args.source_dir, args.build_dir)
                     if os.path.commonpath([t, tmp]) == t]
    try:
        check(not check_outside, f"the temporary directory {tmp} lies inside {check_outside}")
        code = CASES[args.case](args, tmp)
    except (Failure, subprocess.TimeoutExpired, subprocess.CalledProcessError) as e:
        print(f"FAIL {args.case}: {e}", flush=True)
        return 1
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print(("PASS " if code == 0 else "SKIPPED (trees not hidden) ") + args.case, flush=True)
    return code


if __name__ == "__main__":
    sys.exit(main())
