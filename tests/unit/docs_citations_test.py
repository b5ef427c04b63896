#!/usr/bin/env python3
"""The project's files cite only what is in the repository: no design or style file beside the
checkout, nothing of the folder next to it, and every doc that a file names under docs/ (and every
NAME.md that a doc links) exists.

usage: docs_citations_test.py SOURCE_DIR
"""
import os
import re
import sys

# Built from pieces so that this file does not name them itself.
OUTSIDE = re.compile("|".join([r"DESIGN" + r"\.md", r"STYLE" + r"\.md", r"\.\./" + "shared"]))
DOC = re.compile(r"docs/([A-Za-z0-9_-]+)\.md")
LINK = re.compile(r"\]\(([A-Za-z0-9_-]+)\.md(?:#[^)]*)?\)")
TEXT = (".cpp", ".h", ".hpp", ".py", ".md", ".txt", ".xml", ".yaml", ".yml", ".sh", ".cmake",
        ".in", ".idl", ".json")
SKIP = {".git", "node_modules"}


def main():
    root = os.path.realpath(sys.argv[1])
    problems, scanned = [], 0
    for directory, folders, files in os.walk(root):
        folders[:] = [f for f in folders if f not in SKIP and not f.startswith("build")]
        for name in files:
            path = os.path.join(directory, name)
            if not name.endswith(TEXT) and name not in ("run", "CMakeLists.txt"):
                continue
            try:
                with open(path, encoding="utf-8") as f:
                    text = f.read()
            except (UnicodeDecodeError, OSError):
                continue
            scanned += 1
            where = os.path.relpath(path, root)
            for number, line in enumerate(text.splitlines(), 1):
                if OUTSIDE.search(line):
                    problems.append(f"{where}:{number}: cites a file outside the repository: "
                                    f"{line.strip()}")
                for doc in DOC.findall(line):
                    if not os.path.exists(os.path.join(root, "docs", doc + ".md")):
                        problems.append(f"{where}:{number}: docs/{doc}.md does not exist")
                if where.startswith("docs" + os.sep) or name == "README.md":
                    base = os.path.dirname(path)
                    for doc in LINK.findall(line):
                        if not os.path.exists(os.path.join(base, doc + ".md")):
                            problems.append(f"{where}:{number}: links {doc}.md, which does not "
                                            "exist")
    if scanned < 100:
        problems.append(f"only {scanned} files scanned under {root}")
    if problems:
        print("\n".join(problems), file=sys.stderr)
        return 1
    print(f"{scanned} files: every citation is of the repository's own files")
    return 0


if __name__ == "__main__":
    sys.exit(main())
