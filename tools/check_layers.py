#!/usr/bin/python3
"""Layering check: fails when a file includes a module its folder may not use.

Every tracked C++ file (*.h, *.cpp) is checked, so the printed file count equals
`git ls-files '*.h' '*.cpp' | wc -l`. A file whose top-level folder is not a module below is itself a
violation: a new folder needs its rule here first.

Library modules, lower first (a lower layer never includes a higher one; slam/ sees only the core, sim/,
so it runs unchanged on real data):
  sim < slam, optics, scenes < render, vehicle < sensors < eval < scenarios
  (manip/, the manipulation twin, sits above sim, optics, scenes, render and sensors, below scenarios:
   its scanner in the loop and its marker images are the laser sensor's renderings)
(optics/ is the laser scanner's measurement model without rendering, so `seatwin slam` triangulates without sensors/)
Around the library: tools/ (the seatwin executable) and bench/ and studies/ each use the library and
themselves only (tools/ never includes bench/ or studies/: `seatwin bench` runs the separate
seatwin-bench executable); tests/ may use everything but tools/.

Run: /usr/bin/python3 tools/check_layers.py [REPO_ROOT]
In a git checkout the files are those `git ls-files` lists (plus untracked, not ignored ones, counted
separately); elsewhere a walk of the tree that skips .git, build*/ and out/.
"""
import pathlib
import re
import subprocess
import sys

LIBRARY = ("sim", "mcap", "slam", "optics", "scenes", "render", "vehicle", "sensors", "eval", "manip", "scenarios", "sweeps")
ALLOWED = {
    "sim": {"sim"},
    "mcap": {"sim", "mcap"},
    "slam": {"sim", "slam"},
    "optics": {"sim", "optics"},
    "scenes": {"sim", "scenes"},
    "render": {"sim", "scenes", "render"},
    "vehicle": {"sim", "scenes", "vehicle"},
    "sensors": {"sim", "optics", "scenes", "render", "sensors"},
    "eval": {"sim", "slam", "scenes", "render", "eval"},
    "manip": {"sim", "optics", "scenes", "render", "sensors", "manip"},  # the manipulation twin (issue 21)
    "scenarios": set(LIBRARY) - {"sweeps"},
    "tools": set(LIBRARY) | {"tools"},
    "bench": set(LIBRARY) | {"bench"},
    "studies": set(LIBRARY) | {"studies"},
    "sweeps": {"sim", "scenarios", "sweeps"},
    "tests": set(LIBRARY) | {"bench", "studies", "tests"},
}
MODULES = set(ALLOWED)

# TEMPORARY: includes that break the rules, each to be removed by a named change (an entry whose include is
# gone is reported as stale and fails, so this list can only shrink). Empty since the benchmarks left tools/.
TEMPORARY_ALLOWED = set()

# Embree is reached only through render::RayScene: its headers and the adapter's internals are included by the
# adapter itself and by the raw-Embree baselines of the benchmarks, nowhere else.
EMBREE_USERS = {"render/embree_ray_scene.cpp", "render/embree_internal.h", "bench/embree_raw.cpp", "bench/embree_raw.h"}
EMBREE_INCLUDE = re.compile(r'^\s*#\s*include\s*[<"](embree3/[^>"]+|render/embree_internal\.h)[>"]')

# OpenCV (chessboard corners and calibrateCamera, calibration step 1) stays in one file of optics/ behind
# optics/calib_camera_in_air.h (Eigen types only), so nothing else compiles against or depends on its headers.
OPENCV_USERS = {"optics/calib_camera_in_air.cpp"}
OPENCV_INCLUDE = re.compile(r'^\s*#\s*include\s*[<"](opencv2?/[^>"]+)[>"]')

# PCL (voxel grid, normals and FPFH features of the laser SLAM's coarse registration, issue 19) stays in one file of
# slam/ behind slam/coarse_registration.h (Eigen and sim types only): seatwin::slam itself stays PCL-free.
PCL_USERS = {"slam/coarse_registration.cpp"}
PCL_INCLUDE = re.compile(r'^\s*#\s*include\s*[<"](pcl/[^>"]+)[>"]')

SUFFIXES = ("*.h", "*.cpp")  # the house spells C++ files .h / .cpp
INCLUDE = re.compile(r'^\s*#\s*include\s*"([^"]+)"')


