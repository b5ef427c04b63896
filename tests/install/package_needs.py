"""What the files of a Debian package need from other packages, against its Depends,
Recommends and Suggests (install_test.py case deb, chroot_test.py; docs/install.md).

It inspects whatever the package holds, so it stays complete as the package grows:
  ELF files    every NEEDED shared library (readelf -d, resolved by ldd)           -> Depends
  Python       every module imported (ast), resolved by the system python3 as the
               programs run it (/usr/bin/python3 -I), and the interpreter itself  -> Depends or
               (an import inside try/except ImportError: optional)                  Recommends
                                                                                   (or Suggests)
  #! scripts   the interpreter                                                    -> Depends or
                                                                                     Recommends
  any file     a program or data file of another package named by its absolute
               path (/usr/bin/openssl in a program, /usr/share/javascript/... in
               a page), where this machine has it                                 -> Depends or
                                                                                     Recommends
  symlinks     a target outside the package                                       -> Depends or
                                                                                     Recommends
A need is the Debian package that holds the file (dpkg -S); it is met when that package, or
what it provides, is Essential or lies in the closure of the declared packages over the
installed packages' Depends. So the machine running the check must have the package's
dependencies installed (the build machine has).
"""
import ast
import json
import os
import re
import subprocess

PYTHON = "/usr/bin/python3"  # what the programs run the plot scripts with (app::python3())
ELF_MAGIC = b"\x7fELF"
# An absolute path of a program, or of a file under /usr/share or /usr/lib, as a whole word.
ABSOLUTE_PATH = re.compile(
    rb"(?<![\w.\-/])(/(?:usr/)?s?bin/[\w.+\-]+|/usr/(?:share|lib|libexec)/[\w.+\-/]*[\w+\-])"
    rb"(?![\w.+\-/])")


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
            if name.startswith(("/usr/lib/", "/usr/bin/", "/usr/sbin/")):
                names.add(name[len("/usr"):])
            elif name.startswith(("/lib/", "/bin/", "/sbin/")):
                names.add("/usr" + name)
        variants[path] = names
    queried = sorted(set().union(*variants.values())) if variants else []
    listing = subprocess.run(["dpkg", "-S", *queried], stdout=subprocess.PIPE,
                             stderr=subprocess.DEVNULL, text=True).stdout if queried else ""
    holders = {}
    for line in listing.splitlines():
        owners, _, held = line.rpartition(": ")
        holders.setdefault(held, set()).update(o.strip().split(":")[0]
                                               for o in owners.split(","))
    return {path: set().union(*(holders.get(n, set()) for n in names))
            for path, names in variants.items()}


class InstalledPackages:
    """Depends, Provides and Essential of every installed package, read once (dpkg-query)."""

    def __init__(self):
        listing = subprocess.run(
            ["dpkg-query", "-W", "-f",
             "${Package}\t${Depends}, ${Pre-Depends}\t${Provides}\t${Essential}\n"],
            stdout=subprocess.PIPE, text=True, check=True).stdout
        self.depends, self.provides, self.essential = {}, {}, set()
        for line in listing.splitlines():
            name, depends, provides, essential = (line.split("\t") + ["", "", ""])[:4]
            self.depends[name] = package_names(depends)
            self.provides[name] = package_names(provides)
            if essential.strip() == "yes":
                self.essential.add(name)

    def closure(self, names):
        """`names` and every installed package they depend on, transitively."""
        seen, todo = set(), list(names)
        while todo:
            name = todo.pop()
            if name not in seen:
                seen.add(name)
                todo += [n for n in self.depends.get(name, ()) if n not in seen]
        return seen


class Need:
    """One thing a packaged file needs: `what` (a library, a module, a path), the file `path`
    of this machine that provides it, the packages holding that, and the field that must
    cover it (Depends, or Recommends: also met by Depends; Suggests: by any of the three)."""

    def __init__(self, file, what, path, field):
        self.file, self.what, self.path, self.field = file, what, path, field
        self.owners = set()


