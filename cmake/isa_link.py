#!/usr/bin/python3
"""The link step of a program that carries more than one ISA path (cmake/isa_paths.cmake).

CMake runs this as the program's link launcher (RULE_LAUNCH_LINK) with the compiler's link command after
"--". A path's *core* is the whole program for one ISA: the program's objects and every static archive on
its line, linked into one relocatable object (ld -r) whose defined symbols and COMDAT groups are renamed
"<symbol>.isa_<path>" (a clone suffix: nm -C, gdb and perf show "f() [clone .isa_avx2]"; "main" becomes
"iiwa_isa_<path>_main") and whose static constructors
(.init_array) move to the section "iiwa_init_<path>", so that nothing of it runs unless the dispatcher
(apps/shell/src/isa_dispatch.cpp) chooses it. The C and C++ runtimes, shared libraries and the archives
named with --outside (the dispatcher, the allocator wrap) stay outside every core, once.

  isa_link.py core --path P [--outside LIB]... -- <link command>
      writes the core of path P at the command's -o output (a relocatable object)
  isa_link.py program --path P --core Q=FILE [--core ...] --work DIR [--outside LIB]... -- <link command>
      writes DIR/<program>.<P>.o from the command's inputs, then links the program from that core, the
      given cores of the other paths and everything outside
"""
import argparse
import os
import re
import shlex
import subprocess
import sys

# Sections a core must not carry: they would run (or be sorted) outside the dispatcher's control.
FORBIDDEN_SECTIONS = (".ctors", ".dtors", ".preinit_array", ".fini_array")


def fail(message):
    sys.stderr.write(f"isa_link: {message}\n")
    sys.exit(1)


def run(command):
    result = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if result.returncode != 0:
        fail(f"{shlex.join(command)} failed ({result.returncode}):\n{result.stderr}")
    return result.stdout


def is_input(token):
    return not token.startswith("-") and (token.endswith(".o") or token.endswith(".a"))


def split_link_command(command, outside):
    """(compiler, output, core inputs, the command without -o and the core inputs, index of the first one)."""
    if "-o" not in command:
        fail(f"no -o in the link command: {shlex.join(command)}")
    i = command.index("-o")
    output = command[i + 1]
    rest = command[:i] + command[i + 2:]
    core_inputs, others, first = [], [], None
    for token in rest:
        if is_input(token) and os.path.basename(token) not in outside:
            if first is None:
                first = len(others)
            core_inputs.append(token)
        else:
            others.append(token)
    if not core_inputs:
        fail(f"no object or archive to build a core from in: {shlex.join(command)}")
    return command[0], output, core_inputs, others, first


def defined_globals(obj):
    names = []
    for line in run(["nm", "-P", "--defined-only", obj]).splitlines():
        fields = line.split()
        if len(fields) >= 2 and (fields[1].isupper() or fields[1] in ("u", "i")):
            names.append(fields[0])
    return names


def group_signatures(obj):
    """The COMDAT groups' signatures: the final link keeps one group per signature, so every core's own."""
    names = []
    for line in run(["readelf", "-W", "-g", obj]).splitlines():
        match = re.match(r"COMDAT group section \[\s*\d+\] `[^']*' \[(.+)\] contains", line)
        if match:
            names.append(match.group(1))
    return names


def check_sections(obj):
    names = set()
    for line in run(["readelf", "-W", "-S", obj]).splitlines():
        fields = line.replace("[ ", "[").split()
        if len(fields) > 1 and fields[0].startswith("["):
            names.add(fields[1])
    bad = sorted(n for n in names if n in FORBIDDEN_SECTIONS or n.startswith(".init_array."))
    if bad:
        fail(f"{obj}: sections {', '.join(bad)} would run outside the ISA dispatcher; the code that emits them "
             "(destructor attributes, constructor priorities) cannot be part of an ISA path")


def build_core(compiler, inputs, path, out):
    objects = [t for t in inputs if t.endswith(".o")]
    archives = [t for t in inputs if t.endswith(".a")]
    raw = out + ".raw"
    # -u main: a main that lives in an archive (Google Benchmark's benchmark_main) is pulled in as crt1.o
    # would pull it in a normal link.
    run([compiler, "-r", "-nostdlib", "-Wl,-u,main", "-o", raw, *objects, "-Wl,--start-group", *archives,
         "-Wl,--end-group"])
    names = defined_globals(raw)
    if "main" not in names:
        fail(f"{out}: no main in the program's objects and archives")
    check_sections(raw)
    mapping = raw + ".syms"
    with open(mapping, "w") as f:
        for name in dict.fromkeys(names + group_signatures(raw)):
            new = f"iiwa_isa_{path}_main" if name == "main" else f"{name}.isa_{path}"
            f.write(f"{name} {new}\n")
    run(["objcopy", f"--redefine-syms={mapping}", f"--rename-section=.init_array=iiwa_init_{path}", raw, out])
    os.remove(raw)
    os.remove(mapping)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("mode", choices=("core", "program"))
    parser.add_argument("--path", required=True)
    parser.add_argument("--core", action="append", default=[], metavar="PATH=FILE")
    parser.add_argument("--work")
    parser.add_argument("--outside", action="append", default=[])
    if "--" not in sys.argv:
        fail("no link command: usage is isa_link.py MODE OPTIONS -- <link command>")
    split = sys.argv.index("--")
    args = parser.parse_args(sys.argv[1:split])
    command = sys.argv[split + 1:]
    if not command:
        fail("no link command after --")
    compiler, output, inputs, others, first = split_link_command(command, set(args.outside))
    if args.mode == "core":
        build_core(compiler, inputs, args.path, output)
        return
    if not args.work:
        fail("program mode needs --work DIR")
    os.makedirs(args.work, exist_ok=True)
    own = os.path.join(args.work, f"{os.path.basename(output)}.{args.path}.o")
    build_core(compiler, inputs, args.path, own)
    cores = [own]
    for spec in args.core:
        path, _, file = spec.partition("=")
        if not os.path.isfile(file):
            fail(f"the {path} core {file} does not exist (the {path} sub-build did not run)")
        cores.append(file)
    final = others[:first] + cores + others[first:] + ["-o", output]
    run(final)


if __name__ == "__main__":
    main()
