// CasADi side of the baselines for URDF-derived models: Pinocchio's own
// algorithms, run on `casadi::SX` (Pinocchio's CasADi scalar support,
// `pinocchio/autodiff/casadi.hpp`) on the model Pinocchio's URDF parser
// builds, traced into CasADi functions and generated as C. The counterpart
// of casadi_gen.py (which traces textbook algorithms from the joint tree of
// a shipped model file); built and run by run.sh.
//
//   trace_urdf <urdf> <label> <frame> <out_dir> <joint>...
//
// <joint>... are the coordinates of the generated kernels, in their order
// (JOINT_NAMES of the generated module): the tracer checks that Pinocchio's
// model (fixed base, `mimic = true`) has one velocity coordinate per name,
// in the same order, and exits 3 otherwise. Inputs of every function are
// joint angles (and positions) like the generated kernels: a continuous
// joint, which Pinocchio configures as (cos, sin), gets cos and sin of its
// angle inside the trace.
//
// Writes `<out_dir>/<label>_casadi_<f64|f32>.c` (`casadi_real` double or
// float; functions `<label>_casadi_<prec>_<key>`, SX, `cse` on, dense
// outputs, column-major), `<out_dir>/<label>_casadi_ops.json` (arithmetic
// operations per function, as casadi_gen.py counts them) and
// `<out_dir>/<label>_casadi_fns.txt` (one `<key> <form>` line per function
// written). Keys, with the conventions of the generated kernels:
//
// * `ne_m`: `crba` (upper triangle copied down); `ne_cqd`: `rnea` with
//   gravity zero and `qdd = 0`; `ne_g`: `computeGeneralizedGravity`;
//   `ne_id`: `rnea`; `fk`: `forwardKinematics` + `updateFramePlacement`
//   (4x4 pose); `jac`: `computeFrameJacobian`, LOCAL_WORLD_ALIGNED (linear
//   rows first);
// * `aba_fd`: `aba`; `lag_mcg`: `crba`, `computeCoriolisMatrix` and
//   `computeGeneralizedGravity` in one function (M, C, G);
// * `ne_id_dq`, `ne_id_dqd`, `aba_fd_dq`, `aba_fd_dqd`: CasADi's
//   `jacobian` of the traced `rnea` and `aba`.
//
// Pinocchio 4.1's `aba` and `computeCoriolisMatrix` do not take mimic
// joints (they assert it): for a model with one, `aba_fd`, its jacobians
// and `lag_mcg` are not written.

#include <pinocchio/autodiff/casadi.hpp>

#include <pinocchio/multibody.hpp>
#include <pinocchio/parsers/urdf.hpp>

#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>

#include <cstdio>
#include <fstream>
#include <map>
#include <string>
#include <vector>

typedef casadi::SX SX;
typedef pinocchio::ModelTpl<SX> ADModel;
typedef pinocchio::DataTpl<SX> ADData;
typedef Eigen::Matrix<SX, Eigen::Dynamic, 1> VecSX;
typedef Eigen::Matrix<SX, Eigen::Dynamic, Eigen::Dynamic> MatSX;

