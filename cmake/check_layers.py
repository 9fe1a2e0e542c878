#!/usr/bin/python3
"""Layering check of the EdgeFlight tree: which folder/library depends on which, and whether any
arrow points upward.

    cmake/check_layers.py [REPO_ROOT]      (default: the repository this script is in)
    cmake/check_layers.py --self-test      (the check finds planted violations in a scratch tree)

Reads every CMakeLists.txt (targets and their DEPS / PUBLIC_DEPS / target_link_libraries) and the
#include lines of every C++ file, prints both graphs with each component's layer, and exits 1
listing every violation:
  - an arrow to a higher layer (for example a service including or linking ground_station code);
  - a service (hw_bridge, edgeflow_service, controller_service) including or linking another
    service's code: what two services share belongs in services/.
Test code (tests/, and any test/ or bench/ folder, ef_test / ef_benchmark targets) may use
anything and is shown but never checked. Only the Python standard library is used.
"""

import os
import re
import sys
import tempfile
from collections import defaultdict

# Lower number = lower layer. idl and services/* form the bottom, ground_station the top.
SERVICES = ("hw_bridge", "edgeflow_service", "controller_service")
LAYER_NAMES = {0: "idl", 1: "services", 2: "service", 3: "ground_station", 9: "tests"}
TEST_LAYER = 9
SKIP_DIRS = {".git", "build", "node_modules", "out"}
CXX_EXT = (".cpp", ".hpp", ".h", ".cc", ".cxx")


def component(rel):
    """Component and layer of a repository-relative path."""
    parts = rel.replace(os.sep, "/").split("/")
    if parts[0] == "tests" or "test" in parts[:-1] or "bench" in parts[:-1]:
        return "tests", TEST_LAYER
    if parts[0] == "idl":
        return "idl", 0
    if parts[0] == "services" and len(parts) > 2:
        return "services/" + parts[1], 1
    if parts[0] in SERVICES:
        return parts[0], 2
    if parts[0] == "ground_station" and len(parts) > 2:
        return "ground_station/" + parts[1], 3
    return None, None


def walk(root):
    for d, dirs, files in os.walk(root):
        dirs[:] = sorted(x for x in dirs if x not in SKIP_DIRS and not x.startswith("build"))
        for f in sorted(files):
            yield os.path.relpath(os.path.join(d, f), root)


# ---- CMake -----------------------------------------------------------------------------------

def cmake_commands(text):
    """(command, [args]) of a CMakeLists.txt; comments removed, arguments split on blanks."""
    text = re.sub(r"#[^\n]*", "", text)
    for m in re.finditer(r"\b([A-Za-z_][A-Za-z0-9_]*)\s*\(", text):
        depth, i = 1, m.end()
        while i < len(text) and depth:
            depth += {"(": 1, ")": -1}.get(text[i], 0)
            i += 1
        yield m.group(1).lower(), text[m.end():i - 1].split()


TARGET_COMMANDS = {"ef_library", "ef_executable", "ef_test", "ef_benchmark", "ef_idl_library",
                   "add_library", "add_executable"}
KEYWORDS = {"SOURCES", "DEPS", "PUBLIC_DEPS", "INCLUDE", "LABELS", "TIMEOUT", "ENV", "RUNS",
            "DEFINITIONS", "DATASET", "TEST_ONLY", "STATIC", "SHARED", "INTERFACE", "PUBLIC", "PRIVATE"}


