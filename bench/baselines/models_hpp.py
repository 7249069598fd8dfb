"""Writes `models.hpp` for harness.cpp: for each model, the declarations of
its generated-kernel wrappers (ffi/) and CasADi functions, the structs that
hand them to the harness, and the lists `RUN_MODELS_F64()`,
`RUN_MODELS_F32()` (shipped model files) and `RUN_URDF_MODELS_F64()`,
`RUN_URDF_MODELS_F32()` (URDF-derived models, compiled in their own
translation units with Pinocchio's default joint collection).

    python3 models_hpp.py <out_dir> <model>[:derivatives|:urdf] ...

A shipped model's CasADi functions are casadi_gen.py's (all of them, the
derivatives with `:derivatives`); a URDF-derived model's (`:urdf`, always
with derivatives) are those trace_urdf listed in
`<out_dir>/<model>_casadi_fns.txt`, with the algorithm each traces.
"""

import os
import sys

BASIC = ["mass_matrix", "coriolis_matrix", "coriolis_vector", "gravity", "mcg", "mcqg",
         "inverse_dynamics", "forward_dynamics", "fk", "jacobian"]
DERIV = {"id_dq": "inverse_dynamics_dq", "id_dqd": "inverse_dynamics_dqd",
         "fd_dq": "forward_dynamics_dq", "fd_dqd": "forward_dynamics_dqd",
         "id_pair": "inverse_dynamics_dq_dqd", "fd_pair": "forward_dynamics_dq_dqd"}
# casadi_gen.py's functions and the algorithm each traces
CAS = [("ne_m", "NE"), ("ne_cqd", "NE"), ("ne_g", "NE"), ("ne_id", "NE"), ("aba_fd", "ABA"),
       ("fk", ""), ("jac", ""), ("lag_mcg", "Lagrangian")]
CAS_DERIV = [("ne_id_dq", "NE"), ("ne_id_dqd", "NE"), ("aba_fd_dq", "ABA"), ("aba_fd_dqd", "ABA")]


def cas_list(out_dir, m, kind):
    if kind != "urdf":
        return CAS + (CAS_DERIV if kind == "derivatives" else []), "NE"
    fns = []
    with open(os.path.join(out_dir, f"{m}_casadi_fns.txt")) as fh:
        for line in fh:
            if line.strip():
                key, _, form = line.strip().partition(" ")
                fns.append((key, form))
    forms = dict(fns)
    mcqg = forms.get("ne_m", "")
    if forms.get("ne_cqd") and forms.get("ne_cqd") != mcqg:
        # "Pinocchio CRBA" and "Pinocchio RNEA": "Pinocchio CRBA + RNEA"
        mcqg += " + " + forms["ne_cqd"].split(" ", 1)[-1]
    return fns, mcqg


def model_block(out_dir, m, kind):
    deriv = kind in ("derivatives", "urdf")
    out = [f'#include "{m}_data.hpp"']
    fns, mcqg_form = cas_list(out_dir, m, kind)
    for p, t in [("f64", "double"), ("f32", "float")]:
        kernels = BASIC + (list(DERIV.values()) if deriv else [])
        for k in kernels:
            out.append(f"OURS_FN({m}_{p}_{k}, {t})")
        for k, _ in fns:
            out.append(f"CASADI_FN({m}_casadi_{p}_{k}, {t})")
        out.append(f"struct {m}_ours_{p} {{")
        out.append(f"  static constexpr bool derivatives = {'true' if deriv else 'false'};")
        for k in BASIC:
            out.append(f"  static constexpr auto {k} = &{m}_{p}_{k};")
        if deriv:
            for short, k in DERIV.items():
                out.append(f"  static constexpr auto {short} = &{m}_{p}_{k};")
        out.append("};")
        out.append(f"struct {m}_cas_{p} {{")
        out.append(f'  static constexpr const char *mcqg_form = "{mcqg_form}";')
        out.append(f"  static std::vector<CasFn<{t}>> fns() {{")
        out.append("    return {")
        for k, form in fns:
            out.append(f'        {{"{k}", "{form}", &{m}_casadi_{p}_{k}, &{m}_casadi_{p}_{k}_work}},')
        out.append("    };")
        out.append("  }")
        out.append("};")
    return out


def main():
    out_dir, specs = sys.argv[1], sys.argv[2:]
    lines = ["// Written by models_hpp.py for harness.cpp.", "#pragma once", ""]
    runs = {"f64": [], "f32": [], "urdf_f64": [], "urdf_f32": []}
    for spec in specs:
        m, _, kind = spec.partition(":")
        lines += model_block(out_dir, m, kind)
        lines.append("")
        for p, t, f32 in [("f64", "double", "false"), ("f32", "float", "true")]:
            key = ("urdf_" if kind == "urdf" else "") + p
            runs[key].append(f"run_model<{t}, {m}_data, {m}_ours_{p}, {m}_cas_{p}, {m}_ours_f64>(\"{m}\", {f32});")
    for key, macro in [("f64", "RUN_MODELS_F64"), ("f32", "RUN_MODELS_F32"),
                       ("urdf_f64", "RUN_URDF_MODELS_F64"), ("urdf_f32", "RUN_URDF_MODELS_F32")]:
        lines.append(f"#define {macro}() \\")
        lines.append(" \\\n".join("  " + r for r in runs[key]) if runs[key] else "  do { } while (0)")
        lines.append("")
    with open(f"{out_dir}/models.hpp", "w") as fh:
        fh.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
