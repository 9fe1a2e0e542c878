#!/usr/bin/python3
"""Link hygiene of the flight executables: what ends up in edgeflow_service, controller_service
and hw_bridge.

    cmake/check_links.py BUILD_DIR     (a configured and built tree, Ninja or Makefiles)

For each executable three independent views are checked, because each alone can miss something
(the linker drops unused static members and, with --as-needed, unused shared libraries):
  - the link line CMake generated (build.ninja, or CMakeFiles/<exe>.dir/link.txt);
  - the shared libraries it needs at run time (readelf -d, NEEDED);
  - the project code linked into it (nm, namespaces of the defined symbols).
Forbidden everywhere: OpenCV, the ground-station libraries (plot, introspection, offline,
baselines, mcap) and another service's code. PNG is forbidden in edgeflow_service and
controller_service; hw_bridge reads image files and may use it.
Exits 1 listing every finding. Only the Python standard library, readelf and nm are used.
"""

import os
import re
import subprocess
import sys

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
from check_layers import report  # noqa: E402  (beside this script)

GROUND_LIBS = ["ef_plot", "ef_introspection", "ef_offline", "ef_baselines", "ef_mcap"]
GROUND = ["plot", "introspection", "offline", "baselines", "mcap"]
# Namespaces of each service's own libraries: no service carries another one's code.
OWN = {
    "edgeflow_service": ["edgeflow", "edgeflow_node"],
    "controller_service": ["controller", "controller_node"],
    "hw_bridge": ["hw_bridge", "sim", "dataset", "v4l2"],
}


def others(exe):
    return [ns for other, spaces in OWN.items() if other != exe for ns in spaces]


RULES = {
    # executable: (forbidden link-line / NEEDED substrings, forbidden edgeflight:: namespaces)
    "edgeflow_service": (["opencv", "png"] + GROUND_LIBS, GROUND + others("edgeflow_service")),
    "controller_service": (["opencv", "png"] + GROUND_LIBS, GROUND + others("controller_service")),
    "hw_bridge": (["opencv"] + GROUND_LIBS, GROUND + others("hw_bridge")),
}


def link_line(build, exe):
    ninja = os.path.join(build, "build.ninja")
    if os.path.exists(ninja):
        with open(ninja, encoding="utf-8") as f:
            text = f.read()
        m = re.search(r"^build bin/%s: .*?\n((?:  .*\n)+)" % re.escape(exe), text, re.M)
        if m:
            libs = re.search(r"^\s*LINK_LIBRARIES = (.*)$", m.group(1), re.M)
            return libs.group(1) if libs else ""
    for d, _, files in os.walk(build):
        if d.endswith(os.path.join("CMakeFiles", exe + ".dir")) and "link.txt" in files:
            with open(os.path.join(d, "link.txt"), encoding="utf-8") as f:
                return f.read()
    return None


def tool(argv):
    try:
        return subprocess.run(argv, check=True, capture_output=True, text=True).stdout
    except (OSError, subprocess.CalledProcessError) as e:
        return "ERROR " + str(e)


def main(argv):
    if len(argv) != 2:
        print(__doc__.strip().splitlines()[3].strip())
        return 2
    build = os.path.abspath(argv[1])
    problems = []
    for exe, (patterns, namespaces) in RULES.items():
        path = os.path.join(build, "bin", exe)
        if not os.path.exists(path):
            problems.append("%s: not built (%s)" % (exe, path))
            continue
        line = link_line(build, exe)
        if line is None:
            problems.append("%s: no link line found in %s" % (exe, build))
            line = ""
        linked = [os.path.basename(t) for t in line.split() if not t.startswith("-") or t.startswith("-l")]
        needed = re.findall(r"\(NEEDED\)\s+Shared library: \[([^\]]+)\]", tool(["readelf", "-d", path]))
        symbols = tool(["nm", "-C", "--defined-only", path])
        if symbols.startswith("ERROR"):
            problems.append("%s: nm failed: %s" % (exe, symbols))
        spaces = sorted(set(re.findall(r"edgeflight::([a-z_]+)::", symbols)))
        print("== %s" % exe)
        print("  links:  %s" % " ".join(linked))
        print("  needs:  %s" % " ".join(needed))
        print("  code:   edgeflight::{%s}" % ", ".join(spaces))
        for p in patterns:
            bad = [t for t in linked if p in t]
            if bad:
                problems.append("%s: link line has %s (%s)" % (exe, p, " ".join(bad)))
            bad = [t for t in needed if p in t]
            if bad:
                problems.append("%s: needs %s at run time (%s)" % (exe, p, " ".join(bad)))
        for ns in namespaces:
            if ns in spaces:
                problems.append("%s: contains code of edgeflight::%s" % (exe, ns))
        if re.search(r"^\S+ \S (cv::|_ZN2cv)", symbols, re.M):
            problems.append("%s: contains OpenCV code (cv::)" % exe)
    return report(problems, "link hygiene problem", "link hygiene OK")


if __name__ == "__main__":
    sys.exit(main(sys.argv))
