"""Writes bench/baselines/RESULTS.md from the harness tables and op counts
left in the build directory by run.sh.

    python3 results_md.py <build_dir> <RESULTS.md> <model>[:derivatives] ...
"""

import datetime
import json
import os
import platform
import re
import subprocess
import sys

# generated kernel(s) <-> CasADi function, for the op-count table
PAIRS = [
    ("mass_matrix", "ne_m", "NE columns"),
    ("coriolis_vector", "ne_cqd", "NE"),
    ("gravity", "ne_g", "NE"),
    ("inverse_dynamics", "ne_id", "NE"),
    ("forward_dynamics", "aba_fd", "ABA"),
    ("mass_matrix+coriolis_matrix+gravity", "lag_mcg", "Lagrangian"),
    ("fk_{frame}", "fk", "product"),
    ("jacobian_{frame}", "jac", "jacobian of the position"),
    ("inverse_dynamics_dq", "ne_id_dq", "jacobian of NE"),
    ("inverse_dynamics_dqd", "ne_id_dqd", "jacobian of NE"),
    ("forward_dynamics_dq", "aba_fd_dq", "jacobian of ABA"),
    ("forward_dynamics_dqd", "aba_fd_dqd", "jacobian of ABA"),
]


def sh(cmd, cwd=None):
    try:
        return subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def ours_counts(root, model):
    out = sh(["cargo", "run", "-q", "-p", "codegen", "--bin", "modelc", "--", "stats", f"models/{model}.toml"], root)
    counts = {}
    for line in out.splitlines():
        m = re.match(r"^(\w+)\s+\d+\s+(\d+)\s+\d+ ops:", line)
        if m:
            counts[m.group(1)] = int(m.group(2))
    return counts


# (kernel, column of the competitor, its name, goal): ratio competitor /
# generated at least `goal`; column 5 is Pinocchio / generated, 7 CasADi / generated
GOALS = [
    ("ID", 5, "Pinocchio", 4.0),
    ("M+C+G", 5, "Pinocchio", 4.0),
    ("M+Cqd+G", 5, "Pinocchio", 4.0),
    ("M+Cqd+G", 7, "CasADi NE", 1.5),
    ("M", 7, "CasADi NE", 1.5),
    ("C qd", 7, "CasADi NE", 1.5),
    ("G", 7, "CasADi NE", 1.5),
    ("ID", 7, "CasADi NE", 1.5),
    ("FD", 7, "CasADi ABA", 1.5),
    ("ID d/dq", 7, "CasADi NE", 1.5),
    ("ID d/dqd", 7, "CasADi NE", 1.5),
    ("FD d/dq", 7, "CasADi ABA", 1.5),
    ("FD d/dqd", 7, "CasADi ABA", 1.5),
    ("M+C+G", 7, "CasADi Lagrangian", 2.0),
    ("ID d/dq+d/dqd", 5, "Pinocchio", 3.0),
    ("FD d/dq+d/dqd", 5, "Pinocchio", 3.0),
]


def goals(table, tag):
    """The goals (ratios competitor / generated) met and missed in one timing table."""
    cells = {}
    for line in table.splitlines()[2:]:
        c = [x.strip() for x in line.strip().strip("|").split("|")]
        cells[(c[0], c[1], c[2])] = c
    models = list(dict.fromkeys(m for m, _, _ in cells))
    runs = sorted({(m, p) for m, p, _ in cells}, key=lambda mp: (models.index(mp[0]), mp[1] == "f32"))
    out = [f"Goals ({tag} flags; ratio competitor / generated, the goal in brackets; **bold**: missed):", "",
           "| kernel | versus | goal | " + " | ".join(f"{m} {p}" for m, p in runs) + " |",
           "|---|---|---:|" + "---:|" * len(runs)]
    for kern, col, who, goal in GOALS:
        row = []
        for m, p in runs:
            c = cells.get((m, p, kern))
            v = c[col] if c else "—"
            if v.endswith("x") and float(v[:-1]) < goal:
                v = f"**{v}**"
            row.append(v)
        out.append(f"| {kern} | {who} | {goal:g}x | " + " | ".join(row) + " |")
    out.append("")
    return out


