"""Writes bench/robots/RESULTS.md and the "Published robots" section of
BENCHMARKS.md from bench/robots/build/results.jsonl (run.sh calls it).

    python table.py <results.jsonl> <RESULTS.md> <BENCHMARKS.md>

The section runs from its heading to the next `## ` heading (or the end of
the file); the other sections are kept as they are. `report` (bench/src/bin/
report.rs) keeps this section when it rewrites BENCHMARKS.md.
"""

import datetime
import json
import os
import platform
import re
import sys

HEADING = "## Published robots: example-robot-data against Pinocchio (optional, not in CI)"
BOUND = 1e-12


def fmt_s(s):
    if s is None:
        return "—"
    if s < 1:
        return "%.0f ms" % (s * 1e3)
    if s < 100:
        return "%.1f s" % s
    return "%.0f s" % s


def thousands(n):
    return "{:,}".format(n)


def ops_summary(ops):
    fk = sum(v for k, v in ops.items() if k.startswith("fk_"))
    jac = sum(v for k, v in ops.items() if k.startswith("jacobian_"))
    parts = ["FK %s" % thousands(fk), "J %s" % thousands(jac)]
    for k, short in [("mass_matrix", "M"), ("coriolis_vector", "Cqd"), ("coriolis_matrix", "C"),
                     ("gravity", "G"), ("inverse_dynamics", "ID")]:
        if k in ops:
            parts.append("%s %s" % (short, thousands(ops[k])))
    return ", ".join(parts)


def one_line(text, limit=260):
    # the first message, its location (paths from the package's robots/ folder)
    text = re.sub(r"\S*/example-robot-data/robots/", "", text or "")
    lines = [l.strip() for l in text.splitlines()]
    keep = [l for l in lines if l.startswith("error") or l.startswith("-->") or l.startswith("|") and "^" in l]
    t = " ".join(keep[:3]) if keep else " ".join(lines)
    t = " ".join(t.split())
    t = t.replace("|", "\\|")
    return t if len(t) <= limit else t[: limit - 3] + "..."


def status(r):
    st = r.get("stage")
    if st == "ok":
        return "pass"
    if st == "mismatch":
        return "**mismatch**"
    return "**fails: %s**" % st


def main():
    results_path, out_md, bench_md = sys.argv[1:4]
    rows = [json.loads(l) for l in open(results_path) if l.strip()]
    rows.sort(key=lambda r: (r.get("n") or 10**6, r.get("label", "")))
    passed = sum(1 for r in rows if r.get("stage") == "ok")
    lines = []
    lines.append(
        "Written by `bash bench/robots/run.sh` (not part of CI; it installs `pin` 4.1.0 and "
        "`example-robot-data` 6.0.0 with pip into a venv under `bench/robots/build/`).\n"
    )
    lines.append("- Date: %s" % datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"))
    cpu = platform.machine()
    try:
        cpu = next(l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name"))
    except (OSError, StopIteration):
        pass
    lines.append("- Machine: %s, %d CPU(s) online, %s %s %s" % (cpu, os.cpu_count(), platform.system(),
                                                                platform.release(), platform.machine()))
    lines.append("- Pinocchio %s (Python bindings of the `pin` wheel) as the reference" % os.environ.get("PIN_VERSION", "?"))
    lines.append("- %d of the package's URDFs run, %d pass (every output within %g of Pinocchio, relative to "
                 "max(max |reference entry|, 1) per output and state)" % (len(rows), passed, BOUND))
    lines.append("")
    lines.append(
        "Each URDF is imported unedited (`modelc import`), its outputs set to FK and geometric Jacobians of "
        "the leaf links the import lists and `dynamics = [\"mass_matrix\", \"coriolis\", \"gravity\", "
        "\"inverse_dynamics\"]` (f64), generated with `modelc --time-limit 900 generate` (default node limit) "
        "into a crate of its own, compiled with `cargo build --release` (one target dir shared by all robots, "
        "so the dependencies are built once; the time is the robot's crate and harness), and every kernel is "
        "evaluated by a harness binary at 20 random states within the joint limits and compared with "
        "Pinocchio's `buildModelFromUrdf` (no root joint) at the same states. **Floating-base robots** "
        "(legged robots, humanoids, flying bases) **are compared as fixed-base trees at their root link**: "
        "modelc imports a URDF's root link as fixed on the base (a URDF has no floating joint unless it "
        "declares one), and Pinocchio without a root joint builds the same tree. Mimic joints are couplings "
        "in modelc; Pinocchio's model keeps them as joints and its results are reduced to the independent "
        "coordinates (`E^T M E`, ...). *coords*: independent coordinates (mimic joints excluded); *leaves*: "
        "FK/Jacobian frames; *ops*: after CSE, from each kernel's documentation (FK and J summed over the "
        "leaves); *worst rel. error*: the largest over FK, J, M, C qd and C, G, tau."
    )
    lines.append("")
    lines.append("| robot | coords | leaves | import | generate | compile | ops (after CSE) | worst rel. error | result |")
    lines.append("|---|---:|---:|---:|---:|---:|---|---:|---|")
    for r in rows:
        worst = r.get("worst") or {}
        w = max(worst.values()) if worst else None
        if w is not None:
            kind = max(worst, key=lambda k: worst[k])
            werr = "%.1e (%s)" % (w, kind)
        else:
            werr = "—"
        st = status(r)
        if r.get("error"):
            st += ": " + one_line(r["error"])
        elif r.get("stage") == "mismatch":
            bad = sorted(k for k, v in worst.items() if not (v <= BOUND))
            st += ": " + ", ".join("%s in `%s`" % (k, r.get("worst_at", {}).get(k, "?")) for k in bad)
        lines.append(
            "| `%s` | %s | %s | %s | %s | %s | %s | %s | %s |"
            % (
                r.get("label", r.get("robot")),
                r.get("n", "—"),
                r.get("leaves", "—"),
                fmt_s(r.get("import_s")),
                fmt_s(r.get("generate_s")),
                fmt_s(r.get("compile_s")),
                ops_summary(r.get("ops") or {}) if r.get("ops") else "—",
                werr,
                st,
            )
        )
    notes = os.path.join(os.path.dirname(os.path.abspath(out_md)), "NOTES.md")
    body = "\n".join(lines) + "\n"
    if os.path.exists(notes):
        body += "\n" + open(notes).read().strip() + "\n"
    with open(out_md, "w") as f:
        f.write("# Published robots: example-robot-data against Pinocchio\n\n" + body)
    section = (
        HEADING + "\n\n"
        "`bash bench/robots/run.sh` (or `bash bench/robots/run.sh panda ur5` for some of them) runs every URDF "
        "of the `example-robot-data` package through `modelc` and compares the compiled kernels with "
        "Pinocchio; it writes [`bench/robots/RESULTS.md`](bench/robots/RESULTS.md), copied here.\n\n" + body + "\n"
    )
    md = open(bench_md).read()
    at = md.find(HEADING)
    if at < 0:
        # before the microcontroller section, or at the end
        mcu = md.find("## Microcontrollers")
        at = mcu if mcu >= 0 else len(md)
        end = at
        if not md[:at].endswith("\n\n"):
            section = "\n" + section
    else:
        nxt = md.find("\n## ", at + len(HEADING))
        end = len(md) if nxt < 0 else nxt + 1
    with open(bench_md, "w") as f:
        f.write(md[:at] + section + md[end:])


if __name__ == "__main__":
    main()
