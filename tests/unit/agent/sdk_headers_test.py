#!/usr/bin/env python3
"""The public headers of the agent SDK (agent_main.h, controller.h) include no DDS header.

A law program, in C++ or through the Python module, compiles against Sextant alone: the agent's
DDS node, its transport and every generated topic type stay inside the agent library. This
asks the compiler which files a translation unit including both headers reads (-M, with the
include directories the library gives its users) and fails naming any Fast DDS, Fast CDR,
generated topic (sextant/msg) or sextant/dds header among them.
"""
import argparse
import subprocess
import sys
import tempfile

FORBIDDEN = ("/fastdds/", "/fastrtps/", "/fastcdr/", "/sextant/msg/", "/sextant/dds/")


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--compiler", required=True)
    parser.add_argument("--include-dirs", required=True,
                        help="';'-separated include directories of sextant::agent's users")
    args = parser.parse_args()
    includes = [f"-I{d}" for d in args.include_dirs.split(";") if d]
    with tempfile.NamedTemporaryFile("w", suffix=".cpp") as source:
        source.write("#include <sextant/agent/agent_main.h>\n"
                     "#include <sextant/agent/controller.h>\n")
        source.flush()
        result = subprocess.run([args.compiler, "-std=c++17", "-M", *includes, source.name],
                                capture_output=True, text=True)
    if result.returncode != 0:
        print("the SDK headers do not compile with their users' include directories alone:\n"
              + result.stderr, file=sys.stderr)
        return 1
    files = result.stdout.replace("\\\n", " ").split()[1:]
    sdk = [f for f in files if "/sextant/agent/" in f]
    if len(sdk) < 2:
        print(f"the SDK headers were not read (files: {files})", file=sys.stderr)
        return 1
    dds = [f for f in files if any(part in f for part in FORBIDDEN)]
    if dds:
        print("the agent SDK's public headers include DDS headers:\n  " + "\n  ".join(dds),
              file=sys.stderr)
        return 1
    print(f"agent_main.h and controller.h read {len(files)} files, none of DDS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
