"""One robot of the published-URDF corpus: import, generate, compile, compare.

Called by bench/robots/run.sh (which installs Pinocchio and example-robot-data
in bench/robots/build/venv) as

    python robot.py <modelc> <urdf> <label> <build dir> <workspace root>

and prints one JSON line with what happened (times, op counts, errors,
worst relative differences against Pinocchio). Nothing here is used by CI.

Steps, each timed:

1. import: `modelc import <urdf>` (the URDF unedited), written to
   build/models/<label>.toml; its `[outputs]` are replaced by FK and
   Jacobians of the leaf links the import lists and
   `dynamics = ["mass_matrix", "coriolis", "gravity", "inverse_dynamics"]`,
   f64 only (the robot's links and joints are as imported);
2. generate: `modelc generate --out build/crates/<label> <model>`;
3. compile: `cargo build --release` of that crate with a harness binary
   (the generated module plus `harness.rs`, written here), in one cargo
   target directory shared by all robots (build/target);
4. compare: the harness evaluates every kernel at random states; Pinocchio
   (`buildModelFromUrdf` without a root joint: the same fixed-base tree at
   the root link) gives FK (`updateFramePlacements`), Jacobians
   (`getFrameJacobian`, LOCAL_WORLD_ALIGNED), `crba`,
   `computeCoriolisMatrix`, `computeGeneralizedGravity` and `rnea`. Mimic
   joints are kept independent in Pinocchio and its results reduced to the
   independent coordinates with the constant coupling matrix E
   (q_full = E q + offset: M_r = E^T M E, C_r = E^T C E, g_r = E^T g,
   tau_r = E^T tau(q_full, E qd, E qdd), J_r = J E).

Relative error of an output: max |generated - pinocchio| / max(max
|pinocchio|, 1) over its entries and the states.
"""

import json
import math
import os
import random
import re
import subprocess
import sys
import time
import xml.etree.ElementTree as ET

STATES = int(os.environ.get("STATES", "20"))
TIME_LIMIT = os.environ.get("GEN_TIME_LIMIT", "900")
DYNAMICS = ["mass_matrix", "coriolis", "gravity", "inverse_dynamics"]


def run(cmd, **kw):
    t = time.monotonic()
    p = subprocess.run(cmd, capture_output=True, text=True, **kw)
    return p, time.monotonic() - t


def last_lines(text, n=6):
    lines = [l for l in text.strip().splitlines() if l.strip()]
    return "\n".join(lines[:n])


def outputs_section(toml_text):
    """The imported text with its [outputs] table replaced (FK and Jacobians
    of the frames it lists, the dynamics of DYNAMICS when it had any, f64)."""
    at = toml_text.find("\n[outputs]")
    if at < 0:
        return toml_text, [], False
    head, tail = toml_text[: at + 1], toml_text[at + 1 :]
    def names(key):
        m = re.search(r"^%s\s*=\s*\[(.*?)\]" % key, tail, re.M | re.S)
        return re.findall(r'"((?:[^"\\]|\\.)*)"', m.group(1)) if m else []
    fk = names("fk")
    dynamics = re.search(r"^dynamics\s*=", tail, re.M) is not None
    # the model's precisions live in [model]: f64 only, to halve compile time
    out = "[outputs]\n"
    out += "fk = [%s]\n" % ", ".join('"%s"' % f for f in fk)
    out += "jacobian = [%s]\n" % ", ".join('"%s"' % f for f in names("jacobian"))
    if dynamics:
        out += "dynamics = [%s]\n" % ", ".join('"%s"' % d for d in DYNAMICS)
    return head + out, fk, dynamics


def f64_only(toml_text):
    if re.search(r"^precisions\s*=", toml_text, re.M):
        return re.sub(r"^precisions\s*=.*$", 'precisions = ["f64"]', toml_text, count=1, flags=re.M)
    return toml_text.replace("[model]\n", '[model]\nprecisions = ["f64"]\n', 1)


