#!/usr/bin/env python3
"""Tests of the installed and packaged Sextant (issue 11; docs/install.md, docs/extending.md).

relocatable  `cmake --install` into a temporary prefix, the prefix moved elsewhere; no file of
             it holds the source or the build path; then, in a mount namespace with both trees
             hidden under empty tmpfs mounts, `sim`, `run`, `analyze --plot`, `plot` and
             SEXTANT_DATA_DIR work from the moved prefix (run_from_prefix.py). Exit 77
             (skipped) where such a namespace is not permitted, after the other checks.
custom_law   examples/custom_law built against a moved prefix by find_package(sextant) and run
             as every agent of Fig. 12 to convergence (the trees hidden where permitted).
deb          `cpack -G DEB`: sextant, sextant-dev and sextant-dbgsym; lintian finds no error and
             no warning in the first two; the runtime package holds the programs, their manual
             pages, the bash completion and share/sextant under /usr, each package its
             copyright and changelog; the programs are stripped, their symbols in -dbgsym by
             build id; what every packaged file needs is covered by its package's Depends and
             Recommends (package_needs.py); the -dev package's Depends cover the package of
             every CMake package its config finds; the extracted packages run `sim` with their
             data found beside the programs.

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

from package_needs import InstalledPackages, deb_field, owning_packages, package_names, unmet_needs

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
             "share/sextant/web/scene.js", "share/sextant/web/connection.js",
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


def case_python(args, tmp):
    prefix = install_moved(args, tmp)
    law = os.path.join(tmp, "frameless_law.py")
    shutil.copy2(os.path.join(args.source_dir, "examples", "python_law", "frameless_law.py"), law)
    hidden = run_from_prefix(args, tmp, "python", prefix, ["--law", law])
    return 0 if hidden else SKIPPED


def programs(args):
    """The programs of an installed prefix (relative to it)."""
    return [f for f in expected_files(args) if f.startswith("bin/")]


def package_files(args):
    """What the packages hold beside expected_files(): a manual page per program, the bash
    completion, each package's copyright and changelog, the README."""
    files = [f"share/man/man1/{os.path.basename(p)}.1.gz" for p in programs(args)]
    files.append("share/bash-completion/completions/sextant")
    for package in ("sextant", "sextant-dev"):
        files += [f"share/doc/{package}/copyright", f"share/doc/{package}/changelog.gz"]
    files.append("share/doc/sextant/README.md.gz")
    return files


def lintian(debs):
    """Debian's own checker: no error and no warning (informational tags are printed)."""
    if shutil.which("lintian") is None:
        raise Failure("lintian is not installed (deploy/install-deps.sh installs it)")
    result = subprocess.run(["lintian", "--fail-on", "error,warning", "--display-level",
                             ">=info", "--tag-display-limit", "0", *debs],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            timeout=600)
    print("lintian " + " ".join(os.path.basename(d) for d in debs) + ":\n" +
          (result.stdout or "(nothing to say)\n"))
    tags = [line for line in result.stdout.splitlines() if re.match(r"^[EW]: ", line)]
    check(result.returncode == 0 and not tags,
          f"lintian exited {result.returncode} with errors or warnings:\n" + "\n".join(tags))


def elf_sections(path):
    return set(re.findall(r"^\s*\[\s*\d+\]\s+(\S+)",
                          run(["readelf", "-S", "-W", path]), flags=re.M))


def build_id(path):
    m = re.search(r"Build ID: ([0-9a-f]+)", run(["readelf", "-n", path]))
    check(m, f"{path} has no build id")
    return m.group(1)


def check_debug_symbols(args, root, dbgsym_root):
    """The programs are stripped, and their symbols are in the -dbgsym package under
    /usr/lib/debug/.build-id/ID[:2]/ID[2:].debug, as Debian's, found by build id."""
    for program in programs(args):
        path = os.path.join(root, "usr", program)
        sections = elf_sections(path)
        left = sorted(s for s in sections if s == ".symtab" or s.startswith(".debug_"))
        check(not left, f"{program} is not stripped: it still has {left}")
        check(".gnu_debuglink" in sections, f"{program} does not name its debug file")
        bid = build_id(path)
        debug = os.path.join(dbgsym_root, "usr", "lib", "debug", ".build-id", bid[:2],
                             bid[2:] + ".debug")
        check(os.path.isfile(debug), f"no debug file {debug} for {program}")
        check(build_id(debug) == bid, f"{debug}: another build id")
        functions = re.findall(r"\sFUNC\s+\S+\s+\S+\s+\d+\s+(\S+)$",
                               run(["readelf", "-s", "-W", debug]), flags=re.M)
        check("main" in functions and len(functions) > 100,
              f"{debug}: {len(functions)} function symbols, main among them: {'main' in functions}")
        info = ".debug_info" in elf_sections(debug)
        print(f"{program}: stripped; {os.path.relpath(debug, dbgsym_root)} holds its symbols"
              f"{' and DWARF' if info else ' (a Release build: no DWARF; RelWithDebInfo adds it)'}")


