#!/usr/bin/python3
"""Layering check: fails when a module includes a module it may not use.

Allowed dependencies (lower layers never include higher ones; slam/ sees only the core, sim/, so it runs
unchanged on real data). Run: /usr/bin/python3 tools/check_layers.py [REPO_ROOT]
"""
import pathlib
import re
import sys

ALLOWED = {
    "sim": {"sim"},
    "slam": {"sim", "slam"},
    "scenes": {"sim", "scenes"},
    "render": {"sim", "scenes", "render"},
    "vehicle": {"sim", "scenes", "vehicle"},
    "sensors": {"sim", "scenes", "render", "sensors"},
    "scenarios": {"sim", "slam", "scenes", "render", "vehicle", "sensors", "scenarios"},
}
MODULES = set(ALLOWED) | {"tools", "tests", "bench"}
INCLUDE = re.compile(r'^\s*#\s*include\s*"([^"]+)"')


def main() -> int:
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".").resolve()
    bad = []
    checked = 0
    for module, allowed in ALLOWED.items():
        for path in sorted((root / module).rglob("*")):
            if path.suffix not in {".h", ".hpp", ".cpp", ".cc"}:
                continue
            checked += 1
            for lineno, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
                m = INCLUDE.match(line)
                if not m:
                    continue
                target = m.group(1).split("/")[0]
                if target in MODULES and target not in allowed:
                    bad.append(f"{path.relative_to(root)}:{lineno}: {module}/ may not include "
                               f"\"{m.group(1)}\" (allowed: {', '.join(sorted(allowed))})")
    for b in bad:
        print(b)
    print(f"check_layers: {checked} files, {len(bad)} violations")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