def read_targets(root):
    """target -> (folder, component, layer), and target -> set of linked names."""
    targets, links = {}, defaultdict(set)
    for rel in walk(root):
        if os.path.basename(rel) != "CMakeLists.txt":
            continue
        folder = os.path.dirname(rel)
        with open(os.path.join(root, rel), encoding="utf-8") as f:
            text = f.read()
        for cmd, args in cmake_commands(text):
            if cmd in TARGET_COMMANDS and args and not args[0].startswith("$"):
                name, section, sources = args[0], None, []
                for a in args[1:]:
                    if a in KEYWORDS:
                        section = a
                    elif section in ("DEPS", "PUBLIC_DEPS"):
                        links[name].add(a)
                    elif section == "SOURCES" or (cmd.startswith("add_") and section is None):
                        sources.append(a)
                if cmd in ("ef_test", "ef_benchmark") or "TEST_ONLY" in args:
                    comp, layer = "tests", TEST_LAYER
                else:
                    # A target is where its sources are (a test helper library in core/test/...).
                    src = next((s for s in sources if not s.startswith("$")), None)
                    comp, layer = component(os.path.join(folder, src) if src else os.path.join(folder, "x"))
                    if comp is None:
                        comp, layer = component(os.path.join(folder, "x"))
                targets[name] = (folder, comp, layer)
            elif cmd == "target_link_libraries" and args:
                for a in args[1:]:
                    if a not in KEYWORDS:
                        links[args[0]].add(a)
    return targets, links


# ---- includes --------------------------------------------------------------------------------

INCLUDE_RE = re.compile(r'^\s*#\s*include\s*[<"]([^>"]+)[>"]', re.M)


def include_owners(root):
    """'edgeflight/<lib>' and generated IDL header names -> component that provides them."""
    owners = {}
    for rel in walk(root):
        parts = rel.split("/")
        if "include" in parts:
            i = parts.index("include")
            if len(parts) > i + 2 and parts[i + 1] == "edgeflight":
                key = "edgeflight/" + parts[i + 2]
                owners.setdefault(key, component(rel))
        if parts[0] == "idl" and rel.endswith(".idl"):
            base = os.path.basename(rel)[:-4]
            for h in (base + ".h", base + "PubSubTypes.h"):
                owners[h] = ("idl", 0)
    return owners


def read_includes(root, owners):
    """[(file, file component, file layer, included path, owner component, owner layer)]."""
    out = []
    for rel in walk(root):
        if not rel.endswith(CXX_EXT):
            continue
        comp, layer = component(rel)
        if comp is None:
            continue
        with open(os.path.join(root, rel), encoding="utf-8", errors="replace") as f:
            text = f.read()
        for inc in INCLUDE_RE.findall(text):
            parts = inc.split("/")
            key = "/".join(parts[:2]) if parts[0] == "edgeflight" else inc
            if key in owners:
                oc, ol = owners[key]
                out.append((rel, comp, layer, inc, oc, ol))
            elif parts[0] == "edgeflight":
                out.append((rel, comp, layer, inc, "?", None))
    return out


# ---- checks ----------------------------------------------------------------------------------

def violation(src_comp, src_layer, dst_comp, dst_layer):
    if src_layer == TEST_LAYER or src_comp == dst_comp:
        return None
    if dst_layer is None:
        return "unknown project header (no include/edgeflight/<lib> folder provides it)"
    if dst_layer == TEST_LAYER:
        return "non-test code uses test code"
    if dst_layer > src_layer:
        return "upward (layer %d %s -> layer %d %s)" % (src_layer, LAYER_NAMES[src_layer], dst_layer,
                                                        LAYER_NAMES[dst_layer])
    if src_comp in SERVICES and dst_comp in SERVICES:
        return "one service uses another service (shared code belongs in services/)"
    return None


