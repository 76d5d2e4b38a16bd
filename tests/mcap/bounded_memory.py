#!/usr/bin/env python3
"""The export streams (mcap/export.h): its peak memory does not grow with the run's length.
    bounded_memory.py SEATWIN RUN_DIR WORK_DIR
Exports RUN_DIR and a synthetic run of 3 copies of it back to back (make_long_run.py), each in its own child
process, and compares their peak resident sets (getrusage of the child): the long export may use at most
24 MiB more than the short one (an export that holds the run in memory needs about 3 x the run's size more:
for tests/mcap's harbour run ≈ 50 MiB)."""
import pathlib
import resource
import shutil
import subprocess
import sys

HERE = pathlib.Path(__file__).resolve().parent


def peak_rss_kib(cmd):
    # a fresh child per measurement: ru_maxrss of RUSAGE_CHILDREN is the largest child so far, so measure the
    # short export first (the smaller) and the long one second
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss


def main(argv):
    seatwin, run, work = argv[1], pathlib.Path(argv[2]), pathlib.Path(argv[3])
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    subprocess.run([sys.executable, str(HERE / "make_long_run.py"), str(run), str(work / "long"), "3"], check=True)
    short = peak_rss_kib([seatwin, "export", "mcap", str(run), "--out", str(work / "short.mcap")])
    long = peak_rss_kib([seatwin, "export", "mcap", str(work / "long"), "--out", str(work / "long.mcap")])
    sizes = [(work / f).stat().st_size >> 20 for f in ("short.mcap", "long.mcap")]
    print(f"peak RSS: {short >> 10} MiB exporting {sizes[0]} MiB, {long >> 10} MiB exporting {sizes[1]} MiB")
    shutil.rmtree(work)
    return 0 if long - short <= 24 * 1024 else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
