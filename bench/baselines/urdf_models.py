"""The URDF-derived models of the baselines: import, and the glue between the
generated kernels and the harness. Called by run.sh (nothing here is used
by CI).

    python3 urdf_models.py import <modelc> <build_dir> <label>=<urdf>@<frame> ...
    python3 urdf_models.py glue <build_dir> <label>=<urdf>@<frame> ...

`import`: `modelc import <urdf>` (the URDF unedited) for each robot; the
imported model's `[outputs]` are replaced by FK and the geometric Jacobian
of `<frame>` (a link of the URDF) and the dynamics the harness times
(`DYNAMICS`), in both precisions; written to
`<build_dir>/urdf/models/<label>.toml`, which run.sh generates into the
crate `<build_dir>/urdf/gen` (`modelc generate`). The robot's links, joints
and inertias are as imported.

`glue`, after generation: for each robot, finds its module in
`<build_dir>/urdf/gen/src/` (by the model file named in its first line),
reads its coordinates (`N`, `JOINT_NAMES`) and writes

* `<build_dir>/fresh/<label>_data.hpp`: what the harness needs to build
  Pinocchio's model from the URDF and to match it (URDF path, frame, the
  coordinate names in the generated kernels' order; rotor inertia and
  viscous friction zero, as the import models none);
* `<build_dir>/fresh/urdf_ffi.rs`: the modules (`#[path]` to the generated
  files, named by label) and the `extern "C"` wrappers of
  `bench/baselines/ffi/` (its `basic!` and `derivatives!` macros), included
  by the ffi library;
* `<build_dir>/fresh/<label>_urdf.json`: module, file, frame and
  coordinates, for results_md.py.
"""

import json
import os
import re
import subprocess
import sys

DYNAMICS = [
    "mass_matrix",
    "coriolis",
    "gravity",
    "inverse_dynamics",
    "forward_dynamics",
    "inverse_dynamics_derivatives",
    "forward_dynamics_derivatives",
    "inverse_dynamics_dq_dqd",
    "forward_dynamics_dq_dqd",
    "mass_coriolis_gravity",
    "mass_coriolis_matrix_gravity",
]


def parse_specs(args):
    out = []
    for a in args:
        label, rest = a.split("=", 1)
        urdf, frame = rest.rsplit("@", 1)
        out.append((label, urdf, frame))
    return out


def with_outputs(text, frame):
    at = text.find("\n[outputs]")
    if at < 0:
        raise SystemExit("the imported model has no [outputs] table")
    dyn = ", ".join('"%s"' % d for d in DYNAMICS)
    return text[: at + 1] + '[outputs]\nfk = ["%s"]\njacobian = ["%s"]\ndynamics = [%s]\n' % (frame, frame, dyn)


def cmd_import(modelc, build, specs):
    models = os.path.join(build, "urdf", "models")
    os.makedirs(models, exist_ok=True)
    for label, urdf, frame in specs:
        p = subprocess.run([modelc, "--quiet", "import", urdf], capture_output=True, text=True)
        if p.returncode != 0:
            raise SystemExit(f"{label}: modelc import {urdf} failed:\n{p.stderr}")
        if not re.search(r'^name = "%s"$' % re.escape(frame), p.stdout, re.M):
            raise SystemExit(f"{label}: the import has no frame `{frame}`")
        path = os.path.join(models, label + ".toml")
        text = with_outputs(p.stdout, frame)
        old = open(path).read() if os.path.exists(path) else None
        if text != old:  # unchanged files keep their time stamps
            with open(path, "w") as fh:
                fh.write(text)


def frame_ident(name):
    """The identifier of a frame in kernel names (model_dsl::names::ident for
    ASCII names: letters lower-cased, runs of other characters one `_`)."""
    parts = re.split(r"[^A-Za-z0-9]+", name)
    s = "_".join(p.lower() for p in parts if p)
    return "q" + s if not s or s[0].isdigit() else s