def git_files(root: pathlib.Path):
    """(tracked, untracked-not-ignored) C++ files when root is the top of a git work tree, else None."""
    try:
        top = subprocess.run(["git", "-C", str(root), "rev-parse", "--show-toplevel"], capture_output=True,
                             text=True, check=True).stdout.strip()
        if pathlib.Path(top).resolve() != root:
            return None
        tracked = subprocess.run(["git", "-C", str(root), "ls-files", "-z", "--", *SUFFIXES],
                                 capture_output=True, text=True, check=True).stdout.split("\0")
        untracked = subprocess.run(["git", "-C", str(root), "ls-files", "-z", "--others", "--exclude-standard",
                                    "--", *SUFFIXES], capture_output=True, text=True, check=True).stdout.split("\0")
    except (OSError, subprocess.CalledProcessError):
        return None
    return [f for f in tracked if f], [f for f in untracked if f]


def walk_files(root: pathlib.Path):
    """Every *.h / *.cpp below root, outside .git (and other dot folders), build*/ and out/."""
    found = []
    for path in sorted(root.rglob("*")):
        rel = path.relative_to(root)
        top = rel.parts[0]
        if top.startswith(".") or top.startswith("build") or top == "out" or not path.is_file():
            continue
        if path.suffix in {".h", ".cpp"}:
            found.append(rel.as_posix())
    return found


def module_of(rel: str) -> str:
    parts = rel.split("/")
    return parts[0] if len(parts) > 1 else ""  # a file at the root is in no module


def target_module(root: pathlib.Path, rel: str, include: str):
    """The module an include "..." names: its first folder, or (for a bare name) where it resolves."""
    first = include.split("/")[0]
    if first in MODULES and "/" in include:
        return first
    here = (root / rel).parent
    candidates = [here / include]
    if module_of(rel) == "tests":
        candidates.append(root / "tests" / include)  # tests/ is on the test targets' include path
    for c in candidates:
        if c.is_file():
            return module_of(c.resolve().relative_to(root).as_posix())
    return None


def check_file(root: pathlib.Path, rel: str, bad: list, used_temporary: set) -> None:
    module = module_of(rel)
    if module not in ALLOWED:
        where = f"folder {module}/" if module else "the repository root"
        bad.append(f"{rel}: {where} is not a known module (add its rule to tools/check_layers.py)")
        return
    path = root / rel
    if not path.is_file():
        return  # tracked but deleted in the work tree
    allowed = ALLOWED[module]
    for lineno, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
        e = EMBREE_INCLUDE.match(line)
        if e and rel not in EMBREE_USERS:
            bad.append(f"{rel}:{lineno}: only {', '.join(sorted(EMBREE_USERS))} may include "
                       f"\"{e.group(1)}\" (Embree is reached through render::RayScene)")
        o = OPENCV_INCLUDE.match(line)
        if o and rel not in OPENCV_USERS:
            bad.append(f"{rel}:{lineno}: only {', '.join(sorted(OPENCV_USERS))} may include "
                       f"\"{o.group(1)}\" (OpenCV is reached through optics/calib_camera_in_air.h)")
        p = PCL_INCLUDE.match(line)
        if p and rel not in PCL_USERS:
            bad.append(f"{rel}:{lineno}: only {', '.join(sorted(PCL_USERS))} may include "
                       f"\"{p.group(1)}\" (PCL is reached through slam/coarse_registration.h)")
        m = INCLUDE.match(line)
        if not m:
            continue
        include = m.group(1)
        target = target_module(root, rel, include)
        if target is None:
            bad.append(f"{rel}:{lineno}: cannot resolve \"{include}\" (spell includes from the repository "
                       "root, e.g. \"sim/pose.h\")")
        elif target not in allowed:
            if (rel, include) in TEMPORARY_ALLOWED:
                used_temporary.add((rel, include))
                continue
            bad.append(f"{rel}:{lineno}: {module}/ may not include \"{include}\" "
                       f"(allowed: {', '.join(sorted(allowed))})")


def cxx_files(root: pathlib.Path):
    """(tracked, untracked) C++ files of the tree at root, paths relative to it (shared with check_sizes.py)."""
    listed = git_files(root)
    return listed if listed is not None else (walk_files(root), [])


def main() -> int:
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".").resolve()
    tracked, untracked = cxx_files(root)
    bad, used_temporary = [], set()
    for rel in tracked + untracked:
        check_file(root, rel, bad, used_temporary)
    for rel, include in sorted(TEMPORARY_ALLOWED - used_temporary):
        if (root / rel).is_file():
            bad.append(f"{rel}: stale TEMPORARY_ALLOWED entry for \"{include}\" (the include is gone: delete "
                       "the entry in tools/check_layers.py)")
    for b in bad:
        print(b)
    extra = f" (+{len(untracked)} untracked)" if untracked else ""
    print(f"check_layers: {len(tracked)} files{extra}, {len(bad)} violations")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
