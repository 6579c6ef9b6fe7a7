#!/usr/bin/env python3
"""Repairs two defects of Debian's fastddsgen 2.3 in its generated .cxx.

1. Accessors defined outside their class use the IDL's constants
   unqualified in return types (fixed_string<kMaxCellName>,
   std::array<..., kMaxRobots>), where they are not in scope: the file does
   not compile. Fix: `using namespace <module>;` after the type header.
2. An array of bounded strings (string<N> names[M]) is serialized (a loop
   over the elements) but never deserialized: the reader reads every later
   member from the wrong offset. Fix: the missing loop, inserted where
   serialize() has it (after the member serialize() writes before it).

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
            if not m:
                continue
            name = m.group(1)
            body = "\n".join(lines[des[0]:des[1]])
            if re.search(rf"\b{name}\b", body):
                continue  # deserialized: nothing to repair
            prev = next(lines[j] for j in range(i - 1, ser[0], -1) if lines[j].strip())
            p = re.match(r"\s*scdr << (m_\w+)(\.c_str\(\))?;$", prev)
            if not p:
                sys.exit(f"fastddsgen_fix: {cls}: no plain member before {name}: {prev!r}")
            at = None
            for j in range(*des):
                if lines[j].strip() == f"dcdr >> {p.group(1)};":
                    at = j + 1
                elif lines[j].strip() == f"{p.group(1)} = aux.c_str();":
                    at = j + 2  # after the block's closing brace
            if at is None:
                sys.exit(f"fastddsgen_fix: {cls}: {p.group(1)} not found in deserialize")
            lines[at:at] = [f"    for (auto& str : {name})", "    {", "        std::string aux;",
                            "        dcdr >> aux;", "        str = aux.c_str();", "    }"]
            des = function_body(lines, f"void {cls}::deserialize(")
            print(f"fastddsgen_fix: {path}: {cls}::deserialize reads {name} again")

    with open(path, "w") as f:
        f.write("\n".join(lines))


if __name__ == "__main__":
    main()