namespace {

template <class M>
SX to_sx(const Eigen::MatrixBase<M> &m) {
  SX out(m.rows(), m.cols());
  pinocchio::casadi::copy(m, out);
  return out;
}

// The full matrix from the upper triangle `crba` fills.
MatSX symmetric(const MatSX &m) {
  MatSX s = m;
  for (Eigen::Index i = 0; i < s.rows(); ++i)
    for (Eigen::Index j = 0; j < i; ++j) s(i, j) = s(j, i);
  return s;
}

// Arithmetic operations of an SX function's instruction list, in the
// classes of casadi_gen.py's `op_counts`.
std::map<std::string, long> op_counts(const casadi::Function &f) {
  std::map<std::string, long> out{{"add", 0}, {"mul", 0}, {"div", 0}, {"neg", 0}, {"trig", 0}, {"other", 0}};
  for (casadi_int k = 0; k < f.n_instructions(); ++k) {
    casadi_int op = f.instruction_id(k);
    switch (op) {
      case casadi::OP_CONST:
      case casadi::OP_INPUT:
      case casadi::OP_OUTPUT:
      case casadi::OP_ASSIGN:
      case casadi::OP_PARAMETER:
        break;
      case casadi::OP_ADD:
      case casadi::OP_SUB:
        out["add"]++;
        break;
      case casadi::OP_MUL:
      case casadi::OP_SQ:
      case casadi::OP_TWICE:
        out["mul"]++;
        break;
      case casadi::OP_DIV:
      case casadi::OP_INV:
        out["div"]++;
        break;
      case casadi::OP_NEG:
        out["neg"]++;
        break;
      case casadi::OP_SIN:
      case casadi::OP_COS:
        out["trig"]++;
        break;
      default:
        out["other"]++;
    }
  }
  long total = 0;
  for (auto &kv : out) total += kv.second;
  out["total"] = total;
  return out;
}

struct Fn {
  std::string key, form;
  std::vector<SX> inputs, outputs;
};

}  // namespace

