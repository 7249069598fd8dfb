"""Writes bench/baselines/RESULTS.md from the harness tables, value-check
errors and op counts left in the build directory by run.sh.

    python3 results_md.py <build_dir> <RESULTS.md> <model>[:derivatives|:urdf] ...

Shipped models (`:derivatives` or none) and URDF-derived ones (`:urdf`)
get goal tables of their own (their CasADi baselines trace different
algorithms).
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


def module_counts(module):
    """Op counts after CSE of a generated module's f64 kernels, from their
    documentation (the count `modelc stats` prints)."""
    text = open(module).read()
    f64 = text.split("pub mod f64 {", 1)[1].split("\npub mod f32 {", 1)[0]
    counts, prev = {}, 0
    for m in re.finditer(r"pub fn (\w+)\(", f64):
        found = re.findall(r"Operation count after CSE: ([\d,]+)", f64[prev : m.start()])
        prev = m.end()
        if found:
            counts[m.group(1)] = int(found[-1].replace(",", ""))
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
# the same goals for the URDF-derived models, whose CasADi baselines are
# Pinocchio's own algorithms traced (every dynamics kernel at least 1.5x)
URDF_GOALS = [
    ("ID", 5, "Pinocchio", 4.0),
    ("M+C+G", 5, "Pinocchio", 4.0),
    ("M+Cqd+G", 5, "Pinocchio", 4.0),
    ("ID d/dq+d/dqd", 5, "Pinocchio", 3.0),
    ("FD d/dq+d/dqd", 5, "Pinocchio", 3.0),
    ("M", 7, "CasADi Pinocchio CRBA", 1.5),
    ("C qd", 7, "CasADi Pinocchio RNEA", 1.5),
    ("G", 7, "CasADi Pinocchio RNEA", 1.5),
    ("ID", 7, "CasADi Pinocchio RNEA", 1.5),
    ("FD", 7, "CasADi Pinocchio ABA", 1.5),
    ("M+C+G", 7, "CasADi Pinocchio CRBA + Coriolis + RNEA", 1.5),
    ("M+Cqd+G", 7, "CasADi Pinocchio CRBA + RNEA", 1.5),
    ("ID d/dq", 7, "CasADi jacobian of Pinocchio RNEA", 1.5),
    ("ID d/dqd", 7, "CasADi jacobian of Pinocchio RNEA", 1.5),
    ("FD d/dq", 7, "CasADi jacobian of Pinocchio ABA", 1.5),
    ("FD d/dqd", 7, "CasADi jacobian of Pinocchio ABA", 1.5),
]


def goals(table, tag, models, goal_list, title):
    """The goals (ratios competitor / generated) met and missed in one timing
    table, for `models`, with a verdict per goal."""
    cells = {}
    for line in table.splitlines()[2:]:
        c = [x.strip() for x in line.strip().strip("|").split("|")]
        cells[(c[0], c[1], c[2])] = c
    runs = [(m, p) for m in models for p in ["f64", "f32"] if any(k[:2] == (m, p) for k in cells)]
    out = [f"{title} ({tag} flags; ratio competitor / generated; **bold**: below the goal; "
           "—: no such competitor row):", "",
           "| kernel | versus | goal | " + " | ".join(f"{m} {p}" for m, p in runs) + " | verdict |",
           "|---|---|---:|" + "---:|" * len(runs) + "---|"]
    summary_met, summary_missed, summary_absent = [], [], []
    for kern, col, who, goal in goal_list:
        row, missed, absent = [], [], []
        for m, p in runs:
            c = cells.get((m, p, kern))
            v = c[col] if c else "—"
            if v.endswith("x") and float(v[:-1]) < goal:
                missed.append(f"{m} {p}")
                v = f"**{v}**"
            elif not v.endswith("x"):
                absent.append(f"{m} {p}")
            row.append(v)
        label = f"{kern} vs {who} >= {goal:g}x"
        if len(absent) == len(runs):
            verdict = "not measured"
            summary_absent.append(label)
        else:
            verdict = "met" if not missed else "missed: " + ", ".join(missed)
            if absent:
                verdict += " (not measured: " + ", ".join(absent) + ")"
            (summary_missed if missed else summary_met).append(label)
        out.append(f"| {kern} | {who} | {goal:g}x | " + " | ".join(row) + f" | {verdict} |")
    out.append("")
    out.append(f"In short: {len(summary_met)} of {len(goal_list)} goals met wherever measured"
               + (f" ({'; '.join(summary_met)})" if summary_met else "")
               + (f"; missed somewhere: {'; '.join(summary_missed)}" if summary_missed else "")
               + (f"; not measured: {'; '.join(summary_absent)}" if summary_absent else "") + ".")
    out.append("")
    return out


def checks(build, tag, models):
    """The largest relative difference of the value checks, per model and
    competitor (f64 and f32), from the harness's checks file."""
    f = os.path.join(build, f"checks-{tag}.tsv")
    if not os.path.exists(f):
        return []
    worst = {}
    for line in open(f):
        m, p, kern, who, err = line.rstrip("\n").split("\t")
        comp = "generated (pair kernels)" if who == "generated" else ("Pinocchio" if who == "Pinocchio" else "CasADi")
        key = (m, p, comp)
        e = float(err)
        if e >= worst.get(key, (-1.0, ""))[0]:
            worst[key] = (e, kern)
    out = ["Value checks (largest |difference| / max |reference| over the 20 states and the outputs of each kernel; "
           "reference: the generated f64 kernel; the kernel where it is reached in brackets):", "",
           "| model | Pinocchio f64 | CasADi f64 | Pinocchio f32 | CasADi f32 |", "|---|---:|---:|---:|---:|"]
    for m in models:
        row = []
        for p in ["f64", "f32"]:
            for comp in ["Pinocchio", "CasADi"]:
                e = worst.get((m, p, comp))
                row.append(f"{e[0]:.1e} ({e[1]})" if e else "—")
        out.append(f"| {m} | {row[0]} | {row[1]} | {row[2]} | {row[3]} |")
    out.append("")
    return out


