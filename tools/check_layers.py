#!/usr/bin/env python3
"""Checks the #include lines of the source tree against the layers (docs/architecture.md).

CMake's include paths alone cannot enforce these, since every target sees the repository root:
  1. core/ includes nothing from engine/ or editor/ (core stands alone: the CLI and tests drive it);
  2. engine/ includes nothing from editor/;
  3. a module's detail/ headers (M/detail/...) are included only by M itself and by its own tests
     and benchmarks (tests/R/..., bench/R/..., where R is M without a leading "core/");
  4. core/ and engine/ spell kernel attributes (forced inlining, target clones, target("avx"))
     only through core/base/compiler.h's macros, so the compiler checks stay in one place.

Usage: check_layers.py [ROOT]     checks the tree at ROOT (default: this script's repository);
       check_layers.py --self-test  runs the checker on temporary trees with bad includes and
                                    fails unless it catches each one (and passes a good tree).
Prints one line per violation, "file:line: what", and exits 1 when there is any; 0 otherwise.
"""

import os
import re
import subprocess
import sys
import tempfile

SCANNED_DIRS = ("core", "engine", "editor", "tests", "bench", "tools", "shaders")
SOURCE_SUFFIXES = (".h", ".hpp", ".inl", ".c", ".cc", ".cpp", ".cxx", ".glsl", ".vert", ".frag", ".comp")
INCLUDE = re.compile(r'^\s*#\s*include\s*["<]([^">]+)[">]')
# Folders a layer must not include from.
FORBIDDEN = {"core": ("engine", "editor"), "engine": ("editor",)}
ATTRIBUTE_HOME = "core/base/compiler.h"
RAW_ATTRIBUTE = re.compile(r"always_inline|target_clones|__attribute__\s*\(\(\s*target\s*\(|\[\[\s*gnu::target")


def source_files(root):
    for top in SCANNED_DIRS:
        base = os.path.join(root, top)
        for folder, subdirs, files in os.walk(base):
            # Build folders configured inside the tree hold generated code, not ours.
            subdirs[:] = sorted(d for d in subdirs if not d.startswith(("build", ".")))
            for name in sorted(files):
                if name.endswith(SOURCE_SUFFIXES):
                    yield os.path.relpath(os.path.join(folder, name), root).replace(os.sep, "/")


def resolve(root, including, target):
    """The repository path of an #include target: as written from the root (core/..., engine/...),
    or relative to the including file's folder when that file exists. None for system and
    generated headers."""
    if target.split("/")[0] in SCANNED_DIRS:
        return os.path.normpath(target).replace(os.sep, "/")
    relative = os.path.normpath(os.path.join(os.path.dirname(including), target)).replace(os.sep, "/")
    if not relative.startswith("..") and os.path.isfile(os.path.join(root, relative)):
        return relative
    return None


def detail_owner(path):
    """The module whose detail/ folder holds `path` (core/relax for core/relax/detail/x.h), or None."""
    parts = path.split("/")
    if "detail" not in parts[:-1]:
        return None
    return "/".join(parts[: parts.index("detail")])


def may_include_detail(including, module):
    rest = module[len("core/"):] if module.startswith("core/") else module
    allowed = (module + "/", "tests/" + rest + "/", "bench/" + rest + "/")
    return including.startswith(allowed)


def check(root):
    problems = []
    for path in source_files(root):
        layer = path.split("/")[0]
        try:
            with open(os.path.join(root, path), encoding="utf-8", errors="replace") as f:
                lines = f.readlines()
        except OSError as e:
            problems.append(f"{path}: cannot read: {e.strerror}")
            continue
        for number, line in enumerate(lines, 1):
            if layer in ("core", "engine") and path != ATTRIBUTE_HOME:
                code = line.split("//", 1)[0]
                raw = RAW_ATTRIBUTE.search(code)
                if raw:
                    problems.append(f"{path}:{number}: spells the kernel attribute '{raw.group(0)}' itself; "
                                    f"use the macros of {ATTRIBUTE_HOME} (MW_ALWAYS_INLINE, MW_KERNEL_CLONES, MW_TARGET_AVX...)")
            m = INCLUDE.match(line)
            if not m:
                continue
            target = resolve(root, path, m.group(1))
            if target is None:
                continue
            target_layer = target.split("/")[0]
            if target_layer in FORBIDDEN.get(layer, ()):
                problems.append(f"{path}:{number}: {layer}/ must not include {target_layer}/ headers "
                                f"(includes {m.group(1)}; dependencies point editor -> engine -> core)")
            module = detail_owner(target)
            if module is not None and not may_include_detail(path, module):
                problems.append(f"{path}:{number}: includes {m.group(1)}, internal to {module} "
                                f"(only {module}/ and its own tests and benchmarks may include its detail/ headers)")
    return problems


