#!/usr/bin/env python3
"""The catalogue `ctab-build batch` writes conforms to schemas/catalogue.schema.json.

Runs real batches (a small line: two_delta on a 4-cell grid, two variants,
with and without --verify) and validates each catalogue.json with
python3-jsonschema (Draft 2020-12); the schema must be a valid 2020-12 schema
that uses no keyword the validator would ignore; and mutations of a real
catalogue (the negative control) are rejected at their path by their rule.

    catalogue_schema_test.py --ctab-build PATH/ctab-build --source REPO_ROOT
"""
import argparse
import copy
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

try:
    import jsonschema
except ImportError as e:  # a test that cannot run must fail, not pass
    sys.exit(f"catalogue_schema_test: {e}: install python3-jsonschema (ci/install-deps)")

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "common"))
from schema_support import ignored_keywords, path_text  # noqa: E402

ARGS = None
class CatalogueSchemaTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        with open(f"{ARGS.source}/schemas/catalogue.schema.json", encoding="utf-8") as f:
            cls.schema = json.load(f)
        cls.validator = jsonschema.Draft202012Validator(cls.schema)
        cls.work = tempfile.mkdtemp(prefix="ctab_catalogue_schema_")
        cls.addClassCleanup(shutil.rmtree, cls.work, True)  # also if set-up fails
        with open(f"{ARGS.source}/configs/two_delta.yaml", encoding="utf-8") as f:
            base = f.read()
        grid = "cells: [16, 16, 16]"
        assert grid in base
        with open(os.path.join(cls.work, "base.yaml"), "w") as f:
            f.write(base.replace(grid, "cells: [4, 4, 4]"))
        with open(os.path.join(cls.work, "line.yaml"), "w") as f:
            f.write("line: schema_line\ncells:\n  - cell: infeed\n    config: base.yaml\n"
                    "    variants:\n      - name: bare\n      - name: cup\n        tools:\n"
                    "          left: [{center: [0, 0, -0.02], half_extents: [0.03, 0.03, 0.02]}]\n")
        cls.docs = {}
        for name, extra in (("verified", ["--verify", "200"]), ("unverified", [])):
            out = os.path.join(cls.work, name)
            r = subprocess.run([ARGS.ctab_build, "batch", "line.yaml", "-o", out, *extra],
                               cwd=cls.work, capture_output=True, text=True, timeout=600)
            if r.returncode != 0:
                raise RuntimeError(f"ctab-build batch {name}: exit {r.returncode}\n{r.stdout}"
                                   f"\n{r.stderr}")
            with open(os.path.join(out, "catalogue.json"), encoding="utf-8") as f:
                cls.docs[name] = json.load(f)

    def errors(self, doc):
        return [(path_text(e), e.validator) for e in self.validator.iter_errors(doc)]

    def test_schema_is_valid_and_fully_understood(self):
        jsonschema.Draft202012Validator.check_schema(self.schema)
        self.assertEqual(ignored_keywords(self.schema, jsonschema.Draft202012Validator), set(),
                         "keywords the validator would ignore")
        self.assertIs(self.schema["additionalProperties"], False)

    def test_real_catalogues_conform(self):
        for name, doc in self.docs.items():
            self.assertEqual(self.errors(doc), [], name)
            self.assertEqual(len(doc["tables"]), 2, name)
        self.assertIsNotNone(self.docs["verified"]["tables"][0]["verify"])
        self.assertIsNone(self.docs["unverified"]["tables"][0]["verify"])

    # (name, mutation of the verified catalogue, path, rule)
    CASES = [
        ("other_format", lambda d: d.update(format="ctab-catalog"), "format", "const"),
        ("other_version", lambda d: d.update(version=2), "version", "const"),
        ("unknown_key", lambda d: d.update(colour="red"), "(document)", "additionalProperties"),
        ("negative_bytes", lambda d: d["tables"][0].update(bytes=-1), "tables[0].bytes",
         "minimum"),
        ("bytes_as_text", lambda d: d["tables"][0].update(bytes="273472"), "tables[0].bytes",
         "type"),
        ("key_not_hex", lambda d: d["tables"][0].update(key="0011223344556677x"),
         "tables[0].key", "pattern"),
        ("file_outside", lambda d: d["tables"][0].update(file="../etc/passwd"),
         "tables[0].file", "pattern"),
        ("file_dotdot", lambda d: d["tables"][1].update(config=".."), "tables[1].config", "not"),
        ("bad_layout", lambda d: d["tables"][0].update(layout="3d"), "tables[0].layout",
         "pattern"),
        ("missing_hash", lambda d: d["tables"][1].pop("config_hash"), "tables[1]", "required"),
        ("pass_as_text", lambda d: d["tables"][0]["verify"].update(**{"pass": "true"}),
         "tables[0].verify", "oneOf"),
        ("percent_over_100", lambda d: d["tables"][0]["verify"].update(false_alarm_percent=101),
         "tables[0].verify", "oneOf"),
        ("tables_not_list", lambda d: d.update(tables={}), "tables", "type"),
    ]

    def test_mutations_are_rejected_where_they_are(self):
        for name, mutate, path, rule in self.CASES:
            with self.subTest(name):
                doc = copy.deepcopy(self.docs["verified"])
                mutate(doc)
                found = self.errors(doc)
                self.assertIn((path, rule), found, found)


def main():
    global ARGS
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--ctab-build", required=True)
    ap.add_argument("--source", required=True)
    ARGS, rest = ap.parse_known_args()
    ARGS.ctab_build = os.path.abspath(ARGS.ctab_build)
    ARGS.source = os.path.abspath(ARGS.source)
    unittest.main(argv=[sys.argv[0], "-v", *rest])


if __name__ == "__main__":
    main()