def main():
    build, dest, specs = sys.argv[1], sys.argv[2], sys.argv[3:]
    shipped = [sp.split(":")[0] for sp in specs if not sp.endswith(":urdf")]
    urdf = [sp.split(":")[0] for sp in specs if sp.endswith(":urdf")]
    urdf_info = {m: json.load(open(os.path.join(build, f"{m}_urdf.json"))) for m in urdf}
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
        f"- Pinocchio {pinocchio.__version__} (pip wheel `pin`, its C++ headers used header-only, no explicit template instantiation; "
        "its URDF parser library for the URDF-derived models), "
        f"Eigen from `libeigen3-dev`, CasADi {casadi.__version__}; the URDFs of `example-robot-data` 6.0.0",
        f"- Compilers: {sh(['g++', '--version']).splitlines()[0]}; {sh(['rustc', '--version'])}",
    ]
    for tag in ["default", "native"]:
        f = os.path.join(build, f"flags-{tag}.txt")
        if os.path.exists(f):
            flags = open(f).read().strip()
            rust = "-C opt-level=3, codegen-units=1" + (", -C target-cpu=native" if tag == "native" else "")
            note = ("; the URDF-derived models' Pinocchio units with `-DEIGEN_MAX_ALIGN_BYTES=16`, the Eigen alignment of "
                    "the wheel's URDF parser library, which shares their model" if tag == "native" else "")
            lines.append(f"- Flags ({tag} run): gcc/g++ `{flags}` (harness, Pinocchio, CasADi C{note}); rustc `{rust}` (generated kernels, static library)")
    lines += [
        "- The VM (2 vCPUs) is shared with other work, which may run during a run: expect noise of tens of percent on single figures; "
        "the runs are interleaved (every round runs every kernel of every competitor once, order rotated per round) so the noise hits all alike, "
        "and each figure is the median over the rounds.",
        "",
        "Same robot on every side. Shipped models: `export_model` writes the joint tree of the model IR (placements, axes, "
        "bodies with inertia about the centre of mass, rotor inertia, viscous friction, gravity); the harness builds the Pinocchio "
        "model from it and `casadi_gen.py` traces the algorithms from it. URDF-derived models: the URDF file, unedited, is "
        "the one source: `modelc import` and `modelc generate` make the generated kernels, the harness builds Pinocchio's model "
        "from the file with Pinocchio's URDF parser (`pinocchio::urdf::buildModel`, fixed base, mimic joints as mimic "
        "joints), and `trace_urdf` traces Pinocchio's own algorithms on that model in CasADi. The harness checks explicitly "
        "that Pinocchio's velocity coordinates are the generated kernels' joints, by name and in the same order (it aborts "
        "otherwise); the base frame is the URDF's root link on both sides; FK and J are of the link's body frame; a "
        "continuous joint (the Jaco's joints 1, 4 and 6), an angle for the generated kernels, is (cos, sin) in Pinocchio's "
        "configuration, made once per state outside the timed calls; URDF `<dynamics>` damping is used by neither side "
        "(modelc imports it as a comment; Pinocchio's `rnea` and `aba` ignore `model.damping`). "
        "Before timing, every competitor's outputs are checked "
        "against the generated kernels at 20 random states within the joint limits (f64: to 1e-12 of each output's largest "
        "magnitude; f32: to 1e-3, against the f64 kernels at the same rounded inputs); the run aborts on a mismatch, and the "
        "largest differences found are in the table below the timings.",
        "",
        "What is timed (ns per call; ratio = competitor / generated, > 1: the generated kernel is faster):",
        "",
        "- *generated*: the committed kernels of `generated/` (shipped models) or the kernels `modelc generate` writes "
        "from the imported URDF into `bench/baselines/build/urdf/gen/` (URDF-derived models: outputs FK and J of the tool "
        "frame and the dynamics below, both precisions), through `extern \"C\"` wrappers (`bench/baselines/ffi/`), "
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
        "inertia is `model.armature`. For the shipped models the joint collection is reduced to revolute z, revolute "
        "unaligned and mimic (Pinocchio 4 requires mimic in every collection), which shortens Pinocchio's joint dispatch; "
        "the URDF-derived models use Pinocchio's default collection, the one its URDF parser builds (a mimic joint cannot "
        "be carried over to another collection), compiled in units of their own. Pinocchio 4.1's `aba`, "
        "`computeCoriolisMatrix`, Cholesky and analytical derivatives assert that the model has no mimic joint, so the "
        "Panda (its second finger mimics the first, as in the URDF) has no Pinocchio C, M+C+G, FD or derivative rows.",
        "- *CasADi*: SX traces in Python, `cse` on, dense outputs, generated C compiled with the flags above: "
        "*NE* = recursive Newton-Euler (Luh-Walker-Paul 3-vector form; `M` by its columns), *ABA* = articulated-body "
        "algorithm, *Lagrangian* = `M` as the Hessian of the kinetic energy, `C` from its Christoffel symbols, `G` as the "
        "gradient of the potential energy; `M+Cqd+G` by NE is its three traces called one after the other; "
        "derivatives are CasADi `jacobian`s of the NE and ABA traces. "
        "The Christoffel `C` alone has no CasADi row (it comes with `M+C+G`). "
        "For the URDF-derived models, the CasADi forms are *Pinocchio's own algorithms* run on `casadi::SX` "
        "(`pinocchio/autodiff/casadi.hpp`, C++; the pip wheel has no Python CasADi bindings) on the model its URDF "
        "parser builds: *Pinocchio CRBA* (`crba`), *Pinocchio RNEA* (`rnea`; `computeGeneralizedGravity` for G), "
        "*Pinocchio ABA* (`aba`), *Pinocchio CRBA + Coriolis + RNEA* (`crba`, `computeCoriolisMatrix` and "
        "`computeGeneralizedGravity` in one function) and `forwardKinematics`, `computeFrameJacobian` for FK and J; "
        "derivatives are CasADi `jacobian`s of the RNEA and ABA traces. The Panda has no CasADi ABA or Coriolis-matrix "
        "trace (the same asserts).",
        "",
    ]
    lines += [
        "Models: `puma560` (6 DoF), `chain7` (the synthetic 7-DoF chain with full inertias), `barrett_finger` "
        "(finger 3 of the Barrett BH8-282, 2 DoF: the whole hand, `barrett_bh282`, is not run, as its spread joint "
        "`J41` drives the knuckles of fingers 1 and 2 at once, a coordinate shared by two joints, for which "
        "Pinocchio has no joint type).",
        "",
    ]
    if urdf:
        desc = {
            "panda": "the Franka Emika Panda with its hand, `panda_description/urdf/panda.urdf`: 7 arm joints and the "
                     "finger joint, the second finger mimicking the first (8 coordinates); frame `panda_hand_tcp`",
            "kinova": "the Kinova Jaco 2 (`j2s6s200`, 6 DoF, fingers fixed), `kinova_description/robots/kinova.urdf`, "
                      "joints 1, 4 and 6 continuous; frame `j2s6s200_end_effector` (`example-robot-data` 6.0.0 ships "
                      "no Kinova Gen3: this is its only Kinova arm)",
            "ur5": "the Universal Robots UR5, `ur_description/urdf/ur5_robot.urdf` (6 DoF); frame `tool0`",
            "xarm7": "the UFactory xArm7, `xarm_description/urdf/xarm7.urdf` (7 DoF; robot name `UF_ROBOT`, "
                     "module `uf_robot`); frame `link_eef`",
        }
        items = [f"`{m}` ({desc.get(m, urdf_info[m]['frame'])})" for m in urdf]
        lines += ["URDF-derived models, from the `example-robot-data` 6.0.0 pip package, each URDF imported unedited: "
                  + "; ".join(items) + ".", ""]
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
            if shipped:
                lines += goals(table, tag, shipped, GOALS, "Goals, shipped models")
            if urdf:
                lines += goals(table, tag, urdf, URDF_GOALS, "Goals, URDF-derived arms")
            lines += checks(build, tag, shipped + urdf)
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
        if m in urdf_info:
            frame = re.sub(r"[^A-Za-z0-9]+", "_", urdf_info[m]["frame"]).strip("_").lower()
            ours = module_counts(urdf_info[m]["module"])
        else:
            frame = json.load(open(os.path.join(build, f"{m}.json")))["frames"][0]["name"]
            ours = ours_counts(root, m)
        forms = {}
        if m in urdf_info:
            for line in open(os.path.join(build, f"{m}_casadi_fns.txt")):
                key, _, form = line.strip().partition(" ")
                forms[key] = ("jacobian of " if key.endswith(("_dq", "_dqd")) else "") + form
        for kern, fn, form in PAIRS:
            form = forms.get(fn, form)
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