int main(int argc, char **argv) {
  if (argc < 6) {
    fprintf(stderr, "usage: trace_urdf <urdf> <label> <frame> <out_dir> <joint>...\n");
    return 64;
  }
  const std::string urdf = argv[1], label = argv[2], frame = argv[3], out = argv[4];
  std::vector<std::string> names(argv + 5, argv + argc);
  const int n = int(names.size());

  pinocchio::Model model;
  pinocchio::urdf::buildModel(urdf, model, false, true);
  if (model.nv != n) {
    fprintf(stderr, "%s: Pinocchio's model has %d velocity coordinates, the generated kernels %d\n", label.c_str(),
            model.nv, n);
    return 3;
  }
  for (int k = 0; k < n; ++k) {
    if (!model.existJointName(names[k]) || model.joints[model.getJointId(names[k])].idx_v() != k) {
      fprintf(stderr, "%s: coordinate %d of the generated kernels, `%s`, is not Pinocchio's coordinate %d\n",
              label.c_str(), k, names[k].c_str(), k);
      return 3;
    }
  }
  bool mimic = false;
  for (pinocchio::JointIndex j = 1; j < (pinocchio::JointIndex)model.njoints; ++j)
    mimic = mimic || model.joints[j].shortname() == "JointModelMimic";
  if (!model.existFrame(frame, pinocchio::BODY)) {
    fprintf(stderr, "%s: no body frame `%s` in Pinocchio's model\n", label.c_str(), frame.c_str());
    return 3;
  }
  const pinocchio::FrameIndex fid = model.getFrameId(frame, pinocchio::BODY);

  SX q = SX::sym("q", n), qd = SX::sym("qd", n), x = SX::sym("x", n);
  // Pinocchio's configuration from the angles: (cos, sin) for a continuous joint
  VecSX qp(model.nq), v(n), a(n), zero(n);
  for (pinocchio::JointIndex j = 1; j < (pinocchio::JointIndex)model.njoints; ++j) {
    const auto &jm = model.joints[j];
    if (jm.nq() == 2) {
      qp[jm.idx_q()] = cos(q(jm.idx_v()));
      qp[jm.idx_q() + 1] = sin(q(jm.idx_v()));
    } else if (jm.nq() == 1) {
      qp[jm.idx_q()] = q(jm.idx_v());
    } else if (jm.nq() != 0) {
      fprintf(stderr, "%s: joint `%s` has %d configuration entries\n", label.c_str(), model.names[j].c_str(),
              jm.nq());
      return 3;
    }
  }
  for (int k = 0; k < n; ++k) {
    v[k] = qd(k);
    a[k] = x(k);
    zero[k] = SX(0);
  }

  ADModel am = model.cast<SX>();
  ADModel am0 = am;
  am0.gravity.setZero();
  ADData ad(am), ad0(am0);

  pinocchio::rnea(am, ad, qp, v, a);
  SX tau = to_sx(ad.tau);
  pinocchio::rnea(am0, ad0, qp, v, zero);
  SX cqd = to_sx(ad0.tau);
  pinocchio::computeGeneralizedGravity(am, ad, qp);
  SX g = to_sx(ad.g);
  pinocchio::crba(am, ad, qp);
  MatSX msym = symmetric(ad.M);
  SX m = to_sx(msym);
  pinocchio::forwardKinematics(am, ad, qp);
  pinocchio::updateFramePlacement(am, ad, fid);
  Eigen::Matrix<SX, 4, 4> pose = ad.oMf[fid].toHomogeneousMatrix();
  SX fk = to_sx(pose);
  MatSX jm = MatSX::Constant(6, n, SX(0));
  pinocchio::computeFrameJacobian(am, ad, qp, fid, pinocchio::LOCAL_WORLD_ALIGNED, jm);
  SX jac = to_sx(jm);

  std::vector<Fn> fns = {
      {"ne_m", "Pinocchio CRBA", {q}, {m}},
      {"ne_cqd", "Pinocchio RNEA", {q, qd}, {cqd}},
      {"ne_g", "Pinocchio RNEA", {q}, {g}},
      {"ne_id", "Pinocchio RNEA", {q, qd, x}, {tau}},
      {"fk", "Pinocchio", {q}, {fk}},
      {"jac", "Pinocchio", {q}, {jac}},
      {"ne_id_dq", "Pinocchio RNEA", {q, qd, x}, {SX::jacobian(tau, q)}},
      {"ne_id_dqd", "Pinocchio RNEA", {q, qd}, {SX::jacobian(tau, qd)}},
  };
  if (!mimic) {
    pinocchio::aba(am, ad, qp, v, a);
    SX qdd = to_sx(ad.ddq);
    pinocchio::computeCoriolisMatrix(am, ad, qp, v);
    SX c = to_sx(ad.C);
    fns.push_back({"aba_fd", "Pinocchio ABA", {q, qd, x}, {qdd}});
    fns.push_back({"lag_mcg", "Pinocchio CRBA + Coriolis + RNEA", {q, qd}, {m, c, g}});
    fns.push_back({"aba_fd_dq", "Pinocchio ABA", {q, qd, x}, {SX::jacobian(qdd, q)}});
    fns.push_back({"aba_fd_dqd", "Pinocchio ABA", {q, qd, x}, {SX::jacobian(qdd, qd)}});
  }

  std::ofstream ops(out + "/" + label + "_casadi_ops.json");
  std::ofstream list(out + "/" + label + "_casadi_fns.txt");
  ops << "{";
  for (const char *prec : {"f64", "f32"}) {
    casadi::Dict gopts;
    gopts["casadi_real"] = std::string(std::string(prec) == "f64" ? "double" : "float");
    casadi::CodeGenerator cg(label + "_casadi_" + prec + ".c", gopts);
    bool first = true;
    for (const Fn &f : fns) {
      std::vector<SX> dense;
      for (const SX &o : f.outputs) dense.push_back(SX::densify(o));
      casadi::Dict fopts;
      fopts["cse"] = true;
      casadi::Function fn(label + "_casadi_" + prec + "_" + f.key, f.inputs, dense, fopts);
      cg.add(fn);
      if (std::string(prec) == "f64") {
        list << f.key << " " << f.form << "\n";
        ops << (first ? "" : ",") << "\n \"" << f.key << "\": {";
        bool f1 = true;
        for (auto &kv : op_counts(fn)) {
          ops << (f1 ? "" : ", ") << "\"" << kv.first << "\": " << kv.second;
          f1 = false;
        }
        ops << "}";
        first = false;
      }
    }
    cg.generate(out + "/");
  }
  ops << "\n}\n";
  fprintf(stderr, "%s: %zu CasADi functions traced from Pinocchio (%d coordinates%s)\n", label.c_str(), fns.size(),
          n, mimic ? ", a mimic joint: no aba, no Coriolis matrix" : "");
  return 0;
}