def find_module(src, label):
    for f in sorted(os.listdir(src)):
        if not f.endswith(".rs") or f == "lib.rs":
            continue
        with open(os.path.join(src, f)) as fh:
            first = fh.readline()
        if re.search(r" from (?:.*/)?%s\.toml " % re.escape(label), first):
            return os.path.join(src, f)
    raise SystemExit(f"{label}: no generated module in {src}")


def cmd_glue(build, specs):
    src = os.path.join(build, "urdf", "gen", "src")
    fresh = os.path.join(build, "fresh")
    os.makedirs(fresh, exist_ok=True)
    ffi = [
        "// Written by urdf_models.py: the generated kernels of the URDF-derived",
        "// models, included by bench/baselines/ffi/src/lib.rs.",
        "",
    ]
    for label, urdf, frame in specs:
        path = find_module(src, label)
        text = open(path).read()
        f64 = text.split("pub mod f64 {", 1)[1].split("\npub mod f32 {", 1)[0]
        n = int(re.search(r"pub const N: usize = (\d+);", f64).group(1))
        names_src = re.search(r"pub const JOINT_NAMES: \[&str; N\] = \[(.*?)\];", f64, re.S).group(1)
        names = re.findall(r'"((?:[^"\\]|\\.)*)"', names_src)
        if len(names) != n:
            raise SystemExit(f"{label}: {len(names)} joint names for N = {n}")
        ident = frame_ident(frame)
        for k in [f"fk_{ident}", f"jacobian_{ident}", "forward_dynamics_dq_dqd"]:
            if f"pub fn {k}(" not in f64:
                raise SystemExit(f"{label}: the generated module has no `{k}`")
        zeros = ", ".join(["0.0"] * n)
        hpp = [
            f"// Written by urdf_models.py for the harness: `{label}`, from its URDF.",
            "#pragma once",
            "",
            f"struct {label}_data {{",
            "  static constexpr bool from_urdf = true;",
            f"  static constexpr int n = {n};",
            f"  static constexpr const char *urdf = {json.dumps(os.path.abspath(urdf))};",
            f"  static constexpr const char *frame_name = {json.dumps(frame)};",
            "  // the generated kernels' coordinates, in their order",
            f"  static constexpr const char *names[n] = {{{', '.join(json.dumps(x) for x in names)}}};",
            f"  static constexpr double rotor_inertia[n] = {{{zeros}}};",
            f"  static constexpr double viscous[n] = {{{zeros}}};",
            "};",
            "",
        ]
        with open(os.path.join(fresh, f"{label}_data.hpp"), "w") as fh:
            fh.write("\n".join(hpp))
        with open(os.path.join(fresh, f"{label}_urdf.json"), "w") as fh:
            json.dump({"label": label, "urdf": os.path.abspath(urdf), "module": os.path.abspath(path),
                       "frame": frame, "n": n, "names": names}, fh, indent=1)
        ffi += [
            f"#[path = {json.dumps(os.path.abspath(path))}]",
            "#[allow(missing_docs, dead_code, clippy::all)]",
            f"mod {label};",
            "",
            f"/// `{label}` ({n} coordinates; frame `{frame}`), from `{os.path.basename(urdf)}`.",
            f"pub mod {label}_ffi {{",
            f"    basic!({label}, f64, {n}, fk_{ident}, jacobian_{ident});",
            f"    basic!({label}, f32, {n}, fk_{ident}, jacobian_{ident});",
            f"    /// Derivative kernels of `{label}`.",
            "    pub mod derivatives {",
            f"        derivatives!({label}, f64, {n});",
            f"        derivatives!({label}, f32, {n});",
            "    }",
            "}",
            "",
        ]
    with open(os.path.join(fresh, "urdf_ffi.rs"), "w") as fh:
        fh.write("\n".join(ffi))


def main():
    if len(sys.argv) < 3 or sys.argv[1] not in ("import", "glue"):
        raise SystemExit(__doc__)
    if sys.argv[1] == "import":
        cmd_import(sys.argv[2], sys.argv[3], parse_specs(sys.argv[4:]))
    else:
        cmd_glue(sys.argv[2], parse_specs(sys.argv[3:]))


if __name__ == "__main__":
    main()