def main():
    build, dest, specs = sys.argv[1], sys.argv[2], sys.argv[3:]
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(dest))))
    import casadi
    import pinocchio

    cpu = sh(["sh", "-c", "grep -m1 'model name' /proc/cpuinfo | cut -d: -f2"]).strip()
    cores = os.cpu_count()
    when = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    lines = [
        "# Baselines: Pinocchio and CasADi",
        "",
        "Written by `bash bench/baselines/run.sh` (not part of CI; see that script for what it installs).",
        "",
        f"- Date: {when}",
        f"- Machine: {cpu} ({cores} CPU(s) online), {platform.system()} {platform.release()} {platform.machine()}",
        f"- Pinocchio {pinocchio.__version__} (pip wheel `pin`, its C++ headers used header-only, no explicit template instantiation), "
        f"Eigen from `libeigen3-dev`, CasADi {casadi.__version__}",
        f"- Compilers: {sh(['g++', '--version']).splitlines()[0]}; {sh(['rustc', '--version'])}",
    ]
    for tag in ["default", "native"]:
        f = os.path.join(build, f"flags-{tag}.txt")
        if os.path.exists(f):
            flags = open(f).read().strip()
            rust = "-C opt-level=3, codegen-units=1" + (", -C target-cpu=native" if tag == "native" else "")
            lines.append(f"- Flags ({tag} run): gcc/g++ `{flags}` (harness, Pinocchio, CasADi C); rustc `{rust}` (generated kernels, static library)")
    lines += [
        "- The VM (2 vCPUs) is shared with other work, which may run during a run: expect noise of tens of percent on single figures; "
        "the runs are interleaved (every round runs every kernel of every competitor once, order rotated per round) so the noise hits all alike, "
        "and each figure is the median over the rounds.",
        "",
        "Same robot on every side: `export_model` writes the joint tree of the model IR (placements, axes, "
        "bodies with inertia about the centre of mass, rotor inertia, viscous friction, gravity); the harness builds the Pinocchio "
        "model from it and `casadi_gen.py` traces the algorithms from it. Before timing, every competitor's outputs are checked "
        "against the generated kernels at 20 random states (f64: to 1e-9 of each output's largest magnitude; f32: to 1e-3, "
        "against the f64 kernels at the same rounded inputs); the run aborts on a mismatch.",
        "",
        "What is timed (ns per call; ratio = competitor / generated, > 1: the generated kernel is faster):",
        "",
        "- *generated*: the committed kernels of `generated/`, through `extern \"C\"` wrappers (`bench/baselines/ffi/`), "
        "so every call is a real function call; `M+C+G` (with the Coriolis matrix, what passivity-based and adaptive control need) calls `mass_coriolis_matrix_gravity`; "
        "`M+Cqd+G` (with the Coriolis forces `C qd`, what a computed-torque loop needs) calls `mass_coriolis_gravity`; "
        "`ID d/dq+d/dqd` and `FD d/dq+d/dqd` call the kernels returning both partials, `inverse_dynamics_dq_dqd` and "
        "`forward_dynamics_dq_dqd` (their values checked against the two separate derivative kernels).",
        "- *Pinocchio*: `crba` (+ copying the upper triangle down), `computeCoriolisMatrix`, `C qd` = `rnea` with "
        "gravity zero and `qdd = 0`, `computeGeneralizedGravity`, `M+C+G` = the three, `M+Cqd+G` = `crba`, "
        "`nonLinearEffects` and `computeGeneralizedGravity` (`C qd = nle - g`), `rnea` (+ viscous `B qd`), "
        "`aba` (on `tau - B qd`), FK = `forwardKinematics` + `updateFramePlacement`, J = `computeFrameJacobian` "
        "(`LOCAL_WORLD_ALIGNED`), `ID d/dq+d/dqd` = `computeRNEADerivatives` (+ `B` on d/dqd), `FD d/dq+d/dqd` = "
        "`computeABADerivatives` on `tau - B qd` (- `M^-1 B` on d/dqd), both into preallocated matrices: one call "
        "gives all partials (also `M`, resp. `M^-1`), so Pinocchio has no row for a single derivative. Rotor "
        "inertia is `model.armature`. The joint collection is reduced to revolute z, revolute unaligned and mimic "
        "(Pinocchio 4 requires mimic in every collection): the default 25-type collection does not compile "
        "header-only within the VM's memory, and the reduced one shortens Pinocchio's joint dispatch.",
        "- *CasADi*: SX traces in Python, `cse` on, dense outputs, generated C compiled with the flags above: "
        "*NE* = recursive Newton-Euler (Luh-Walker-Paul 3-vector form; `M` by its columns), *ABA* = articulated-body "
        "algorithm, *Lagrangian* = `M` as the Hessian of the kinetic energy, `C` from its Christoffel symbols, `G` as the "
        "gradient of the potential energy; `M+Cqd+G` by NE is its three traces called one after the other; "
        "derivatives are CasADi `jacobian`s of the NE and ABA traces. "
        "The Christoffel `C` alone has no CasADi row (it comes with `M+C+G`).",
        "",
    ]
    lines += [
        "Models: `puma560` (6 DoF), `chain7` (the synthetic 7-DoF chain with full inertias), `barrett_finger` "
        "(finger 3 of the Barrett BH8-282, 2 DoF: the whole hand, `barrett_bh282`, is not run, as its spread joint "
        "`J41` drives the knuckles of fingers 1 and 2 at once, a coordinate shared by two joints, for which "
        "Pinocchio has no joint type).",
        "",
    ]
    if not os.path.exists(os.path.join(build, "table-native.md")):
        lines += ["Not in this run: the `-march=native` build (`run.sh --native`).", ""]
    wall = os.environ.get("WALL_SECONDS")
    if wall:
        built = int(os.environ.get("BUILT_OBJECTS", "0"))
        how = ("with every object file of the CasADi C and of the Pinocchio units cached from an earlier run"
               if built == 0 else
               f"{built} object files of the CasADi C and of the Pinocchio units compiled in it (the longest: the "
               "7-DoF CasADi Lagrangian, 78,000 statements in one function, and the header-only Pinocchio units "
               "at `-O3`)")
        lines += [f"Wall time of this run of `run.sh` up to the tables: {int(wall) // 60} min {int(wall) % 60} s, "
                  f"{how}.", ""]
    for tag in ["default", "native"]:
        f = os.path.join(build, f"table-{tag}.md")
        if os.path.exists(f):
            lines.append(f"### Timings ({tag} flags)")
            lines.append("")
            table = open(f).read().strip()
            lines.append(table)
            lines.append("")
            lines += goals(table, tag)
    lines.append("### Operation counts")
    lines.append("")
    lines.append("Arithmetic operations after CSE. CasADi: the instructions of the SX function (each one statement of its "
                 "generated C): add/sub, mul (incl. `sq`, `twice`), div, negations, sin/cos. Generated: `modelc stats`.")
    lines.append("")
    lines.append("| model | generated kernel | generated ops | CasADi function | CasADi ops (add, mul, div, neg, trig) | CasADi / generated |")
    lines.append("|---|---|---:|---|---:|---:|")
    for spec in specs:
        m = spec.split(":")[0]
        ops = json.load(open(os.path.join(build, f"{m}_casadi_ops.json")))
        frame = json.load(open(os.path.join(build, f"{m}.json")))["frames"][0]["name"]
        ours = ours_counts(root, m)
        for kern, fn, form in PAIRS:
            if fn not in ops:
                continue
            parts = [p.format(frame=frame) for p in kern.split("+")]
            if not all(p in ours for p in parts):
                continue
            o = sum(ours[p] for p in parts)
            c = ops[fn]
            detail = f"{c['total']} ({c['add']}, {c['mul']}, {c['div']}, {c['neg']}, {c['trig']})"
            lines.append(f"| {m} | `{'` + `'.join(parts)}` | {o} | `{fn}` ({form}) | {detail} | {c['total'] / o:.2f} |")
    lines.append("")
    with open(dest, "w") as fh:
        fh.write("\n".join(lines))


if __name__ == "__main__":
    main()
