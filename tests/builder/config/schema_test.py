#!/usr/bin/env python3
"""schemas/cell.schema.json agrees with the loader.

The schema side is python3-jsonschema (Draft 2020-12), the loader side is
config_probe (builder/config's LoadCellConfig / ParseCellConfig /
AcceptedConfigKeys). Checks: (a) the schema is a valid 2020-12 schema, closed,
using no keyword the validator does not know; (b) every shipped config
conforms to it and the loader takes it; (c) the validator and the loader both
reject each of a list of violations, the validator naming the place and the
rule; (d) the keys the schema documents are exactly the keys the loader
accepts, and (e) the keys it marks required are exactly those whose removal
the loader reports as missing.

YAML is read as the YAML 1.2 core schema types it (CoreLoader below): quoted
scalars are strings; plain true/false are booleans; plain integers and
decimals numbers; ~, null or nothing null; anything else a string. JSON has
no NaN or infinity, so a non-finite number is not a "number" here.

    schema_test.py --probe PATH/config_probe --source REPO_ROOT
"""
import argparse
import copy
import json
import math
import os
import re
import subprocess
import sys
import unittest

try:
    import jsonschema
    import yaml
except ImportError as e:  # a test that cannot run must fail, not pass
    sys.exit(f"schema_test: {e}: install python3-jsonschema and python3-yaml (ci/install-deps)")

SHIPPED = ["two_delta.yaml", "two_delta_fine.yaml", "three_delta_line.yaml",
           "four_delta_conveyor.yaml"]
ARGS = None


class CoreLoader(yaml.SafeLoader):
    """PyYAML's safe loader with the YAML 1.2 core schema's implicit types
    instead of YAML 1.1's (no yes/no/on/off booleans, sexagesimal numbers,
    timestamps or merge keys)."""


CoreLoader.yaml_implicit_resolvers = {}
for _tag, _regexp, _first in [
        ("null", r"^(?:~|null|Null|NULL|)$", ["~", "n", "N", ""]),
        ("bool", r"^(?:true|True|TRUE|false|False|FALSE)$", list("tTfF")),
        ("int", r"^(?:[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+)$", list("-+0123456789")),
        ("float", r"^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?"
                  r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$", list("-+.0123456789"))]:
    CoreLoader.add_implicit_resolver("tag:yaml.org,2002:" + _tag, re.compile(_regexp), _first)


def _core_int(loader, node):
    text = loader.construct_scalar(node)
    if text.startswith(("0x", "0o")):
        return int(text[2:], 16 if text[1] == "x" else 8)
    return int(text, 10)  # "010" is ten, not YAML 1.1's octal eight


CoreLoader.add_constructor("tag:yaml.org,2002:int", _core_int)


def _finite_number(checker, instance):
    return (jsonschema.Draft202012Validator.TYPE_CHECKER.is_type(instance, "number")
            and math.isfinite(instance))


# Draft 2020-12 with "number" meaning a JSON number: finite.
Validator = jsonschema.validators.extend(
    jsonschema.Draft202012Validator,
    type_checker=jsonschema.Draft202012Validator.TYPE_CHECKER.redefine("number", _finite_number))

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "common"))
from schema_support import ignored_keywords, path_text  # noqa: E402


def load_yaml(text):
    return yaml.load(text, Loader=CoreLoader)


def read(path):
    with open(path, encoding="utf-8") as f:
        return f.read()


def probe(*args, stdin=None):
    """(ok, config hash or error message) from config_probe."""
    r = subprocess.run([ARGS.probe, *args], input=stdin, capture_output=True, text=True,
                       timeout=120)
    if r.returncode not in (0, 1):
        raise RuntimeError(f"config_probe {' '.join(args)}: exit {r.returncode}: {r.stderr}")
    word, _, rest = r.stdout.strip().partition(" ")
    return word == "ok", rest


