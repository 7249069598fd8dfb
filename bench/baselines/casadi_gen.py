"""CasADi side of the baselines: trace the rigid-body algorithms of one
exported model (the JSON of `export_model`) in CasADi SX, generate C for
each, and write the model's numbers as a C++ header for the harness.

    python3 casadi_gen.py <model.json> <out_dir> [--derivatives]

Functions (each one SX function with CasADi's CSE on and dense outputs,
column-major as CasADi writes them, generated to
`<out_dir>/<model>_casadi_<f64|f32>.c` with `casadi_real` double or float,
named `<model>_casadi_<prec>_<kernel>`), all with the conventions of the
generated kernels (`tau = M qdd + C qd + G + viscous qd`, rotor inertia
on the diagonal of `M`):

* `ne_*`: recursive Newton-Euler in the 3-vector form of Luh, Walker and
  Paul (1980; Craig, "Introduction to Robotics", sec. 6.5), in each joint's
  own frame, gravity as a base acceleration: `ne_id` (tau), `ne_m` (M by
  columns, `qdd = e_k`, no velocity or gravity), `ne_g` (G), `ne_cqd`
  (C qd, no gravity);
* `aba_fd`: the articulated-body algorithm (Featherstone, "Rigid Body
  Dynamics Algorithms", 2008, sec. 7.3) in 6D spatial algebra;
* `lag_mcg`: the Lagrangian form: `M` the Hessian of the kinetic energy in
  `qd`, `C` from the Christoffel symbols of the first kind of `M`
  (`C[k][j] = sum_i c_ijk qd_i`, Spong, Hutchinson & Vidyasagar, sec. 7.3),
  `G` the gradient of the potential energy;
* `fk`, `jac`: the pose of the listed frame and its geometric Jacobian
  (linear rows first, base frame);
* with `--derivatives`: `ne_id_dq`, `ne_id_dqd`, `aba_fd_dq`, `aba_fd_dqd`
  (CasADi's `jacobian` of the traced `ne_id` and `aba_fd`).

Also writes `<out_dir>/<model>_casadi_ops.json`: per function the
arithmetic operations of its instruction list (each becomes one statement
of the generated C): add/sub, mul (`sq` and `twice` count as one), div,
neg, trig (`sin`, `cos`), other.
"""

import json
import sys

import casadi as ca


def rz(c, s):
    return ca.vertcat(ca.horzcat(c, -s, 0), ca.horzcat(s, c, 0), ca.horzcat(0, 0, 1))


def skew(v):
    return ca.vertcat(
        ca.horzcat(0, -v[2], v[1]), ca.horzcat(v[2], 0, -v[0]), ca.horzcat(-v[1], v[0], 0)
    )


class Tree:
    """The joint tree of the JSON, with SX rotations per joint at `q`."""

    def __init__(self, d):
        self.d = d
        self.n = d["n"]
        self.joints = d["joints"]
        self.g = ca.DM(d["gravity"])
        self.rotor = d["rotor_inertia"]
        self.viscous = d["viscous"]
        if any(c != 0.0 for c in d["coulomb"]):
            raise SystemExit("Coulomb friction is not modelled by the baselines")

    def local(self, q):
        """Per joint: rotation E (child axes in parent axes), origin p in parent, axis z."""
        out = []
        for j in self.joints:
            qi = q[j["q_index"]] * j["axis_sign"]
            r = ca.DM(j["rotation"]) @ rz(ca.cos(qi), ca.sin(qi))
            out.append((r, ca.DM(j["translation"]), ca.DM([0, 0, j["axis_sign"]])))
        return out

    def world(self, q):
        """Per joint: rotation and origin in the base frame."""
        loc = self.local(q)
        out = []
        for j, (r, p, _) in zip(self.joints, loc):
            if j["parent"] < 0:
                out.append((r, p))
            else:
                rp, pp = out[j["parent"]]
                out.append((rp @ r, pp + rp @ p))
        return out


