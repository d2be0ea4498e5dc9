#!/usr/bin/env python3
"""The layering rule of docs/architecture.md, checked (make check-layers).

C: every object file of the library is read with ``nm``: a symbol it uses
from another file is a dependency on that file.  A file may depend only on
files of its own layer or of a lower one (libdisph/src/<layer>/), and the
files must not depend on each other in a circle.  The includes are checked
too: ``#include "<layer>/..."`` only of the same or a lower layer.

Python: every ``import`` in python/disph (module level or inside a function:
a lazy import is a dependency all the same) is a dependency on the module it
names.  A module may import only its own layer or a lower one, and no
modules may import each other in a circle.

Also reported, and checked: no C function in libdisph/src longer than
--max-c-lines (150) and no Python module longer than --max-py-lines (800).

Usage: check_layers.py [--obj build/obj] [--nm nm]; exit 1 on any violation.
"""
import argparse
import ast
import collections
import glob
import os
import re
import subprocess
import sys

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir))

# ---- the layers, lowest first (docs/architecture.md) -----------------------
C_LAYERS = ["core", "eos", "neighbours", "schemes", "passes", "parallel", "integrators", "api"]

# Python: module (dotted, under disph) -> layer; a package name covers its
# submodules.  The longest matching prefix wins.
PY_LAYERS = ["base", "runs", "exact", "scenes", "analysis", "suites", "top"]
PY_MODULES = {
    "disph._ffi": "base", "disph._optional": "base", "disph.errors": "base",
    "disph.tables": "base", "disph.arrays": "base", "disph.core": "base",
    "disph.kernels": "base", "disph.formulation": "base",
    "disph.scene": "runs", "disph.snapshot": "runs", "disph.simulation": "runs",
    "disph.runfiles": "runs",
    "disph.exact": "exact",
    "disph.scenes": "scenes",
    "disph.analysis": "analysis",
    "disph.report": "suites", "disph.stability": "suites",
    "disph.mpi": "top", "disph.cli": "top", "disph.__main__": "top", "disph": "top",
}


def find_cycle(graph):
    """One circle of the directed graph {node: set(nodes)}, or None."""
    colour = {}
    stack = []

    def visit(v):
        colour[v] = 1
        stack.append(v)
        for w in sorted(graph.get(v, ())):
            if colour.get(w) == 1:
                return stack[stack.index(w):] + [w]
            if not colour.get(w):
                c = visit(w)
                if c:
                    return c
        stack.pop()
        colour[v] = 2
        return None

    for v in sorted(graph):
        if not colour.get(v):
            c = visit(v)
            if c:
                return c
    return None


# ---- C ---------------------------------------------------------------------
def c_sources():
    return sorted(glob.glob(os.path.join(ROOT, "libdisph", "src", "*", "*.[ch]")))


def c_layer_of(path):
    return os.path.relpath(path, os.path.join(ROOT, "libdisph", "src")).split(os.sep)[0]


def check_c(obj_dir, nm, errors):
    srcs = [p for p in c_sources() if p.endswith(".c")]
    unit = {os.path.splitext(os.path.basename(p))[0]: c_layer_of(p) for p in srcs}
    for p in c_sources():
        lay = c_layer_of(p)
        if lay not in C_LAYERS:
            errors.append("C: %s is in folder %r, which is not a layer (add it to "
                          "tests/check_layers.py and docs/architecture.md)" % (rel(p), lay))
            continue
        with open(p) as f:
            for n, line in enumerate(f, 1):
                m = re.match(r'\s*#\s*include\s+"([a-z_]+)/', line)
                if m and m.group(1) in C_LAYERS and \
                        C_LAYERS.index(m.group(1)) > C_LAYERS.index(lay):
                    errors.append("C: %s:%d (%s) includes %s, a higher layer" %
                                  (rel(p), n, lay, line.split('"')[1]))
    defined, used = {}, collections.defaultdict(set)
    for u in unit:
        obj = os.path.join(obj_dir, u + ".o")
        if not os.path.exists(obj):
            errors.append("C: %s missing (build the library first: make lib)" % rel(obj))
            continue
        out = subprocess.run([nm, obj], capture_output=True, text=True, check=True).stdout
        for line in out.splitlines():
            parts = line.split()
            if len(parts) == 3 and parts[1] in "TDBRCV":
                defined[parts[2]] = u
            elif len(parts) == 2 and parts[0] == "U":
                used[u].add(parts[1])
    graph = collections.defaultdict(set)
    for u, syms in sorted(used.items()):
        for s in sorted(syms):
            v = defined.get(s)
            if v is None or v == u:
                continue
            graph[u].add(v)
            lu, lv = unit[u], unit[v]
            if lu in C_LAYERS and lv in C_LAYERS and C_LAYERS.index(lv) > C_LAYERS.index(lu):
                errors.append("C: %s (%s) uses %s from %s (%s), a higher layer" %
                              (u, lu, s, v, lv))
    cyc = find_cycle(graph)
    if cyc:
        errors.append("C: the files depend on each other in a circle: " + " -> ".join(cyc))
    return graph