def walk(schema, root, prefix, documented, required, depth=0):
    """Every property path the schema documents ("robots[].geometry.upper_arm")
    and those a "required" list names, through $ref, items, oneOf and anyOf."""
    assert depth < 32, "the schema is not recursive; a cycle would be a bug there"
    join = (lambda k: f"{prefix}.{k}" if prefix else k)
    if "$ref" in schema:
        ref = schema["$ref"]
        assert ref.startswith("#/$defs/"), ref
        walk(root["$defs"][ref[len("#/$defs/"):]], root, prefix, documented, required, depth + 1)
    for key, sub in schema.get("properties", {}).items():
        documented.add(join(key))
        walk(sub, root, join(key), documented, required, depth + 1)
    for key in schema.get("required", []):
        required.add(join(key))
    if isinstance(schema.get("items"), dict):
        walk(schema["items"], root, prefix + "[]", documented, required, depth + 1)
    for k in ("oneOf", "anyOf"):
        for branch in schema.get(k, []):
            walk(branch, root, prefix, documented, required, depth + 1)


def remove_all(node, parts):
    """Removes key parts[-1] wherever the path reaches ("a[]" walks a list);
    how many were removed (aliased nodes count once)."""
    part = parts[0]
    is_list = part.endswith("[]")
    if is_list:
        part = part[:-2]
    if not isinstance(node, dict) or part not in node:
        return 0
    if len(parts) == 1:
        del node[part]
        return 1
    child = node[part]
    if not is_list:
        return remove_all(child, parts[1:])
    return sum(remove_all(c, parts[1:]) for c in child)


def first_instance(path):
    """"robots[].tools[].center" -> "robots[0].tools[0].center"."""
    return path.replace("[]", "[0]")


class SchemaTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.schema = json.loads(read(f"{ARGS.source}/schemas/cell.schema.json"))
        cls.validator = Validator(cls.schema)
        cls.documented, cls.required = set(), set()
        walk(cls.schema, cls.schema, "", cls.documented, cls.required)

    def config(self, name):
        return load_yaml(read(f"{ARGS.source}/configs/{name}"))

    def test_is_draft_2020_12_and_closed(self):
        self.assertEqual(self.schema["$schema"], "https://json-schema.org/draft/2020-12/schema")
        self.assertIs(self.schema["additionalProperties"], False)
        Validator.check_schema(self.schema)  # raises SchemaError if invalid
        self.assertEqual(ignored_keywords(self.schema, Validator), set(),
                         "keywords the validator would ignore")

    def test_shipped_configs_conform(self):
        for name in SHIPPED:
            errors = [f"{path_text(e)}: {e.message}" for e in
                      self.validator.iter_errors(self.config(name))]
            self.assertEqual(errors, [], name)
            ok, detail = probe("load", f"{ARGS.source}/configs/{name}")
            self.assertTrue(ok, f"{name}: {detail}")

    # The validator is only worth something if it rejects what the schema
    # forbids: each case, a mutation of two_delta.yaml, must fail with an
    # error at `path` from keyword `rule`; the loader must reject it too.
    CASES = [
        ("unknown_key", "pairs: auto", "pairs: auto\ncolour: red",
         "(document)", "additionalProperties"),
        ("missing_required",
         "      rod_radius: 0.012         # radius of each rod; must be < lower_arm_width / 2\n",
         "", "robots[0].geometry", "required"),
        ("bad_kind", "kind: delta3", "kind: scara", "robots[0].kind", "enum"),
        ("grid_not_pow2", "cells: [16, 16, 16]", "cells: [16, 12, 16]", "grid.cells[1]", "enum"),
        ("grid_two", "cells: [16, 16, 16]", "cells: [16, 16]", "grid.cells", "minItems"),
        ("negative_length", "upper_arm: 0.350", "upper_arm: -0.350",
         "robots[0].geometry.upper_arm", "exclusiveMinimum"),
        ("string_for_number", "upper_arm: 0.350", "upper_arm: abc",
         "robots[0].geometry.upper_arm", "type"),
        ("quoted_number", "upper_arm: 0.350", "upper_arm: \"0.350\"",
         "robots[0].geometry.upper_arm", "type"),
        ("bad_name", "name: left", "name: \"le ft\"", "robots[0].name", "pattern"),
        ("bad_layout", "layout: 4d", "layout: 3d", "table.layout", "enum"),
        ("bad_symmetry", "symmetry: auto", "symmetry: on", "table.symmetry", "enum"),
        ("negative_threshold", "threshold: 0", "threshold: -1", "table.threshold", "minimum"),
        ("bad_split", "symmetry: auto", "symmetry: auto\n  split: \"z,w\"", "table.split",
         "oneOf"),
        ("both_yaws", "yaw_deg: 0", "yaw_deg: 0\n      yaw: 0", "robots[0].mount", "not"),
        ("bad_pairs", "pairs: auto", "pairs: all", "pairs", "oneOf"),
        ("one_robot_pair", "pairs: auto", "pairs: [[left]]", "pairs", "oneOf"),
        ("nan", "plate_radius: 0.060", "plate_radius: .nan", "robots[0].geometry.plate_radius",
         "type"),
        ("merge_key", "    mount:                      # base frame B in the world frame W\n",
         "    <<: {kind: delta3}\n    mount:\n", "robots[0]", "additionalProperties"),
    ]

    def test_validator_and_loader_reject_violations(self):
        base = read(f"{ARGS.source}/configs/two_delta.yaml")
        for name, find, replace, path, rule in self.CASES:
            with self.subTest(name):
                self.assertIn(find, base)
                text = base.replace(find, replace, 1)
                errors = list(self.validator.iter_errors(load_yaml(text)))
                found = [(path_text(e), e.validator) for e in errors]
                self.assertIn((path, rule), found,
                              [f"{path_text(e)}: {e.validator}: {e.message}" for e in errors])
                ok, detail = probe("parse", "x.yaml", stdin=text)
                self.assertFalse(ok, f"the loader accepts {name}")

    def test_documented_keys_equal_accepted_keys(self):
        r = subprocess.run([ARGS.probe, "keys"], capture_output=True, text=True, check=True,
                           timeout=60)
        accepted = set(r.stdout.split())
        self.assertEqual(accepted - self.documented, set(),
                         "accepted by the loader, not in the schema")
        self.assertEqual(self.documented - accepted, set(),
                         "in the schema, not accepted by the loader")
        self.assertGreaterEqual(len(accepted), 25)  # a walk that found nothing would pass

    def test_required_keys_are_what_the_loader_requires(self):
        tested_required = 0
        untested = set()
        for key in sorted(self.documented):
            untested.add(key)
            for name in SHIPPED:
                doc = self.config(name)
                if remove_all(doc, key.split(".")) == 0:
                    continue  # key not used in this file
                ok, detail = probe("parse", name, stdin=yaml.safe_dump(doc, sort_keys=False))
                untested.discard(key)
                if key in self.required:
                    tested_required += 1
                    self.assertFalse(ok, f"schema requires {key}, loader accepts it missing")
                    self.assertIn(first_instance(key) + ": missing required key", detail, key)
                else:
                    self.assertTrue(ok, f"schema says {key} is optional: {detail}")
                break  # one file per key is enough
        # Every required key appears in the shipped configs, and every optional
        # one but these two (config_test covers them: YawConversionAndDefault,
        # TableSection).
        self.assertEqual(tested_required, len(self.required))
        self.assertEqual(untested, {"robots[].mount.yaw", "table.split"})

    def test_emitted_shipped_configs_still_load(self):
        # The required-keys test relies on load + emit round trips.
        for name in SHIPPED:
            doc = self.config(name)
            emitted = yaml.safe_dump(copy.deepcopy(doc), sort_keys=False)
            self.assertEqual(load_yaml(emitted), doc, name)
            ok, emitted_hash = probe("parse", name, stdin=emitted)
            self.assertTrue(ok, f"{name}: {emitted_hash}\n{emitted}")
            ok, file_hash = probe("load", f"{ARGS.source}/configs/{name}")
            self.assertTrue(ok, file_hash)
            self.assertEqual(emitted_hash, file_hash, name)


def main():
    global ARGS
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--probe", required=True)
    ap.add_argument("--source", required=True)
    ARGS, rest = ap.parse_known_args()
    print(f"jsonschema {getattr(jsonschema, '__file__', '?')}, PyYAML {yaml.__version__}")
    unittest.main(argv=[sys.argv[0], "-v", *rest])


if __name__ == "__main__":
    main()