HARNESS = r"""
use std::io::BufRead;
use std::io::Write;
use %(krate)s::%(module)s::f64 as m;

trait Flat {
    fn flat(&self, out: &mut Vec<f64>);
}
impl Flat for f64 {
    fn flat(&self, out: &mut Vec<f64>) {
        out.push(*self);
    }
}
impl<T: Flat, const K: usize> Flat for [T; K] {
    fn flat(&self, out: &mut Vec<f64>) {
        for x in self {
            x.flat(out);
        }
    }
}

fn put<T: Flat>(w: &mut impl Write, name: &str, x: &T) {
    let mut v = Vec::new();
    x.flat(&mut v);
    let s: Vec<String> = v.iter().map(|x| format!("{x:e}")).collect();
    writeln!(w, "{name} {}", s.join(" ")).unwrap();
}

fn main() {
    let stdout = std::io::stdout();
    let mut w = std::io::BufWriter::new(stdout.lock());
    let names: Vec<String> = m::JOINT_NAMES.iter().map(|s| format!("{s:?}")).collect();
    writeln!(w, "names [{}]", names.join(", ")).unwrap();
    for line in std::io::stdin().lock().lines() {
        let v: Vec<f64> = line.unwrap().split_whitespace().map(|x| x.parse().unwrap()).collect();
        let q: [f64; m::N] = v[..m::N].try_into().unwrap();
        let qd: [f64; m::N] = v[m::N..2 * m::N].try_into().unwrap();
        let qdd: [f64; m::N] = v[2 * m::N..3 * m::N].try_into().unwrap();
        let _ = (&q, &qd, &qdd);
%(calls)s
        writeln!(w, "end").unwrap();
    }
}
"""


def harness_calls(module_text):
    """Calls of every kernel of the f64 module that takes only q, qd, qdd."""
    f64 = module_text.split("pub mod f64 {", 1)[1].split("\npub mod f32 {", 1)[0]
    calls, ops = [], {}
    prev = 0
    for m in re.finditer(r"pub fn (\w+)\((.*?)\)\s*->", f64, re.S):
        name, args = m.group(1), m.group(2)
        counts = re.findall(r"Operation count after CSE: ([\d,]+)", f64[prev : m.start()])
        prev = m.end()
        arg_names = [a.split(":")[0].strip().lstrip("_") for a in args.split(",") if a.strip()]
        # constant kernels (a frame fixed to the root, a Jacobian or mass
        # matrix that does not depend on q) take no arguments
        if any(a not in ("q", "qd", "qdd") for a in arg_names):
            continue
        if counts:
            ops[name] = int(counts[-1].replace(",", ""))
        calls.append('        put(&mut w, "%s", &m::%s(%s));' % (name, name, ", ".join("&" + a for a in arg_names)))
    return "\n".join(calls), ops


def frame_ident(name):
    """The identifier of a frame in kernel names (model_dsl::names::ident
    for ASCII names: letters lower-cased, runs of other characters one `_`)."""
    parts = re.split(r"[^A-Za-z0-9]+", name)
    s = "_".join(p.lower() for p in parts if p)
    return "q" + s if not s or s[0].isdigit() else s


def mimics(urdf):
    """{joint: (mimicked, multiplier, offset)} and joint types of the URDF."""
    root = ET.parse(urdf).getroot()
    out, kinds = {}, {}
    for j in root.findall("joint"):
        kinds[j.get("name")] = j.get("type")
        m = j.find("mimic")
        if m is not None:
            out[j.get("name")] = (m.get("joint"), float(m.get("multiplier", "1")), float(m.get("offset", "0")))
    return out, kinds


