#!/usr/bin/env python3
"""Generates crates/cli/src/config_docs.rs: the comment of every key of the test configurations,
taken from the doc comments of the lab's configuration structs. Run after changing those structs:

    python3 scripts/gen_config_docs.py

A test (`every_config_key_is_documented`) fails when a printed key has no entry here.
"""
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SOURCES = sorted((ROOT / "crates/lab/src").glob("*.rs"))
ROOTS = {"SHEAR_DOCS": "ShearConfig", "TRIAXIAL_DOCS": "TriaxialConfig"}

struct_re = re.compile(r"pub struct (\w+)\s*\{(.*?)\n\}", re.S)
field_re = re.compile(r"((?:\s*///[^\n]*\n)+)(?:\s*#\[[^\n]*\]\n)*\s*pub (\w+):\s*([^,\n]+),")

structs = {}
for src in SOURCES:
    text = src.read_text()
    for m in struct_re.finditer(text):
        name, body = m.group(1), m.group(2)
        fields = []
        for f in field_re.finditer(body):
            doc = " ".join(l.strip()[3:].strip() for l in f.group(1).strip().splitlines())
            fields.append((f.group(2), f.group(3).strip(), doc))
        if fields:
            structs[name] = fields


def inner(t):
    m = re.match(r"Option<(.+)>", t)
    return m.group(1) if m else t


def walk(name, prefix, out, seen=()):
    for field, ty, doc in structs.get(name, []):
        path = f"{prefix}{field}"
        out.append((path, doc))
        t = inner(ty)
        if t in structs and t not in seen:
            walk(t, path + ".", out, seen + (t,))


lines = [
    "//! Comments of every configuration key (unit, symbol, meaning), generated from the doc comments",
    "//! of the lab's configuration structs by `scripts/gen_config_docs.py`. Do not edit by hand.",
    "",
]
for const, root in ROOTS.items():
    if root not in structs:
        continue
    out = []
    walk(root, "", out)
    lines.append(f"/// Key comments of `{root}`.")
    lines.append(f"pub const {const}: &[(&str, &str)] = &[")
    for path, doc in out:
        doc = doc.replace("\\", "\\\\").replace('"', '\\"')
        lines.append(f'    ("{path}", "{doc}"),')
    lines.append("];")
    lines.append("")
(ROOT / "crates/cli/src/config_docs.rs").write_text("\n".join(lines))
print("wrote crates/cli/src/config_docs.rs:", {k: v for k, v in ROOTS.items() if v in structs})