# --- what the files need -----------------------------------------------------------------

def read_bytes(path, limit=None):
    with open(path, "rb") as f:
        return f.read(limit) if limit else f.read()


def elf_needs(file, path):
    dynamic = subprocess.run(["readelf", "-d", path], stdout=subprocess.PIPE,
                             stderr=subprocess.DEVNULL, text=True).stdout
    needed = re.findall(r"\(NEEDED\)\s+Shared library: \[(\S+)\]", dynamic)
    if not needed:
        return [], []  # static, or an object without dynamic section
    ldd = subprocess.run(["ldd", path], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                         text=True).stdout
    resolved = dict(re.findall(r"^\s*(\S+) => (/\S+)", ldd, flags=re.M))
    problems = [f"{file}: NEEDED {lib} is not found on this machine (ldd)" for lib in needed
                if lib not in resolved]
    return [Need(file, lib, resolved[lib], "Depends") for lib in needed if lib in resolved], problems


def optional_imports(tree):
    """The Import nodes inside a try whose handlers catch ImportError (or a base of it)."""
    optional = set()
    for node in ast.walk(tree):
        if not isinstance(node, ast.Try):
            continue
        caught = set()
        for handler in node.handlers:
            types = handler.type.elts if isinstance(handler.type, ast.Tuple) else [handler.type]
            caught |= {getattr(t, "id", None) for t in types if t is not None}
            if handler.type is None:
                caught.add("Exception")
        if caught & {"ImportError", "ModuleNotFoundError", "Exception", "BaseException"}:
            for inner in node.body:
                optional |= {id(n) for n in ast.walk(inner)}
    return optional


def python_imports(path):
    """(module, optional) of every absolute import of the Python file `path`."""
    tree = ast.parse(read_bytes(path), filename=path)
    optional = optional_imports(tree)
    imports = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names = [node.module]
        else:
            continue
        imports += [(n.split(".")[0], id(node) in optional) for n in names]
    return imports


def own_module(root, file, module):
    """Whether `module` is one of the package's own: beside the importing file (sys.path[0] of
    a script), or a top-level package or module in one of the package's Python directories."""
    places = [os.path.dirname(os.path.join(root, file.lstrip("/")))]
    for directory, _, _ in os.walk(root):
        if os.path.basename(directory) in ("dist-packages", "site-packages"):
            places.append(directory)
    return any(os.path.isfile(os.path.join(p, module + ".py")) or
               os.path.isdir(os.path.join(p, module)) or
               any(n.startswith(module + ".") and n.endswith(".so")
                   for n in (os.listdir(p) if os.path.isdir(p) else []))
               for p in places)


def locate_modules(modules):
    """module -> the file the system python3 imports it from ('' where it has none: built
    into the interpreter; None where it cannot be imported)."""
    script = ("import importlib.util, json, sys\n"
              "found = {}\n"
              "for m in sys.argv[1:]:\n"
              "    try:\n"
              "        spec = importlib.util.find_spec(m)\n"
              "    except Exception:\n"
              "        spec = None\n"
              "    if spec is None:\n"
              "        found[m] = None\n"
              "    elif spec.origin in (None, 'built-in', 'frozen'):\n"
              "        locations = list(spec.submodule_search_locations or [])\n"
              "        found[m] = locations[0] if locations else ''\n"
              "    else:\n"
              "        found[m] = spec.origin\n"
              "print(json.dumps(found))\n")
    out = subprocess.run([PYTHON, "-I", "-c", script, *sorted(modules)], stdout=subprocess.PIPE,
                         text=True, check=True).stdout
    return json.loads(out)


def interpreter_of(data):
    """The interpreter of a #! line (`/usr/bin/env python3` -> python3 on PATH's /usr/bin)."""
    if not data.startswith(b"#!"):
        return None
    words = data[2:].split(b"\n", 1)[0].decode(errors="replace").split()
    if not words:
        return None
    if os.path.basename(words[0]) == "env" and len(words) > 1:
        return "/usr/bin/" + words[1]
    return words[0]


