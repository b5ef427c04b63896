#!/usr/bin/env python3
"""Writes a help2man include file for `sextant`: the static sections of FILE.h2m.in followed by
a COMMANDS section with every sub-command's own `--help` (nested ones too: `security init`),
found by walking the "Subcommands:" lists the program prints, so that the manual page is made
from the program at build time and lists whatever commands it has.

usage: man_commands.py PROGRAM STATIC.h2m OUT.h2m
"""
import re
import subprocess
import sys
import textwrap

WIDTH = 78  # columns of the manual's preformatted text (man's default page is 80)


def help_of(program, words):
    result = subprocess.run([program, *words, "--help"], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, timeout=60)
    if result.returncode != 0:
        sys.exit(f"man_commands: {program} {' '.join(words)} --help exited "
                 f"{result.returncode}:\n{result.stdout}")
    return result.stdout


def subcommands(text):
    """The names listed under "Subcommands:" in a CLI11 help text."""
    names, inside = [], False
    for line in text.splitlines():
        if line.strip() == "Subcommands:":
            inside = True
        elif inside and re.match(r"^  \S", line):
            names.append(line.split()[0])
        elif inside and line.strip() and not line.startswith(" " * 4):
            inside = False
    return names


def wrapped(line):
    """A help line folded to WIDTH columns, its continuation under the description column."""
    if len(line) <= WIDTH:
        return [line]
    m = re.match(r"^(\s+\S.*?\s{2,})(\S.*)$", line)  # an option's column, then its description
    if m and len(m.group(1)) <= WIDTH // 2:
        head, text = m.group(1), m.group(2)
    else:
        indent = len(line) - len(line.lstrip())
        head, text = line[:indent], line[indent:]
    lines = textwrap.wrap(text, WIDTH - len(head), break_on_hyphens=False,
                          break_long_words=False)
    return [head + lines[0]] + [" " * len(head) + rest for rest in lines[1:]]


def roff(text):
    """Preformatted text as roff: backslashes and minus signs escaped, no line taken as a
    request."""
    out = []
    for line in text.splitlines():
        for part in wrapped(line.rstrip()):
            part = part.replace("\\", "\\e").replace("-", "\\-")
            out.append("\\&" + part if part.startswith((".", "'")) else part)
    return "\n".join(out)


def main(program, static, out):
    name = program.rsplit("/", 1)[-1]
    sections = [f"[COMMANDS]\nEach command's options, as `{name} COMMAND \\-\\-help` prints them."]
    todo = [[c] for c in subcommands(help_of(program, []))]
    if not todo:
        sys.exit(f"man_commands: {program} --help lists no sub-commands")
    while todo:
        words = todo.pop(0)
        text = help_of(program, words)
        sections.append(f'.SS "{name} {" ".join(words)}"\n.nf\n{roff(text)}\n.fi')
        todo = [words + [c] for c in subcommands(text)] + todo
    with open(static) as f:
        head = f.read()
    with open(out, "w") as f:
        f.write(head.rstrip("\n") + "\n\n" + "\n".join(sections) + "\n")


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    main(*sys.argv[1:])