def main(argv):
    root = os.path.abspath(argv[1] if len(argv) > 1 else os.path.join(os.path.dirname(__file__), ".."))
    targets, links = read_targets(root)
    includes = read_includes(root, include_owners(root))
    problems = []

    print("== libraries and executables by layer (-> links to project targets)")
    for name, (folder, comp, layer) in sorted(targets.items(), key=lambda t: (t[1][2], t[1][1], t[0])):
        deps = sorted(d for d in links.get(name, ()) if d in targets)
        print("  %d %-15s %-28s %-30s -> %s" % (layer, LAYER_NAMES[layer], comp, name, " ".join(deps) or "-"))
        for d in deps:
            why = violation(comp, layer, targets[d][1], targets[d][2])
            if why:
                problems.append("link    %s (%s) -> %s (%s): %s" % (name, comp, d, targets[d][1], why))

    print("== include graph by folder (-> included components, number of #include lines)")
    edges = defaultdict(lambda: defaultdict(int))
    layer_of = {}
    for rel, comp, layer, inc, oc, ol in includes:
        layer_of[comp] = layer
        if oc != comp:
            edges[comp][oc] += 1
        why = violation(comp, layer, oc, ol)
        if why:
            problems.append("include %s (%s) -> \"%s\" (%s): %s" % (rel, comp, inc, oc, why))
    for comp in sorted(layer_of, key=lambda c: (layer_of[c], c)):
        out = ", ".join("%s %d" % (d, n) for d, n in sorted(edges[comp].items())) or "-"
        print("  %d %-15s %-28s -> %s" % (layer_of[comp], LAYER_NAMES[layer_of[comp]], comp, out))

    return report(problems, "layering violation", "layering OK: no upward arrow, no service uses another service")


def report(problems, what, ok):
    """Prints the findings (or ok); the exit status of a check: 1 if anything was found."""
    if problems:
        print("== %d %s(s):" % (len(problems), what))
        for p in problems:
            print("  " + p)
        return 1
    print("== " + ok)
    return 0


def self_test():
    """A scratch tree that is clean passes; planting an upward include, a service including
    another service and an upward link each makes the check fail and name the culprit."""
    def write(root, rel, text):
        os.makedirs(os.path.dirname(os.path.join(root, rel)), exist_ok=True)
        with open(os.path.join(root, rel), "w", encoding="utf-8") as f:
            f.write(text)

    def run(root):
        import contextlib
        import io
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            rc = main(["check_layers.py", root])
        return rc, out.getvalue()

    ok = True
    with tempfile.TemporaryDirectory() as root:
        write(root, "services/runtime/include/edgeflight/runtime/node.hpp", "#pragma once\n")
        write(root, "services/runtime/CMakeLists.txt", "ef_library(ef_runtime SOURCES src/node.cpp)\n")
        write(root, "edgeflow_service/node/include/edgeflight/edgeflow_node/n.hpp",
              '#include "edgeflight/runtime/node.hpp"\n')
        write(root, "edgeflow_service/node/CMakeLists.txt",
              "ef_library(ef_edgeflow_node SOURCES src/n.cpp PUBLIC_DEPS ef_runtime)\n")
        write(root, "controller_service/node/include/edgeflight/controller_node/c.hpp", "#pragma once\n")
        write(root, "ground_station/plot/include/edgeflight/plot/plot.hpp", "#pragma once\n")
        write(root, "ground_station/plot/CMakeLists.txt", "ef_library(ef_plot SOURCES src/plot.cpp)\n")
        write(root, "tests/t.cpp", '#include "edgeflight/plot/plot.hpp"\n')  # tests may use anything
        rc, out = run(root)
        if rc != 0:
            ok = False
            print("self-test: the clean scratch tree failed:\n" + out)
        planted = [
            ("edgeflow_service/node/src/n.cpp", '#include "edgeflight/plot/plot.hpp"\n', "upward"),
            ("edgeflow_service/node/src/m.cpp", '#include "edgeflight/controller_node/c.hpp"\n', "another service"),
            ("services/runtime/CMakeLists.txt",
             "ef_library(ef_runtime SOURCES src/node.cpp DEPS ef_edgeflow_node)\n", "ef_runtime (services/runtime) -> ef_edgeflow_node"),
        ]
        for rel, text, expect in planted:
            path = os.path.join(root, rel)
            before = open(path, encoding="utf-8").read() if os.path.exists(path) else None
            write(root, rel, text)
            rc, out = run(root)
            if rc != 1 or expect not in out:
                ok = False
                print("self-test: planted %s in %s was not reported:\n%s" % (expect, rel, out))
            if before is None:
                os.remove(path)
            else:
                write(root, rel, before)
    print("self-test %s" % ("passed" if ok else "FAILED"))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(self_test() if sys.argv[1:] == ["--self-test"] else main(sys.argv))