def case_deb(args, tmp):
    out = os.path.join(tmp, "packages")
    run([args.cpack, "--config", os.path.join(args.build_dir, "CPackConfig.cmake"), "-G", "DEB",
         "-B", out])
    made = {deb_field(os.path.join(out, f), "Package"): os.path.join(out, f)
            for f in os.listdir(out) if f.endswith((".deb", ".ddeb"))}
    check(set(made) == {"sextant", "sextant-dev", "sextant-dbgsym"},
          f"packages made: {sorted(made)}")
    debs = {name: made[name] for name in ("sextant", "sextant-dev")}
    for name, deb in sorted(made.items()):
        print(f"{os.path.basename(deb)}: {os.path.getsize(deb)} bytes; Depends: "
              f"{deb_field(deb, 'Depends')}; Recommends: {deb_field(deb, 'Recommends')}")
    lintian(list(debs.values()))

    # Contents (dpkg-deb -c) and layout, by component.
    listing = {name: {line.split()[-1].lstrip(".") for line in
                      run(["dpkg-deb", "-c", deb]).splitlines() if line.strip()}
               for name, deb in debs.items()}
    files = ["/usr/" + f for f in expected_files(args) + package_files(args)]
    runtime = [f for f in files
               if f.startswith(("/usr/bin/", "/usr/share/")) and "/sextant-dev/" not in f]
    development = [f for f in files if f not in runtime]
    check(not [f for f in runtime if f not in listing["sextant"]],
          f"missing from the sextant package: {[f for f in runtime if f not in listing['sextant']]}")
    check(not [f for f in development if f not in listing["sextant-dev"]],
          "missing from sextant-dev: " +
          str([f for f in development if f not in listing["sextant-dev"]]))
    # The Python module (/usr/lib/python3/dist-packages/sextant, when built) is the runtime's:
    # `import sextant` and laws in Python as agents need no -dev package.
    python = "/usr/lib/python3/dist-packages/sextant/"
    development_held = [f for f in listing["sextant"]
                        if f.startswith(("/usr/include/", "/usr/lib/"))
                        and not (f.startswith(python) or python.startswith(f))]
    check(not development_held,
          f"the runtime package holds development files: {development_held[:10]}")
    built_python = os.path.isdir(os.path.join(args.build_dir, "lib", "python3", "dist-packages",
                                              "sextant"))
    check(not built_python or python + "__init__.py" in listing["sextant"],
          "the Python module is built but not in the sextant package")
    check(not [f for f in listing["sextant-dev"] if f.startswith(python)],
          "sextant-dev holds the Python module")

    roots = {name: os.path.join(tmp, "extracted", name) for name in made}
    for name, deb in made.items():
        os.makedirs(roots[name])
        run(["dpkg-deb", "-x", deb, roots[name]])
    root = os.path.join(tmp, "root")  # both packages together, as installed
    for deb in debs.values():
        run(["dpkg-deb", "-x", deb, root])
    check_no_tree_paths(args, root)
    check_debug_symbols(args, roots["sextant"], roots["sextant-dbgsym"])

    # Depends and Recommends cover what every file of each package needs (package_needs.py).
    installed = InstalledPackages()
    for name, deb in sorted(debs.items()):
        unmet, needs = unmet_needs(deb, roots[name], installed, debs)
        kinds = {}
        for need in needs:
            kind = need.what.split()[0] if " " in need.what else "library"
            kinds.setdefault(kind, set()).add((need.what, ", ".join(sorted(need.owners))))
        for kind, items in sorted(kinds.items()):
            print(f"{name} needs ({kind}): " + "; ".join(f"{w} from {o}" for w, o in sorted(items)))
        check(not unmet, f"{name}: needs its fields do not cover:\n" + "\n".join(unmet))
        if name == "sextant":
            # Not vacuous: the programs link Fast DDS and the plot scripts import matplotlib.
            whats = {n.what for n in needs}
            check(any(w.startswith("libfastrtps.so") for w in whats) and
                  "module matplotlib" in whats, f"the needs of sextant miss the obvious: {whats}")
    # The completion installed is what the packaged sextant makes.
    completion = os.path.join(root, "usr", "share", "bash-completion", "completions", "sextant")
    with open(completion) as f:
        check(f.read() == run([os.path.join(root, "usr", "bin", "sextant"), "completion", "bash"]),
              f"{completion} is not `sextant completion bash`")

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


CASES = {"relocatable": case_relocatable, "custom_law": case_custom_law, "deb": case_deb,
         "python": case_python}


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
