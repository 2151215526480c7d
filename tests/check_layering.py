#!/usr/bin/env python3
"""Fails if an include or a forward declaration crosses the layering.

Every source folder (sub-folders included) belongs to a layer, and a layer may use only the
layers listed for it in LAYERS: engine/model <- engine, engine/model <- analysis, and apps (or its
sub-folders) above both; a folder that is in no layer is itself an error, so a new folder must
be placed. An #include, quoted or in angle brackets, that names a project header is resolved as
the compiler would (the including file's folder, then the include roots) and must land in an
allowed layer; a forward declaration (class X; / struct X;) of a type that is defined only in
layers the file may not use is a violation too (a back door around the includes).

Usage: check_layering.py ROOT        check the tree at ROOT
       check_layering.py --self-test check that the checker catches each kind of violation
"""
import pathlib
import re
import sys
import tempfile

# Layer (folder, relative to the root) -> the layers its files may use, itself included.
BASE = ["engine/model"]
PHYSICS = ["analysis", "engine"] + BASE
LAYERS = {
    "engine/model": BASE,
    "engine": ["engine"] + BASE,
    "analysis": ["analysis"] + BASE,
    # The apps' own layers, each a folder (a file directly in apps/ is in no layer):
    # cli -> measurements -> io -> parallel -> protocols -> analysis, engine.
    "apps/protocols": ["apps/protocols"] + PHYSICS,
    "apps/parallel": ["apps/parallel", "apps/protocols"] + PHYSICS,
    "apps/io": ["apps/io", "apps/parallel", "apps/protocols"] + PHYSICS,
    "apps/measurements": ["apps/measurements", "apps/io", "apps/parallel",
                          "apps/protocols"] + PHYSICS,
    "apps/cli": ["apps/cli", "apps/measurements", "apps/io", "apps/parallel",
                 "apps/protocols"] + PHYSICS,
}
# Libraries a layer may not include (angle-bracket prefixes): the protocols are physics on plain
# structs, so no file format, no ranks and no command line reach them.
BANNED = {
    "apps/protocols": ["nlohmann/", "mpi.h", "CLI/", "cbor"],
    "apps/parallel": ["CLI/"],
    "apps/io": ["CLI/", "mpi.h"],
    "apps/measurements": ["CLI/", "mpi.h"],
    "engine": ["nlohmann/", "toml++/", "mpi.h", "CLI/"],
    "analysis": ["nlohmann/", "toml++/", "CLI/"],  # MUMPS brings mpi.h (its sequential stub)
    "engine/model": ["nlohmann/", "toml++/", "mpi.h", "CLI/"],
}
# Where the compiler looks after the including file's own folder (CMake's include roots): the
# apps' headers are named with their layer ("io/output.hpp").
ROOTS = ["engine", "analysis", "apps"]
SOURCES = ("*.hpp", "*.cpp", "*.hpp.in")

INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^">]+)[">]')
DEFINES = re.compile(r'^\s*(?:template\s*<[^>]*>\s*)?(?:class|struct)\s+(\w+)\b[^;]*$')
FORWARD = re.compile(r'^\s*(?:class|struct)\s+(\w+)\s*;')


def layer_of(root, path):
    rel = path.parent.relative_to(root).as_posix()
    best = None
    for layer in LAYERS:
        if rel == layer or rel.startswith(layer + "/"):
            if best is None or len(layer) > len(best):
                best = layer
    # A sub-folder of a layer that is not itself listed is an error, not the parent's.
    return best if best == rel else None


def sources(root):
    out = []
    for top in ("engine", "analysis", "apps"):
        for pattern in SOURCES:
            out.extend((root / top).rglob(pattern))
    return sorted(set(out))


def resolve(root, path, name, quoted):
    places = ([path.parent] if quoted else []) + [root / r for r in ROOTS]
    for d in places:
        f = d / name
        if f.is_file():
            return f.resolve()
    return None


