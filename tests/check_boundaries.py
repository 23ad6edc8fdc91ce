#!/usr/bin/env python3
"""The libraries' public boundaries, checked on the sources.

- The client (client/), chute_files (io/chute_files/) and chute_scenejson
  (scenefile/chute_scenejson/) include no engine header ("chute/*.hpp"; the
  generated schema "chute/v1/*.pb.h" is not the engine) and no header of a
  library that pulls the engine in (chute_io, chute_scenefile, chute_server).
- A header whose opening comment says "Internal to <library>" is included
  only inside that library's folder and by the tests.
- The engine includes nothing of the project outside engine/, and the
  one-process engine (engine/chute/) nothing of the run shared among MPI
  ranks (engine/chute_mpi/), MPI's header included.
- The dispatcher, the run registry, the run, the RunMaker, the run loop and
  its measurements (server/chuted/) know no transport: neither they nor any
  server header they include, however indirectly, include ZeroMQ; only the
  transport and the run publisher do (links.hpp is the seam).
- The Python package's two rooms (python/chute): the analysis
  (chute.analysis.*) imports nothing of the client side (chute.client,
  chute.recording, the schema chute.v1, ZeroMQ, Protobuf), and the client
  side (every other module of chute but the joint, chute.plot) imports
  nothing of chute.analysis. Imports are read with Python's ast, relative
  ones resolved, `from chute import analysis` included.

Usage: check_boundaries.py SOURCE_DIR. Prints each violation as
file:line: what, and exits 1 if there is any.
"""
import ast
import pathlib
import re
import sys

INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"')
ENGINE_FREE = ["client", "io/chute_files", "scenefile/chute_scenejson"]
ENGINE_PULLING = ("chute_io/", "chute_scenefile/", "chuted/")
INTERNAL = re.compile(r"Internal to (\w+)")
SYSTEM_INCLUDE = re.compile(r'^\s*#\s*include\s+<([^>]+)>')
TRANSPORT_FREE = ["server/chuted/" + name for name in (
    "dispatcher.cpp", "run_registry.cpp", "run.cpp", "run_maker.cpp", "run_loop.cpp",
    "run_measurements.cpp")]
PYTHON_PACKAGE = "python/chute"
# The one module allowed in both rooms: chutectl plot's command line opens a
# recording (client side) and draws it (analysis).
PYTHON_JOINTS = {"chute.plot"}
# What the analysis may not import: the client side's modules and what
# only a client of the service needs.
CLIENT_ONLY = ("zmq", "google.protobuf")


def sources(root, folder):
    for path in sorted((root / folder).rglob("*")):
        if path.suffix in (".hpp", ".cpp", ".h", ".cc"):
            yield path


def includes(path):
    for number, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
        m = INCLUDE.match(line)
        if m:
            yield number, m.group(1)


def module_name(package_root, path):
    """chute.analysis.stats for <package_root>/chute/analysis/stats.py."""
    parts = list(path.relative_to(package_root).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def python_imports(path, name):
    """(line, the modules it imports) of every import statement in the file of
    module `name`; `from X import y` names X.y too, since y may be a module."""
    tree = ast.parse(path.read_text(), str(path))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield node.lineno, [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")
                anchor = anchor[:len(anchor) - (node.level - 1)]
                base = ".".join(anchor + ([base] if base else []))
            yield node.lineno, [base] + [f"{base}.{alias.name}" for alias in node.names]


def inside(module, prefix):
    return module == prefix or module.startswith(prefix + ".")


def python_room_problems(root):
    """The imports that cross between chute.analysis and the client side."""
    package_root = pathlib.Path(root) / PYTHON_PACKAGE
    problems = []
    if not package_root.is_dir():
        return problems
    for path in sorted(package_root.rglob("*.py")):
        name = module_name(package_root.parent, path)
        if name in PYTHON_JOINTS:
            continue
        where = path.relative_to(root)
        for line, modules in python_imports(path, name):
            if inside(name, "chute.analysis"):
                crossing = [m for m in modules if (inside(m, "chute") and m != "chute"
                                                   and not inside(m, "chute.analysis"))
                            or any(inside(m, c) for c in CLIENT_ONLY)]
                rule = "chute.analysis imports nothing of the client side"
            else:
                crossing = [m for m in modules if inside(m, "chute.analysis")
                            or any(inside(m, j) for j in PYTHON_JOINTS)]
                rule = "the client side imports nothing of chute.analysis"
            if crossing:
                problems.append(f"{where}:{line}: imports {min(crossing, key=len)}, but {rule}")
    return problems


def engine_problems(root):
    """The engine's includes: nothing outside engine/, and nothing of the
    shared run (chute_mpi, <mpi.h>) in the one-process engine."""
    problems = []
    for path in sources(root, "engine"):
        one_process = path.relative_to(root).parts[1] == "chute"
        for number, header in includes(path):
            if not header.startswith(("chute/", "chute_mpi/")):
                problems.append(f"{path.relative_to(root)}:{number}: the engine includes {header}")
            elif one_process and header.startswith("chute_mpi/"):
                problems.append(f"{path.relative_to(root)}:{number}: the one-process engine includes {header}")
        if one_process:
            for number, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
                m = SYSTEM_INCLUDE.match(line)
                if m and m.group(1) == "mpi.h":
                    problems.append(f"{path.relative_to(root)}:{number}: the one-process engine includes <mpi.h>")
    return problems


def main(root):
    root = pathlib.Path(root)
    problems = []
    for folder in ENGINE_FREE:
        for path in sources(root, folder):
            for number, header in includes(path):
                engine = header.startswith("chute/") and not header.startswith("chute/v1/")
                if engine or header.startswith(ENGINE_PULLING):
                    problems.append(f"{path.relative_to(root)}:{number}: includes {header}, "
                                    f"but {folder}/ must not depend on the engine")
    problems += engine_problems(root)
    # Headers marked internal, by the folder of the library they belong to.
    internal = {}
    for folder in ("engine", "io", "scenefile", "eventlog", "client", "server", "proto"):
        for path in sources(root, folder):
            if path.suffix != ".hpp":
                continue
            head = "\n".join(path.read_text(errors="replace").splitlines()[:15])
            if INTERNAL.search(head):
                internal[f"{path.parent.name}/{path.name}"] = path.parent
    for folder in ("engine", "io", "scenefile", "eventlog", "client", "server", "apps", "bench"):
        for path in sources(root, folder):
            for number, header in includes(path):
                home = internal.get(header)
                if home is not None and path.parent != home:
                    problems.append(f"{path.relative_to(root)}:{number}: includes {header}, "
                                    f"internal to {home.relative_to(root)}")
    for start in TRANSPORT_FREE:
        seen, todo = set(), [root / start]
        while todo:
            path = todo.pop()
            if path in seen or not path.exists():
                continue
            seen.add(path)
            for number, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
                m = SYSTEM_INCLUDE.match(line)
                if m and m.group(1).startswith("zmq"):
                    problems.append(f"{path.relative_to(root)}:{number}: includes <{m.group(1)}>, "
                                    f"but {start} must know no transport")
            todo += [root / "server" / h for _, h in includes(path) if h.startswith("chuted/")]
    problems += python_room_problems(root)
    for p in problems:
        print(p)
    if not problems:
        print("boundaries hold: no engine header in the client, chute_files or chute_scenejson; "
              f"{len(internal)} internal header(s) used only at home; no ZeroMQ in the dispatcher or the runs; "
              "chute.analysis and the Python client side import nothing of each other")
    return 1 if problems else 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: check_boundaries.py SOURCE_DIR")
    sys.exit(main(sys.argv[1]))