def rnea(t, q, qd, qdd, gravity):
    """Luh-Walker-Paul Newton-Euler (3-vectors, own-frame coordinates)."""
    loc = t.local(q)
    n = len(t.joints)
    w, dw, a = [None] * n, [None] * n, [None] * n
    f, m = [None] * n, [None] * n
    a0 = -t.g if gravity else ca.DM.zeros(3)
    for i, j in enumerate(t.joints):
        r, p, z = loc[i]
        rt = r.T
        k = j["q_index"]
        if j["parent"] < 0:
            wp, dwp, ap = ca.DM.zeros(3), ca.DM.zeros(3), a0
        else:
            wp, dwp, ap = w[j["parent"]], dw[j["parent"]], a[j["parent"]]
        w[i] = rt @ wp + z * qd[k]
        dw[i] = rt @ dwp + ca.cross(rt @ wp, z * qd[k]) + z * qdd[k]
        a[i] = rt @ (ca.cross(dwp, p) + ca.cross(wp, ca.cross(wp, p)) + ap)
        c = ca.DM(j["com"])
        ic = ca.DM(j["inertia"])
        ac = a[i] + ca.cross(dw[i], c) + ca.cross(w[i], ca.cross(w[i], c))
        fi = j["mass"] * ac
        f[i] = fi
        m[i] = ic @ dw[i] + ca.cross(w[i], ic @ w[i]) + ca.cross(c, fi)
    tau = [0] * t.n
    for i in reversed(range(n)):
        j = t.joints[i]
        r, p, z = loc[i]
        tau[j["q_index"]] = tau[j["q_index"]] + ca.dot(m[i], z)
        if j["parent"] >= 0:
            pi = j["parent"]
            rf = r @ f[i]
            f[pi] = f[pi] + rf
            m[pi] = m[pi] + r @ m[i] + ca.cross(p, rf)
    return ca.vertcat(*tau)


def drive(t, qd, qdd):
    return ca.vertcat(*[t.rotor[k] * qdd[k] + t.viscous[k] * qd[k] for k in range(t.n)])


def spatial_inertia(j):
    m = j["mass"]
    c = ca.DM(j["com"])
    cx = skew(c)
    top = ca.horzcat(ca.DM(j["inertia"]) + m * cx @ cx.T, m * cx)
    bot = ca.horzcat(m * cx.T, m * ca.DM.eye(3))
    return ca.vertcat(top, bot)


def crm(v):
    wx, vx = skew(v[0:3]), skew(v[3:6])
    return ca.vertcat(ca.horzcat(wx, ca.DM.zeros(3, 3)), ca.horzcat(vx, wx))


def crf(v):
    return -crm(v).T


def aba(t, q, qd, tau):
    """Featherstone's articulated-body algorithm, spatial vectors [angular; linear]."""
    loc = t.local(q)
    n = len(t.joints)
    xs, ss, vs, cs, ia, pa = [], [], [], [], [], []
    for i, j in enumerate(t.joints):
        r, p, z = loc[i]
        e = r.T
        x = ca.vertcat(
            ca.horzcat(e, ca.DM.zeros(3, 3)), ca.horzcat(-e @ skew(p), e)
        )
        s = ca.vertcat(z, ca.DM.zeros(3))
        k = j["q_index"]
        vj = s * qd[k]
        v = vj if j["parent"] < 0 else x @ vs[j["parent"]] + vj
        c = crm(v) @ vj
        inertia = spatial_inertia(j)
        xs.append(x)
        ss.append(s)
        vs.append(v)
        cs.append(c)
        ia.append(inertia)
        pa.append(crf(v) @ inertia @ v)
    us, ds, uu = [None] * n, [None] * n, [None] * n
    for i in reversed(range(n)):
        j = t.joints[i]
        k = j["q_index"]
        u_vec = ia[i] @ ss[i]
        d = ca.dot(ss[i], u_vec) + t.rotor[k]
        u = tau[k] - t.viscous[k] * qd[k] - ca.dot(ss[i], pa[i])
        us[i], ds[i], uu[i] = u_vec, d, u
        if j["parent"] >= 0:
            pi = j["parent"]
            dinv = 1 / d
            i_a = ia[i] - (u_vec * dinv) @ u_vec.T
            p_a = pa[i] + i_a @ cs[i] + u_vec * (u * dinv)
            ia[pi] = ia[pi] + xs[i].T @ i_a @ xs[i]
            pa[pi] = pa[pi] + xs[i].T @ p_a
    acc = [None] * n
    qdd = [0] * t.n
    a0 = ca.vertcat(ca.DM.zeros(3), -t.g)
    for i, j in enumerate(t.joints):
        k = j["q_index"]
        ap = a0 if j["parent"] < 0 else acc[j["parent"]]
        a = xs[i] @ ap + cs[i]
        qk = (uu[i] - ca.dot(us[i], a)) / ds[i]
        qdd[k] = qk
        acc[i] = a + ss[i] * qk
    return ca.vertcat(*qdd)


