"""Shared by the JSON Schema tests (python3-jsonschema): error paths as text
and the keywords of a schema that its validator would silently ignore."""

# Keywords that only annotate or structure (no assertion of their own).
ANNOTATIONS = {"$schema", "$id", "$defs", "$comment", "title", "description", "default",
               "examples"}


def path_text(error):
    """"robots[0].geometry.upper_arm", or "(document)" for the root."""
    out = ""
    for part in error.absolute_path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else part)
    return out or "(document)"


def keywords(schema, out):
    """Every keyword used anywhere in the schema, into the set out."""
    if isinstance(schema, list):
        for s in schema:
            keywords(s, out)
    elif isinstance(schema, dict):
        for k, v in schema.items():
            out.add(k)
            if k in ("properties", "$defs"):  # maps of name -> schema
                for s in v.values():
                    keywords(s, out)
            elif k in ("items", "not", "oneOf", "anyOf", "allOf"):
                keywords(v, out)


def ignored_keywords(schema, validator_class):
    """The keywords of schema that validator_class neither checks nor
    knows as annotations: each would be silently ignored."""
    used = set()
    keywords(schema, used)
    return used - set(validator_class.VALIDATORS) - ANNOTATIONS