def main():
    modelc, urdf, label, build, root = sys.argv[1:6]
    res = {"robot": label, "urdf": urdf}
    models = os.path.join(build, "models")
    crates = os.path.join(build, "crates")
    os.makedirs(models, exist_ok=True)
    os.makedirs(crates, exist_ok=True)

    def done(**kw):
        res.update(kw)
        print(json.dumps(res))
        sys.exit(0)

    # 1. import
    p, t = run([modelc, "--quiet", "import", urdf])
    res["import_s"] = t
    if p.returncode != 0:
        done(stage="import", error=last_lines(p.stderr), code=p.returncode)
    text, fk, dynamics = outputs_section(p.stdout)
    res["leaves"] = len(fk)
    res["dynamics"] = dynamics
    text = f64_only(text)
    model = os.path.join(models, label + ".toml")
    with open(model, "w") as f:
        f.write(text)

    # 2. generate
    crate = os.path.join(crates, label)
    os.makedirs(crate, exist_ok=True)
    p, t = run([modelc, "--quiet", "--time-limit", TIME_LIMIT, "generate", "--prune", "--out", crate, model])
    res["generate_s"] = t
    if p.returncode != 0:
        done(stage="generate", error=last_lines(p.stderr), code=p.returncode)
    lib = open(os.path.join(crate, "src", "lib.rs")).read()
    module = re.search(r"^pub mod (\w+);", lib, re.M).group(1)
    mod_text = open(os.path.join(crate, "src", module + ".rs")).read()
    res["source_bytes"] = len(mod_text)
    calls, ops = harness_calls(mod_text)
    res["ops"] = ops
    krate = "robot_" + re.sub(r"\W", "_", label)
    with open(os.path.join(crate, "Cargo.toml"), "w") as f:
        f.write(
            '[package]\nname = "%s"\nversion = "0.0.0"\nedition = "2021"\npublish = false\n\n'
            "[workspace]\n\n[lib]\npath = \"src/lib.rs\"\n\n"
            '[[bin]]\nname = "%s_check"\npath = "harness.rs"\n\n'
            '[dependencies]\nlibm = "0.2"\nmodelc-runtime = { path = "%s" }\n'
            % (krate, krate, os.path.join(root, "runtime"))
        )
    with open(os.path.join(crate, "harness.rs"), "w") as f:
        f.write(HARNESS % {"krate": krate, "module": module, "calls": calls})
    lock = os.path.join(crate, "Cargo.lock")
    if not os.path.exists(lock):
        with open(os.path.join(root, "Cargo.lock")) as a, open(lock, "w") as b:
            b.write(a.read())

    # 3. compile
    env = dict(os.environ, CARGO_TARGET_DIR=os.path.join(build, "target"))
    # the robot's crate and harness from scratch (its dependencies stay built)
    run(["cargo", "clean", "--release", "--quiet", "--offline", "-p", krate], cwd=crate, env=env)
    p, t = run(["cargo", "build", "--release", "--quiet", "--offline"], cwd=crate, env=env)
    res["compile_s"] = t
    if p.returncode != 0:
        done(stage="compile", error=last_lines(p.stderr, 12), code=p.returncode)
    exe = os.path.join(build, "target", "release", krate + "_check")

    # 4. compare with Pinocchio
    import numpy as np
    import pinocchio as pin

    pm = pin.buildModelFromUrdf(urdf)
    pd = pm.createData()
    mim, kinds = mimics(urdf)
    # the harness's coordinate order
    p0 = subprocess.run([exe], input="", capture_output=True, text=True)
    names = json.loads(p0.stdout.splitlines()[0][len("names "):])
    n = len(names)
    res["n"] = n
    pin_names = list(pm.names)[1:]  # joints 1.. (0 is the universe)
    unknown = [x for x in names if x not in pin_names]
    if unknown:
        done(stage="compare", error="coordinates not in Pinocchio's model: %s" % unknown[:5])
    # coupling: full Pinocchio velocity vector = E qd_ind; position offsets
    nv = pm.nv
    E = np.zeros((nv, n))
    off = np.zeros(nv)
    def resolve(j):
        if j in names:
            return {names.index(j): 1.0}, 0.0
        src, mult, o = mim[j]
        coeffs, o2 = resolve(src)
        return {k: mult * c for k, c in coeffs.items()}, mult * o2 + o
    for ji, jn in enumerate(pin_names, start=1):
        jm = pm.joints[ji]
        if jm.nv == 0:
            continue
        coeffs, o = resolve(jn)
        for k, c in coeffs.items():
            E[jm.idx_v, k] = c
        off[jm.idx_v] = o
    # limits of the independent coordinates (Pinocchio's, from the URDF)
    lo, hi = [], []
    for jn in names:
        jm = pm.joints[pm.getJointId(jn)]
        l, h = pm.lowerPositionLimit[jm.idx_q], pm.upperPositionLimit[jm.idx_q]
        if jm.nq == 2 or not (math.isfinite(l) and math.isfinite(h)) or h - l > 2 * math.pi or h <= l:
            l, h = -math.pi, math.pi
        lo.append(l)
        hi.append(h)
    rng = random.Random(1)
    states = []
    for _ in range(STATES):
        q = [rng.uniform(a, b) for a, b in zip(lo, hi)]
        qd = [rng.uniform(-2, 2) for _ in range(n)]
        qdd = [rng.uniform(-2, 2) for _ in range(n)]
        states.append((q, qd, qdd))
    inp = "".join(" ".join(repr(float(x)) for x in q + qd + qdd) + "\n" for q, qd, qdd in states)
    t0 = time.monotonic()
    p = subprocess.run([exe], input=inp, capture_output=True, text=True)
    res["eval_s"] = time.monotonic() - t0
    if p.returncode != 0:
        done(stage="compare", error="harness: " + last_lines(p.stderr))
    blocks, cur = [], {}
    for line in p.stdout.splitlines()[1:]:
        if line == "end":
            blocks.append(cur)
            cur = {}
        else:
            k, *v = line.split(" ")
            cur[k] = np.array([float(x) for x in v])
    worst = {}

    def note(kind, got, want):
        err = float(np.max(np.abs(got - want))) / max(float(np.max(np.abs(want))), 1.0) if want.size else 0.0
        if not math.isfinite(err):
            err = float("inf")
        if err >= worst.get(kind, (-1.0, ""))[0]:
            worst[kind] = (err, name)

    # kernel suffix (the frame's identifier) -> URDF link name; the import
    # names a link `base` that is not the root `urdf_base`
    frames = {}
    for f in fk:
        frames[frame_ident(f)] = "base" if re.fullmatch(r"urdf_base(_\d+)?", f) else f
    for (q, qd, qdd), got in zip(states, blocks):
        qv, qdv, qddv = np.array(q), np.array(qd), np.array(qdd)
        # full configuration (continuous joints: cos, sin)
        vfull = E @ qv + off
        qf = pin.neutral(pm)
        for ji in range(1, pm.njoints):
            jm = pm.joints[ji]
            if jm.nv == 0:
                continue
            a = vfull[jm.idx_v]
            if jm.nq == 2:
                qf[jm.idx_q], qf[jm.idx_q + 1] = math.cos(a), math.sin(a)
            else:
                qf[jm.idx_q] = a
        vf, af = E @ qdv, E @ qddv
        pin.forwardKinematics(pm, pd, qf)
        pin.updateFramePlacements(pm, pd)
        pin.computeJointJacobians(pm, pd, qf)
        for name, v in got.items():
            if name.startswith("fk_") or name.startswith("jacobian_"):
                link = frames.get(name.split("_", 1)[1], name.split("_", 1)[1])
                fid = [i for i, f in enumerate(pm.frames) if f.name == link]
                fid = [i for i in fid if pm.frames[i].type == pin.FrameType.BODY] or fid
                if not fid:
                    worst.setdefault("missing", (float("inf"), name))
                    continue
                if name.startswith("fk_"):
                    note("fk", v, pd.oMf[fid[0]].homogeneous.flatten())
                else:
                    J = pin.getFrameJacobian(pm, pd, fid[0], pin.ReferenceFrame.LOCAL_WORLD_ALIGNED) @ E
                    note("jacobian", v, J.flatten())
        if "mass_matrix" in got:
            name = "mass_matrix"
            M = pin.crba(pm, pd, qf)
            M = np.triu(M) + np.triu(M, 1).T
            note("M", got[name], (E.T @ M @ E).flatten())
        if "coriolis_matrix" in got:
            name = "coriolis_matrix"
            C = pin.computeCoriolisMatrix(pm, pd, qf, vf)
            note("C", got[name], (E.T @ C @ E).flatten())
        if "coriolis_vector" in got:
            name = "coriolis_vector"
            C = pin.computeCoriolisMatrix(pm, pd, qf, vf)
            note("C", got[name], E.T @ C @ vf)
        if "gravity" in got:
            name = "gravity"
            note("G", got[name], E.T @ pin.computeGeneralizedGravity(pm, pd, qf))
        if "inverse_dynamics" in got:
            name = "inverse_dynamics"
            note("tau", got[name], E.T @ pin.rnea(pm, pd, qf, vf, af))
    res["worst"] = {k: v[0] for k, v in worst.items()}
    res["worst_at"] = {k: v[1] for k, v in worst.items()}
    res["kernels"] = sorted(blocks[0].keys()) if blocks else []
    bad = {k: v for k, v in res["worst"].items() if not (v <= 1e-12)}
    res["stage"] = "ok" if not bad else "mismatch"
    done()


if __name__ == "__main__":
    main()