def lagrangian(t, q, qd):
    """M = d2T/dqd2 (+ rotor), C from the Christoffel symbols of M, G = dV/dq."""
    loc = t.local(q)
    wor = t.world(q)
    n = len(t.joints)
    w = [None] * n
    kin = 0
    pot = 0
    for i, j in enumerate(t.joints):
        r, _, z = loc[i]
        k = j["q_index"]
        wp = ca.DM.zeros(3) if j["parent"] < 0 else w[j["parent"]]
        w[i] = r.T @ wp + z * qd[k]
        rw, pw = wor[i]
        pc = pw + rw @ ca.DM(j["com"])
        vc = ca.jtimes(pc, q, qd)
        kin = kin + 0.5 * j["mass"] * ca.dot(vc, vc) + 0.5 * ca.dot(w[i], ca.DM(j["inertia"]) @ w[i])
        pot = pot - j["mass"] * ca.dot(t.g, pc)
    mm, _ = ca.hessian(kin, qd)
    mm = mm + ca.diag(ca.DM(t.rotor))
    nn = t.n
    dm = [ca.jacobian(mm[:, c], q) for c in range(nn)]  # dm[c][r, i] = dM[r][c] / dq_i
    cmat = ca.SX.zeros(nn, nn)
    for kk in range(nn):
        for jj in range(nn):
            acc = 0
            for ii in range(nn):
                cijk = 0.5 * (dm[jj][kk, ii] + dm[ii][kk, jj] - dm[jj][ii, kk])
                acc = acc + cijk * qd[ii]
            cmat[kk, jj] = acc
    g = ca.gradient(pot, q)
    return mm, cmat, g


def frame_pose(t, q, fr):
    wor = t.world(q)
    if fr["joint"] < 0:
        return ca.DM(fr["rotation"]), ca.DM(fr["translation"]), []
    r, p = wor[fr["joint"]]
    rf = r @ ca.DM(fr["rotation"])
    pf = p + r @ ca.DM(fr["translation"])
    return rf, pf, wor


def support(t, joint):
    path = []
    while joint >= 0:
        path.append(joint)
        joint = t.joints[joint]["parent"]
    return path


def functions(t, derivatives):
    n = t.n
    q, qd, x = ca.SX.sym("q", n), ca.SX.sym("qd", n), ca.SX.sym("x", n)
    z = ca.SX.zeros(n)
    tau = rnea(t, q, qd, x, True) + drive(t, qd, x)
    cols = [rnea(t, q, z, ca.DM.eye(n)[:, k], False) for k in range(n)]
    m_ne = ca.horzcat(*cols) + ca.diag(ca.DM(t.rotor))
    g_ne = rnea(t, q, z, z, True)
    cqd = rnea(t, q, qd, z, False)
    qdd = aba(t, q, qd, x)
    ml, cl, gl = lagrangian(t, q, qd)
    fr = t.d["frames"][0]
    rf, pf, wor = frame_pose(t, q, fr)
    pose = ca.vertcat(ca.horzcat(rf, pf), ca.DM([[0, 0, 0, 1]]))
    jl = ca.jacobian(pf, q)
    ja = ca.SX.zeros(3, n)
    for i in support(t, fr["joint"]):
        jt = t.joints[i]
        ja[:, jt["q_index"]] = ja[:, jt["q_index"]] + wor[i][0] @ ca.DM([0, 0, jt["axis_sign"]])
    jac = ca.vertcat(jl, ja)
    fs = {
        "ne_id": ([q, qd, x], [tau]),
        "ne_m": ([q], [m_ne]),
        "ne_g": ([q], [g_ne]),
        "ne_cqd": ([q, qd], [cqd]),
        "aba_fd": ([q, qd, x], [qdd]),
        "lag_mcg": ([q, qd], [ml, cl, gl]),
        "fk": ([q], [pose]),
        "jac": ([q], [jac]),
    }
    if derivatives:
        fs["ne_id_dq"] = ([q, qd, x], [ca.jacobian(tau, q)])
        fs["ne_id_dqd"] = ([q, qd], [ca.jacobian(tau, qd)])
        fs["aba_fd_dq"] = ([q, qd, x], [ca.jacobian(qdd, q)])
        fs["aba_fd_dqd"] = ([q, qd, x], [ca.jacobian(qdd, qd)])
    return fs