def check(root):
    root = root.resolve()
    bad = []
    files = sources(root)
    layer = {}
    for f in files:
        layer[f] = layer_of(root, f)
        if layer[f] is None:
            bad.append(f"{f.relative_to(root)}: its folder is in no layer (add it to LAYERS in "
                       f"tests/check_layering.py)")
    # Which layers define each type (headers only: what a forward declaration could stand for).
    defined = {}
    for f in files:
        if f.suffix != ".hpp" or layer[f] is None:
            continue
        for line in f.read_text(errors="replace").splitlines():
            m = DEFINES.match(line)
            if m:
                defined.setdefault(m.group(1), set()).add(layer[f])
    for f in files:
        if layer[f] is None:
            continue
        allowed = LAYERS[layer[f]]
        for n, line in enumerate(f.read_text(errors="replace").splitlines(), 1):
            m = INCLUDE.match(line)
            if m:
                target = resolve(root, f, m.group(2), m.group(1) == '"')
                if target is None:
                    for lib in BANNED.get(layer[f], []):
                        if m.group(2).startswith(lib):
                            bad.append(f"{f.relative_to(root)}:{n}: includes <{m.group(2)}>, "
                                       f"a library {layer[f]} may not use")
                    continue  # a system or library header
                tl = layer_of(root, target)
                if tl not in allowed:
                    spelled = m.group(1) + m.group(2) + ('"' if m.group(1) == '"' else ">")
                    bad.append(f"{f.relative_to(root)}:{n}: includes {spelled} from {tl}, which "
                               f"{layer[f]} may not use")
                continue
            m = FORWARD.match(line)
            if m and m.group(1) in defined and not (defined[m.group(1)] & set(allowed)):
                bad.append(f"{f.relative_to(root)}:{n}: forward-declares {m.group(1)}, defined in "
                           f"{', '.join(sorted(defined[m.group(1)]))}, which {layer[f]} may not "
                           f"use")
    return bad


def self_test():
    cases = {
        "a quoted include upwards": ("engine/x.hpp", '#include "y.hpp"\n', "analysis/y.hpp"),
        "an angle-bracket include upwards": ("engine/x.hpp", "#include <y.hpp>\n",
                                             "analysis/y.hpp"),
        "a sub-folder including its caller": ("apps/protocols/x.hpp", '#include "cli/c.hpp"\n',
                                              "apps/cli/c.hpp"),
        "a sub-folder's angle include": ("apps/io/x.cpp", "#include <cli/c.hpp>\n",
                                         "apps/cli/c.hpp"),
        "a forward declaration upwards": ("engine/x.hpp", "namespace g {\nclass Scene;\n}\n",
                                          "apps/protocols/scene.hpp"),
        "a folder in no layer": ("apps/stuff/x.hpp", "", None),
        "a file directly in apps": ("apps/x.hpp", "", None),
        "a protocol reading JSON": ("apps/protocols/x.cpp", "#include <nlohmann/json.hpp>\n",
                                    None),
        "a protocol using MPI": ("apps/protocols/x.cpp", "#include <mpi.h>\n", None),
        "io including a measurement": ("apps/io/x.cpp", '#include "measurements/m.hpp"\n',
                                       "apps/measurements/m.hpp"),
        "parallel including io": ("apps/parallel/x.cpp", '#include "io/o.hpp"\n',
                                  "apps/io/o.hpp"),
        "model including the engine": ("engine/model/x.hpp", '#include "../y.hpp"\n',
                                       "engine/y.hpp"),
    }
    failures = 0
    for what, (src, text, other) in cases.items():
        with tempfile.TemporaryDirectory() as d:
            root = pathlib.Path(d)
            for top in ("engine/model", "analysis", "apps"):
                (root / top).mkdir(parents=True, exist_ok=True)
            if other:
                (root / other).parent.mkdir(parents=True, exist_ok=True)
                body = "class Scene {\n};\n" if other.endswith("scene.hpp") else "int y;\n"
                (root / other).write_text(body)
            (root / src).parent.mkdir(parents=True, exist_ok=True)
            (root / src).write_text(text)
            if not check(root):
                print(f"self-test: {what} was not caught")
                failures += 1
    # And what is allowed passes: cli using io, analysis using the model, a system header.
    with tempfile.TemporaryDirectory() as d:
        root = pathlib.Path(d)
        for f, text in {"engine/model/m.hpp": "struct M {\n};\n",
                        "analysis/a.hpp": '#include "model/m.hpp"\n#include <vector>\n',
                        "apps/io/s.hpp": '#include "a.hpp"\nstruct S {\n};\n',
                        "apps/io/j.cpp": "#include <nlohmann/json.hpp>\n",
                        "apps/cli/c.cpp": '#include "io/s.hpp"\nstruct S;\n'}.items():
            (root / f).parent.mkdir(parents=True, exist_ok=True)
            (root / f).write_text(text)
        bad = check(root)
        if bad:
            print("self-test: allowed uses refused:\n" + "\n".join(bad))
            failures += 1
    if failures:
        sys.exit(1)
    print(f"self-test: all {len(cases)} kinds of violation caught, allowed uses pass")


if __name__ == "__main__":
    if len(sys.argv) == 2 and sys.argv[1] == "--self-test":
        self_test()
        sys.exit(0)
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    bad = check(pathlib.Path(sys.argv[1]))
    if bad:
        print("layering violated (cli -> measurements -> io -> parallel -> protocols -> "
              "analysis, engine -> engine/model):")
        print("\n".join(bad))
        sys.exit(1)
    print("layering holds")