def main(argv):
    if len(argv) > 1 and argv[1] == "--self-test":
        return self_test()
    root = argv[1] if len(argv) > 1 else os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    if not os.path.isdir(os.path.join(root, "core")):
        print(f"check_layers: {root} has no core/ folder; give the repository root", file=sys.stderr)
        return 2
    problems = check(root)
    for p in problems:
        print(p)
    if problems:
        print(f"check_layers: {len(problems)} line(s) break the layers or the attribute rule", file=sys.stderr)
        return 1
    return 0


def self_test():
    """Runs this script, as CTest does, on small trees: a good one must pass, and each bad include
    must make it fail with a line naming the file and line."""
    good = {
        "core/a/a.h": '#include "core/a/detail/impl.h"\n',
        "core/a/detail/impl.h": "#include <vector>\n",
        "core/a/a.cpp": '#include "detail/impl.h"\n#include "core/a/a.h"\n',
        "core/b/b.cpp": '#include "core/a/a.h"\n// #include "engine/e.h" (a comment, not an include)\n'
                        "MW_ALWAYS_INLINE int f() { return 1; }  // not [[gnu::always_inline]] here\n",
        "core/base/compiler.h": "#define MW_ALWAYS_INLINE __attribute__((always_inline)) inline\n",
        "engine/e.h": '#include "core/a/a.h"\n',
        "engine/detail/x.h": "",
        "engine/e.cpp": '#include "detail/x.h"\n#include "e.vert.h"\n',
        "editor/app/main.cpp": '#include "engine/e.h"\n#include "core/a/a.h"\n',
        "tests/a/test_a.cpp": '#include "core/a/detail/impl.h"\n',
        "tests/engine/test_e.cpp": '#include "engine/detail/x.h"\n',
        "bench/a/bench_a.cpp": '#include "core/a/detail/impl.h"\n',
    }
    bad = [
        ("core/b/b.cpp", '#include "engine/e.h"\n', "core/ must not include engine/"),
        ("core/b/b.h", '#include <editor/app/panel.h>\n', "core/ must not include editor/"),
        ("engine/f.cpp", '\n  #  include "editor/app/panel.h"\n', "engine/f.cpp:2: engine/ must not include editor/"),
        ("core/b/b.cpp", '#include "core/a/detail/impl.h"\n', "internal to core/a"),
        ("engine/g.cpp", '#include "../core/a/detail/impl.h"\n', "internal to core/a"),
        ("editor/app/main.cpp", '#include "engine/detail/x.h"\n', "internal to engine"),
        ("tests/b/test_b.cpp", '#include "core/a/detail/impl.h"\n', "tests/b/test_b.cpp:1:"),
        ("bench/ab/bench.cpp", '#include "core/a/detail/impl.h"\n', "internal to core/a"),
        ("core/b/k.cpp", "[[gnu::always_inline]] inline int f() { return 1; }\n", "core/b/k.cpp:1: spells the kernel attribute"),
        ("engine/k.cpp", '__attribute__((target_clones("arch=x86-64-v3", "default"))) void f() {}\n', "'target_clones'"),
        ("core/b/k.cpp", '\n__attribute__((target("avx"))) void f() {}\n', "core/b/k.cpp:2: spells"),
    ]
    script = os.path.abspath(__file__)

    def run(files):
        with tempfile.TemporaryDirectory(prefix="check_layers_") as root:
            for path, text in files.items():
                full = os.path.join(root, path)
                os.makedirs(os.path.dirname(full), exist_ok=True)
                with open(full, "w", encoding="utf-8") as f:
                    f.write(text)
            done = subprocess.run([sys.executable, script, root], capture_output=True, text=True)
            return done.returncode, done.stdout

    failures = []
    rc, out = run(good)
    if rc != 0:
        failures.append(f"the good tree failed (rc {rc}):\n{out}")
    for path, text, expected in bad:
        rc, out = run({**good, path: text})
        if rc != 1 or expected not in out:
            failures.append(f"{path} with {text.strip()!r}: rc {rc}, wanted 1 and a line with {expected!r}; got:\n{out}")
    for f in failures:
        print("check_layers self-test: " + f)
    print(f"check_layers self-test: {1 + len(bad) - len(failures)} of {1 + len(bad)} trees judged right")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
