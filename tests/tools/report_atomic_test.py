#!/usr/bin/python3
"""tools/report/make_report.py writes each report file whole or not at all (issue 25, docs/reliability.md).

A run directory with a truth and a DR track is reported freely (every PNG and index.html complete), then reported
again, as `seatwin eval` re-renders a finished run, under a file-size limit (RLIMIT_FSIZE with SIGXFSZ ignored:
every write past the limit fails with EFBIG, as a full disk fails with ENOSPC). The limited run must fail, leave
no temporary, and leave every file of the first report byte for byte: a failed write never replaces a complete
file. Writing in place (matplotlib's savefig on the final path: the file is truncated on open, and Pillow
removes it when the write fails) loses the first report's PNGs and fails the test.
"""
import pathlib
import resource
import signal
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "tools/report/make_report.py"
IEND = b"IEND\xaeB`\x82"


def make_run(run):
    (run / "truth").mkdir(parents=True)
    (run / "est").mkdir()
    rows = [f"{0.5 * i:.1f} {0.3 * i:.3f} {2.0 + 0.01 * i * i:.3f} -10.0 0 0 0 1" for i in range(400)]
    (run / "truth/trajectory.tum").write_text("\n".join(rows) + "\n")
    rows = [f"{0.5 * i:.1f} {0.3 * i + 0.002 * i:.3f} {2.0 + 0.01 * i * i:.3f} -10.0 0 0 0 1" for i in range(400)]
    (run / "est/dr.tum").write_text("\n".join(rows) + "\n")
    (run / "metrics.json").write_text('{"dr.ate_rmse_m": 0.4}\n')
    (run / "manifest.json").write_text('{"scenario_name": "report_atomic", "random_seed": 1}\n')


def report(run, limit_bytes=None):
    def limit():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit_bytes, limit_bytes))

    return subprocess.run(["/usr/bin/python3", str(SCRIPT), str(run)], capture_output=True, text=True,
                          preexec_fn=limit if limit_bytes else None).returncode


def check_complete(out):
    bad = []
    for f in sorted(out.iterdir()):
        data = f.read_bytes()
        if f.name.endswith(".tmp") or f.name.startswith("."):
            bad.append(f"{f.name}: a temporary left behind")
        elif f.suffix == ".png" and not data.endswith(IEND):
            bad.append(f"{f.name}: truncated PNG ({len(data)} bytes)")
        elif f.suffix == ".html" and not data.rstrip().endswith(b"</html>"):
            bad.append(f"{f.name}: truncated page ({len(data)} bytes)")
    return bad


def main():
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        run = pathlib.Path(tmp, "run")
        make_run(run)
        if report(run) != 0:
            failures.append("the free report failed")
        first = {p.name: p.read_bytes() for p in (run / "report").iterdir()}
        pngs = sorted(n for n in first if n.endswith(".png"))
        if not pngs or "index.html" not in first:
            failures.append(f"the free report wrote {sorted(first)}")
        failures += ["free: " + b for b in check_complete(run / "report")]
        # a limit below the smallest PNG: every figure's write fails part-way
        smallest = min(len(first[n]) for n in pngs) if pngs else 20000
        if report(run, limit_bytes=smallest // 2) == 0:
            failures.append("the report under a file-size limit claimed success")
        failures += ["limited: " + b for b in check_complete(run / "report")]
        for name, data in first.items():
            path = run / "report" / name
            if not path.exists():
                failures.append(f"limited: the first report's {name} is gone")
            elif path.read_bytes() != data:
                failures.append(f"limited: the first report's {name} was changed")
        print(f"first report: {sorted(first)}; after the limited re-render: "
              f"{sorted(p.name for p in (run / 'report').iterdir())}")
    for f in failures:
        print("FAIL:", f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