OPS = {
    "add": ["OP_ADD", "OP_SUB"],
    "mul": ["OP_MUL", "OP_SQ", "OP_TWICE"],
    "div": ["OP_DIV", "OP_INV"],
    "neg": ["OP_NEG"],
    "trig": ["OP_SIN", "OP_COS"],
}
NOT_ARITHMETIC = ["OP_CONST", "OP_INPUT", "OP_OUTPUT", "OP_ASSIGN", "OP_PARAMETER"]


def op_counts(f):
    code = {}
    for cls, names in OPS.items():
        for nm in names:
            code[getattr(ca, nm)] = cls
    skip = {getattr(ca, nm) for nm in NOT_ARITHMETIC if hasattr(ca, nm)}
    out = {k: 0 for k in OPS}
    out["other"] = 0
    for k in range(f.n_instructions()):
        op = f.instruction_id(k)
        if op in skip:
            continue
        out[code.get(op, "other")] += 1
    out["total"] = sum(out[k] for k in list(OPS) + ["other"])
    return out


def header(d):
    """The model's numbers for the C++ harness (no arithmetic, just data)."""
    name = d["model"]
    def nums(v):
        return ", ".join(repr(float(x)) for x in v)
    def flat(m):
        return nums([v for row in m for v in row])
    lines = [f"// Written by casadi_gen.py from the export of `{name}`.", "#pragma once", ""]
    lines.append(f"struct {name}_data {{")
    lines.append("  static constexpr bool from_urdf = false;")
    lines.append(f"  static constexpr int n = {d['n']};")
    lines.append(f"  static constexpr int nj = {len(d['joints'])};")
    lines.append(f"  static constexpr double gravity[3] = {{{nums(d['gravity'])}}};")
    for key in ["rotor_inertia", "viscous"]:
        lines.append(f"  static constexpr double {key}[n] = {{{nums(d[key])}}};")
    lines.append(f"  static constexpr double lower[n] = {{{nums(c['lower'] for c in d['coordinates'])}}};")
    lines.append(f"  static constexpr double upper[n] = {{{nums(c['upper'] for c in d['coordinates'])}}};")
    lines.append("  static constexpr JointData joints[nj] = {")
    for j in d["joints"]:
        lines.append(
            f"    {{{j['parent']}, {j['q_index']}, {float(j['axis_sign'])!r}, {{{flat(j['rotation'])}}}, "
            f"{{{nums(j['translation'])}}}, {float(j['mass'])!r}, {{{nums(j['com'])}}}, {{{flat(j['inertia'])}}}}},"
        )
    lines.append("  };")
    fr = d["frames"][0]
    lines.append(
        f"  static constexpr FrameData frame = {{\"{fr['name']}\", {fr['joint']}, {{{flat(fr['rotation'])}}}, "
        f"{{{nums(fr['translation'])}}}}};"
    )
    lines.append("};")
    return "\n".join(lines) + "\n"


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    derivatives = "--derivatives" in sys.argv
    if len(args) != 2:
        raise SystemExit("usage: casadi_gen.py <model.json> <out_dir> [--derivatives]")
    with open(args[0]) as fh:
        d = json.load(fh)
    out = args[1]
    name = d["model"]
    t = Tree(d)
    fs = functions(t, derivatives)
    ops = {}
    for prec, real in [("f64", "double"), ("f32", "float")]:
        cg = ca.CodeGenerator(f"{name}_casadi_{prec}.c", {"casadi_real": real})
        for k, (ins, outs) in fs.items():
            # dense outputs (structural zeros written as zeros), like the kernels
            dense = [ca.densify(o) for o in outs]
            f = ca.Function(f"{name}_casadi_{prec}_{k}", ins, dense, {"cse": True})
            cg.add(f)
            if prec == "f64":
                ops[k] = op_counts(f)
        cg.generate(out + "/")
    with open(f"{out}/{name}_casadi_ops.json", "w") as fh:
        json.dump(ops, fh, indent=1)
    with open(f"{out}/{name}_data.hpp", "w") as fh:
        fh.write(header(d))


if __name__ == "__main__":
    main()
