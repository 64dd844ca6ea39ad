#!/usr/bin/env python3
"""Checks that the baseline copy of the program never runs a wider copy's code.

Each copy (app/isa.h) is compiled in a namespace of its own, so its own
functions cannot collide; what can is an inline function of std or glm that
a wide copy compiled out of line under the same name as the baseline's. The
linker keeps one of them. The check, over the binary and the libraries it
was linked from:
  - a weak symbol outside the copies' namespaces that a wide copy and the
    baseline both define: the binary's copy must use no VEX or EVEX
    instruction (no v-prefixed mnemonic, no ymm, zmm or mask register);
  - one that only a wide copy defines is called only by that copy's code,
    unless a shared library can reach it: it must not be in the binary's
    dynamic symbol table.
Usage: isa_symbols.py BINARY LIBDIR ISA...   (LIBDIR holds librtcore*.a etc.)
"""
import os
import re
import subprocess
import sys


def weak_symbols(archive):
    """Mangled names of the weak text symbols an archive defines."""
    out = subprocess.run(["nm", "--defined-only", archive], check=True, capture_output=True, text=True).stdout
    names = set()
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[1] in ("W", "V"):
            names.add(parts[2])
    return names


def main():
    binary, libdir, isas = sys.argv[1], sys.argv[2], sys.argv[3:]
    libs = ["rtmain", "rtapp", "rtcore"]
    base = set()
    for lib in libs:
        base |= weak_symbols(os.path.join(libdir, "lib%s.a" % lib))
    wide = set()
    for isa in isas:
        for lib in libs:
            for name in weak_symbols(os.path.join(libdir, "lib%s_%s.a" % (lib, isa))):
                if "rt_%s" % isa not in name:  # namespaced names (mangled as ...rt_avx2...) are the copy's own
                    wide.add(name)
    dynamic = set()
    out = subprocess.run(["nm", "-D", "--defined-only", binary], check=True, capture_output=True, text=True).stdout
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 3:
            dynamic.add(parts[2])

    shared = wide & base
    # The binary's instructions, function by function.
    dis = subprocess.run(["objdump", "-d", "--no-show-raw-insn", binary], check=True, capture_output=True,
                         text=True).stdout
    func = None
    wide_code = {}
    head = re.compile(r"^[0-9a-f]+ <(.+)>:$")
    vex = re.compile(r"^\s+[0-9a-f]+:\s+(v\w+|\S+.*%[yz]mm\d|\S+.*%k[0-7])")
    for line in dis.splitlines():
        m = head.match(line)
        if m:
            func = m.group(1) if m.group(1) in shared else None
            continue
        if func and vex.match(line):
            wide_code.setdefault(func, line.strip())

    failures = []
    for name in sorted(wide_code):
        failures.append("%s: the binary keeps a wide copy (%s)" % (name, wide_code[name]))
    for name in sorted((wide - base) & dynamic):
        failures.append("%s: defined only by a wide copy, and exported to shared libraries" % name)
    print("isa_symbols: %d weak symbols outside the copies' namespaces in %s; %d also in the baseline, "
          "%d of them kept wide; %d wide-only exported" % (len(wide), ", ".join(isas), len(shared), len(wide_code),
                                                          len((wide - base) & dynamic)))
    for f in failures:
        print("  " + subprocess.run(["c++filt", f.split(":")[0]], capture_output=True, text=True).stdout.strip() +
              ": " + f.split(": ", 1)[1])
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