def c_functions(path):
    """(lines, name, first line) of each function defined at file scope."""
    text = open(path).read()
    # blank out comments and literals, keeping the line structure
    text = re.sub(r"/\*.*?\*/", lambda m: re.sub(r"[^\n]", " ", m.group(0)), text, flags=re.S)
    text = re.sub(r"//[^\n]*", "", text)
    text = re.sub(r'"(\\.|[^"\\\n])*"', '""', text)
    text = re.sub(r"'(\\.|[^'\\\n])*'", "''", text)
    out, depth, start, head = [], 0, None, ""
    for n, line in enumerate(text.split("\n"), 1):
        s = line.strip()
        if depth == 0:
            if s.startswith("#") or not s:
                head = "" if not s else head
            elif "{" not in s:
                head = (head + " " + s) if not s.endswith(";") else ""
        for ch in line:
            if ch == "{":
                if depth == 0:
                    sig = (head + " " + line.split("{")[0]).strip()
                    m = re.search(r"(\w+)\s*\([^;]*\)\s*$", sig)
                    kw = re.match(r"(typedef|struct|enum|union)\b", sig)
                    if m and not kw and "=" not in sig.split("(")[0]:
                        start, name = n, m.group(1)
                    head = ""
                depth += 1
            elif ch == "}":
                depth -= 1
                if depth == 0 and start is not None:
                    out.append((n - start + 1, name, start))
                    start = None
        if depth == 0 and s.endswith("}"):
            head = ""
    return out


def check_c_lengths(limit, errors):
    rows = []
    for p in c_sources():
        if p.endswith(".c"):
            rows += [(ln, name, rel(p), first) for ln, name, first in c_functions(p)]
    rows.sort(reverse=True)
    for ln, name, p, first in rows:
        if ln > limit:
            errors.append("C: %s (%s:%d) is %d lines, over %d" % (name, p, first, ln, limit))
    return rows


# ---- Python ----------------------------------------------------------------
def py_modules():
    base = os.path.join(ROOT, "python")
    mods = {}
    for p in sorted(glob.glob(os.path.join(base, "disph", "**", "*.py"), recursive=True)):
        parts = os.path.relpath(p, base)[:-3].split(os.sep)
        is_pkg = parts[-1] == "__init__"
        if is_pkg:
            parts = parts[:-1]
        mods[".".join(parts)] = (p, is_pkg)
    return mods


def py_layer_of(mod):
    best = None
    for prefix, lay in PY_MODULES.items():
        # "disph" names the package's own __init__ only
        if mod == prefix or (prefix != "disph" and mod.startswith(prefix + ".")):
            if best is None or len(prefix) > len(best[0]):
                best = (prefix, lay)
    return best[1] if best else None


def py_imports(mod, path, is_pkg, known):
    """The modules of the package that ``mod`` imports (anywhere in it)."""
    tree = ast.parse(open(path).read(), path)
    pkg = mod if is_pkg else mod.rsplit(".", 1)[0]
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg.split(".")
                base = base[:len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            # "from P import m" depends on the submodule P.m when there is
            # one, on P (its __init__) for any other name
            names = [target + "." + a.name if target + "." + a.name in known else target
                     for a in node.names]
        else:
            continue
        for name in names:
            # the longest known module the name denotes
            parts = name.split(".")
            while parts and ".".join(parts) not in known:
                parts.pop()
            if parts:
                t = ".".join(parts)
                if t != mod:
                    out.add(t)
    return out


def check_py(errors):
    mods = py_modules()
    graph = {}
    for mod, (path, is_pkg) in mods.items():
        lay = py_layer_of(mod)
        if lay is None:
            errors.append("Python: %s has no layer (add it to PY_MODULES in "
                          "tests/check_layers.py and docs/architecture.md)" % mod)
            continue
        deps = py_imports(mod, path, is_pkg, mods)
        # a package's __init__ may import its own submodules, and a submodule
        # is always loaded after its package's __init__: neither is a circle
        graph[mod] = {d for d in deps if not d.startswith(mod + ".") and
                      not mod.startswith(d + ".")}
        for d in sorted(deps):
            ld = py_layer_of(d)
            if ld and PY_LAYERS.index(ld) > PY_LAYERS.index(lay):
                errors.append("Python: %s (%s) imports %s (%s), a higher layer" %
                              (mod, lay, d, ld))
    cyc = find_cycle(graph)
    if cyc:
        errors.append("Python: modules import each other in a circle: " + " -> ".join(cyc))
    return graph


def check_py_lengths(limit, errors):
    rows = []
    for mod, (path, _) in py_modules().items():
        with open(path) as f:
            rows.append((sum(1 for _ in f), mod))
    rows.sort(reverse=True)
    for ln, mod in rows:
        if ln > limit:
            errors.append("Python: %s is %d lines, over %d" % (mod, ln, limit))
    return rows


def rel(p):
    return os.path.relpath(p, ROOT)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--obj", default=os.path.join(ROOT, "build", "obj"))
    ap.add_argument("--nm", default=os.environ.get("NM", "nm"))
    ap.add_argument("--max-c-lines", type=int, default=150)
    ap.add_argument("--max-py-lines", type=int, default=800)
    ap.add_argument("--top", type=int, default=5, help="longest functions / modules to list")
    a = ap.parse_args(argv)
    errors = []
    check_c(a.obj, a.nm, errors)
    crows = check_c_lengths(a.max_c_lines, errors)
    check_py(errors)
    prows = check_py_lengths(a.max_py_lines, errors)
    print("check_layers: longest C functions: " +
          ", ".join("%s %d" % (name, ln) for ln, name, _, _ in crows[:a.top]))
    print("check_layers: longest Python modules: " +
          ", ".join("%s %d" % (mod, ln) for ln, mod in prows[:a.top]))
    for e in errors:
        print(e)
    print("check_layers: %s" % ("%d violations" % len(errors) if errors else
                                "layers, circles and sizes ok"))
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