def files_of(root):
    """Every file and symlink under `root`, as the package's absolute paths."""
    for directory, _, names in os.walk(root):
        for name in names:
            full = os.path.join(directory, name)
            yield "/" + os.path.relpath(full, root), full


def needs_of(root):
    """What every file under the extracted package tree `root` needs; and what cannot be
    resolved at all (a library ldd does not find, a module python3 cannot import)."""
    needs, problems, python_files = [], [], []
    contents = {f for f, _ in files_of(root)}
    own_dirs = {"/" + os.path.relpath(d, root) for d, _, _ in os.walk(root)}
    for file, full in files_of(root):
        if os.path.islink(full):
            target = os.path.normpath(os.path.join(os.path.dirname(file), os.readlink(full)))
            if target not in contents and target not in own_dirs:
                needs.append(Need(file, "symlink to " + target, target, "Recommends"))
            continue
        data = read_bytes(full)
        if data.startswith(ELF_MAGIC):
            elf, unresolved = elf_needs(file, full)
            needs += elf
            problems += unresolved
        interpreter = interpreter_of(data)
        if interpreter:
            needs.append(Need(file, "interpreter " + interpreter, interpreter, "Recommends"))
        if file.endswith(".py") or (interpreter and "python" in interpreter):
            python_files.append((file, full))
        for path in sorted({m.decode() for m in ABSOLUTE_PATH.findall(data)}):
            if path in contents or path in own_dirs or not os.path.isfile(path):
                continue  # the package's own, or nothing this machine has (not a need here)
            needs.append(Need(file, "path " + path, path, "Recommends"))
    imports = {}
    for file, full in python_files:
        try:
            found = python_imports(full)
        except SyntaxError as e:
            problems.append(f"{file}: not Python 3 as {PYTHON} reads it: {e}")
            continue
        needs.append(Need(file, "interpreter " + PYTHON, PYTHON, "Recommends"))
        for module, optional in found:
            if not own_module(root, file, module):
                imports.setdefault(module, []).append((file, optional))
    located = locate_modules(imports) if imports else {}
    for module, users in sorted(imports.items()):
        for file, optional in users:
            where = located.get(module)
            if where is None:
                if not optional:
                    problems.append(f"{file}: imports {module}, which {PYTHON} cannot import")
                continue
            needs.append(Need(file, "module " + module, where or PYTHON,
                              "Suggests" if optional else "Recommends"))
    return needs, problems


def unmet_needs(deb, root, installed, siblings=None):
    """The needs of the package `deb` (extracted at `root`) that its own fields do not cover,
    as readable lines, and every need checked (for the log). `siblings`: name -> .deb of the
    packages made with it; one that `deb` depends on brings its own Recommends too (apt
    installs the Recommends of what it installs), so sextant-dev's libraries, which run
    python3 as sextant's programs do, are covered by sextant's Recommends."""
    declared = {field: package_names(deb_field(deb, field))
                for field in ("Depends", "Recommends", "Suggests")}
    for name, sibling in (siblings or {}).items():
        if name in declared["Depends"] and sibling != deb:
            declared["Recommends"] |= package_names(deb_field(sibling, "Recommends"))
    covered = {"Depends": installed.closure(declared["Depends"])}
    covered["Recommends"] = covered["Depends"] | installed.closure(declared["Recommends"])
    covered["Suggests"] = covered["Recommends"] | installed.closure(declared["Suggests"])
    needs, unmet = needs_of(root)
    owners = owning_packages({n.path for n in needs})
    for need in needs:
        need.owners = owners[need.path]
        if not need.owners:
            unmet.append(f"{need.file}: {need.what} ({need.path}): no Debian package holds it")
            continue
        names = set().union(*({o} | installed.provides.get(o, set()) for o in need.owners))
        if names & installed.essential or names & covered[need.field]:
            continue
        unmet.append(f"{need.file}: {need.what} ({need.path}) is in {sorted(need.owners)}, "
                     f"which its {need.field} do not cover")
    return unmet, needs
