#!/usr/bin/env python3
"""Repairs one defect, and refuses another, of Debian's fastddsgen 2.3 in its generated .cxx.

1. Accessors defined outside their class use the IDL's constants
   unqualified in return types (fixed_string<kMaxCellName>,
   std::array<..., kMaxRobots>), where they are not in scope: the file does
   not compile. Fix: `using namespace <module>;` after the type header.
2. An array of bounded strings (string<N> names[M]) is serialized (a loop
   over the elements) but never deserialized, so the reader would read every
   later member from the wrong offset. The IDL avoids that form (an array of
   one-string structs instead); this script fails if it finds it, so the
   defect cannot come back unnoticed.

    fastddsgen_fix.py FILE.cxx HEADER MODULE    e.g. ctab_dds.cxx ctab_dds.h ctab::dds

Edits FILE.cxx in place; prints what it repaired; fails if the code does
not look as expected (so a changed generator cannot be patched blindly).
"""
import re
import sys


def function_body(lines, signature):
    """(first, last) line indices of the body of the function whose definition
    line starts with signature, or None."""
    for i, line in enumerate(lines):
        if line.startswith(signature):
            start = next(j for j in range(i, len(lines)) if lines[j].strip() == "{")
            depth = 0
            for j in range(start, len(lines)):
                depth += lines[j].count("{") - lines[j].count("}")
                if depth == 0:
                    return start, j
    return None


def main():
    path, header, module = sys.argv[1:4]
    with open(path) as f:
        lines = f.read().split("\n")

    include = f'#include "{header}"'
    if include not in lines:
        sys.exit(f"fastddsgen_fix: {path} does not include {header}")
    using = f"using namespace {module};"
    if using not in lines:
        lines.insert(lines.index(include) + 1, using)
        print(f"fastddsgen_fix: {path}: {using}")

    classes = sorted(set(re.findall(r"^void ([\w:]+)::serialize\(", "\n".join(lines), re.M)))
    for cls in classes:
        ser = function_body(lines, f"void {cls}::serialize(")
        des = function_body(lines, f"void {cls}::deserialize(")
        if ser is None or des is None:
            sys.exit(f"fastddsgen_fix: {cls}: serialize/deserialize not found")
        for i in range(*ser):
            m = re.match(r"\s*for \(const auto& str : (m_\w+)\)$", lines[i])
            if m and not re.search(rf"\b{m.group(1)}\b", "\n".join(lines[des[0]:des[1]])):
                sys.exit(f"fastddsgen_fix: {cls}::deserialize never reads {m.group(1)} "
                         "(an array of bounded strings: use an array of structs in the IDL)")

    with open(path, "w") as f:
        f.write("\n".join(lines))


if __name__ == "__main__":
    main()
