"""Writes `models.hpp` for harness.cpp: for each model, the declarations of
its generated-kernel wrappers (ffi/) and CasADi functions, the structs that
hand them to the harness, and the `RUN_MODELS_F64()` and `RUN_MODELS_F32()` lists.

    python3 models_hpp.py <out_dir> <model>[:derivatives] ...
"""

import sys

BASIC = ["mass_matrix", "coriolis_matrix", "coriolis_vector", "gravity", "mcg", "mcqg",
         "inverse_dynamics", "forward_dynamics", "fk", "jacobian"]
DERIV = {"id_dq": "inverse_dynamics_dq", "id_dqd": "inverse_dynamics_dqd",
         "fd_dq": "forward_dynamics_dq", "fd_dqd": "forward_dynamics_dqd",
         "id_pair": "inverse_dynamics_dq_dqd", "fd_pair": "forward_dynamics_dq_dqd"}
CAS = ["ne_m", "ne_cqd", "ne_g", "ne_id", "aba_fd", "fk", "jac", "lag_mcg"]
CAS_DERIV = {"id_dq": "ne_id_dq", "id_dqd": "ne_id_dqd", "fd_dq": "aba_fd_dq", "fd_dqd": "aba_fd_dqd"}


def model_block(m, deriv):
    out = [f'#include "{m}_data.hpp"']
    for p, t in [("f64", "double"), ("f32", "float")]:
        kernels = BASIC + (list(DERIV.values()) if deriv else [])
        for k in kernels:
            out.append(f"OURS_FN({m}_{p}_{k}, {t})")
        cas = CAS + (list(CAS_DERIV.values()) if deriv else [])
        for k in cas:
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
        for k in CAS:
            out.append(f"  static Casadi<{t}> {k}() {{ return Casadi<{t}>(&{m}_casadi_{p}_{k}, &{m}_casadi_{p}_{k}_work); }}")
        if deriv:
            for short, k in CAS_DERIV.items():
                out.append(f"  static Casadi<{t}> {short}() {{ return Casadi<{t}>(&{m}_casadi_{p}_{k}, &{m}_casadi_{p}_{k}_work); }}")
        out.append("};")
    return out


def main():
    out_dir, specs = sys.argv[1], sys.argv[2:]
    lines = ["// Written by models_hpp.py for harness.cpp.", "#pragma once", ""]
    runs = {"f64": [], "f32": []}
    for spec in specs:
        m, _, flag = spec.partition(":")
        lines += model_block(m, flag == "derivatives")
        lines.append("")
        for p, t, f32 in [("f64", "double", "false"), ("f32", "float", "true")]:
            runs[p].append(f"run_model<{t}, {m}_data, {m}_ours_{p}, {m}_cas_{p}, {m}_ours_f64>(\"{m}\", {f32});")
    for p in ["f64", "f32"]:
        lines.append(f"#define RUN_MODELS_{p.upper()}() \\")
        lines.append(" \\\n".join("  " + r for r in runs[p]))
        lines.append("")
    with open(f"{out_dir}/models.hpp", "w") as fh:
        fh.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
