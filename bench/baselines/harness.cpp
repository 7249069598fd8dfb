// One timing harness for the generated kernels (Rust static library,
// `ffi/`), native Pinocchio (header-only, compiled here) and CasADi-generated
// C (`casadi_gen.py`), per model and precision:
//
//   1. builds the Pinocchio model: for a shipped model file from the
//      exported numbers (`<model>_data.hpp`, written by casadi_gen.py from
//      `export_model`'s JSON); for a URDF-derived model with Pinocchio's
//      URDF parser from the URDF itself (`pinocchio::urdf::buildModel`,
//      fixed base, mimic joints as mimic joints), its coordinates checked
//      by name against the generated kernels' (same order, one each);
//   2. checks every competitor's outputs against the generated kernels at
//      `CHECK_STATES` random states (bounds below) and aborts on a mismatch;
//   3. times them interleaved: each round runs every (kernel, competitor)
//      batch once, in an order rotated every round, so machine noise hits
//      all alike; per entry the median over the rounds of the batch time
//      divided by the calls in it;
//   4. prints a Markdown table (ns per call and competitor / generated).
//
// Conventions matched (checked in step 2): `tau = M qdd + C qd + G + viscous
// qd`, rotor inertia on the diagonal of M (Pinocchio: `model.armature`;
// its friction is not part of rnea/aba, so the viscous term is added to
// rnea's output and subtracted from aba's input, and counted in
// Pinocchio's time); C is the Coriolis matrix
// with `Mdot - 2 C` skew (Christoffel symbols); the Jacobian is of the frame
// origin, linear rows first, in base-frame axes (Pinocchio's
// LOCAL_WORLD_ALIGNED); FK is the 4x4 pose in the base frame.
//
// URDF conventions matched: the base frame is the URDF's root link on both
// sides (modelc imports it fixed at the base, Pinocchio without a root
// joint makes it the world frame); FK and J are of the link's body frame;
// a continuous joint, an angle for the generated kernels, is (cos, sin) in
// Pinocchio's configuration (converted once per state, outside the timed
// calls) and inside the CasADi traces; URDF <dynamics> damping is used by
// neither (modelc imports it as a comment, Pinocchio's rnea and aba ignore
// `model.damping`), so the viscous terms are zero. Pinocchio 4.1's `aba`,
// `computeCoriolisMatrix` and analytical derivatives assert that the model
// has no mimic joint: for a model with one (the Panda's second finger),
// those rows have no Pinocchio entry.
//
// Built by run.sh; `models.hpp` (also written by run.sh) lists the models.
// Compiled once per precision for the shipped models (a reduced joint
// collection) and once per precision with -DURDF_MODELS=1 for the
// URDF-derived ones (Pinocchio's default joint collection, the one its URDF
// parser builds; a mimic joint cannot be carried over to another
// collection).
//
// Over 800 lines because each kernel's value check and its timed calls are
// written side by side for every competitor, so that what is checked is
// visibly what is timed; split by competitor, they would drift apart.

#include <pinocchio/multibody.hpp>

#if URDF_MODELS
#include <pinocchio/parsers/urdf.hpp>
template <class T>
using PModel = pinocchio::ModelTpl<T>;
template <class T>
using PData = pinocchio::DataTpl<T>;
#else
// The joint types the exported trees use (revolute about z or -z), plus
// the mimic joint Pinocchio 4's model code requires in every collection.
// A smaller collection than Pinocchio's default (25 types) keeps the
// header-only build of the harness within the memory of a small VM; it
// also shortens Pinocchio's joint dispatch.
namespace rev {
template <typename S, int O>
struct RevoluteCollectionTpl;
template <typename _Scalar, int _Options>
struct RevoluteCollectionTpl {
  typedef _Scalar Scalar;
  static constexpr int Options = _Options;
  typedef pinocchio::JointModelRevoluteTpl<Scalar, Options, 2> JointModelRZ;
  typedef pinocchio::JointModelRevoluteUnalignedTpl<Scalar, Options> JointModelRevoluteUnaligned;
  typedef pinocchio::JointModelMimicTpl<Scalar, Options, rev::RevoluteCollectionTpl> JointModelMimic;
  typedef boost::variant<JointModelRZ, JointModelRevoluteUnaligned, boost::recursive_wrapper<JointModelMimic>>
      JointModelVariant;
  typedef pinocchio::JointDataRevoluteTpl<Scalar, Options, 2> JointDataRZ;
  typedef pinocchio::JointDataRevoluteUnalignedTpl<Scalar, Options> JointDataRevoluteUnaligned;
  typedef pinocchio::JointDataMimicTpl<Scalar, Options, rev::RevoluteCollectionTpl> JointDataMimic;
  typedef boost::variant<JointDataRZ, JointDataRevoluteUnaligned, boost::recursive_wrapper<JointDataMimic>>
      JointDataVariant;
};
}  // namespace rev

template <class T>
using PModel = pinocchio::ModelTpl<T, 0, rev::RevoluteCollectionTpl>;
template <class T>
using PData = pinocchio::DataTpl<T, 0, rev::RevoluteCollectionTpl>;
#endif

#include <pinocchio/algorithm/aba-derivatives.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>
#include <pinocchio/algorithm/rnea.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

struct JointData {
  int parent;
  int q_index;
  double axis_sign;
  double rotation[9];
  double translation[3];
  double mass;
  double com[3];
  double inertia[9];
};
struct FrameData {
  const char *name;
  int joint;
  double rotation[9];
  double translation[3];
};

typedef long long int casadi_int;
#define CASADI_FN(name, T)                                                                  \
  extern "C" int name(const T **arg, T **res, casadi_int *iw, T *w, int mem);               \
  extern "C" int name##_work(casadi_int *sz_arg, casadi_int *sz_res, casadi_int *sz_iw,     \
                             casadi_int *sz_w);
#define OURS_FN(name, T) extern "C" void name(const T *q, const T *qd, const T *x, T *out);

// A CasADi-generated function with its work arrays.
template <class T>
struct Casadi {
  int (*f)(const T **, T **, casadi_int *, T *, int);
  std::vector<const T *> arg;
  std::vector<T *> res;
  std::vector<casadi_int> iw;
  std::vector<T> w;
  Casadi(int (*fn)(const T **, T **, casadi_int *, T *, int),
         int (*work)(casadi_int *, casadi_int *, casadi_int *, casadi_int *)) {
    casadi_int a, r, i, ww;
    work(&a, &r, &i, &ww);
    f = fn;
    arg.resize(std::max<casadi_int>(a, 3));
    res.resize(std::max<casadi_int>(r, 3));
    iw.resize(std::max<casadi_int>(i, 1));
    w.resize(std::max<casadi_int>(ww, 1));
  }
  void operator()(const T *q, const T *qd, const T *x, T *o0, T *o1 = nullptr, T *o2 = nullptr) {
    arg[0] = q;
    arg[1] = qd;
    arg[2] = x;
    res[0] = o0;
    res[1] = o1;
    res[2] = o2;
    f(arg.data(), res.data(), iw.data(), w.data(), 0);
  }
};

// One CasADi function of a model (listed in models.hpp): its key (`ne_m`,
// `aba_fd`, ... as casadi_gen.py and trace_urdf name them), the algorithm
// it traces (the table's "CasADi form") and its generated C.
template <class T>
struct CasFn {
  const char *key, *form;
  int (*f)(const T **, T **, casadi_int *, T *, int);
  int (*work)(casadi_int *, casadi_int *, casadi_int *, casadi_int *);
};

#include "models.hpp"

namespace {

constexpr int CHECK_STATES = 20;
constexpr int STATES = 32;
int ROUNDS = 201;
// where the value checks write, per model, precision, kernel and
// competitor, their largest relative difference (tab-separated; none if null)
FILE *CHECKS = nullptr;

// Tolerances of the value checks, relative to the largest magnitude of the
// reference output (our f64 kernel at the same inputs): f64 outputs to
// 1e-12 (the largest differences seen are below 5e-13, in FD, through the
// conditioning of M); f32 outputs (every competitor and ours in float) to
// 1e-3, about 2^13 float epsilons, room for the conditioning of M in FD.
double tolerance(bool f32) { return f32 ? 1e-3 : 1e-12; }

inline void clobber() { asm volatile("" : : : "memory"); }

// A column-major r x c block to row-major, in place in `v` at `off`.
void col_to_row(std::vector<double> &v, size_t off, int r, int c) {
  std::vector<double> t(v.begin() + off, v.begin() + off + r * c);
  for (int i = 0; i < r; ++i)
    for (int j = 0; j < c; ++j) v[off + i * c + j] = t[j * r + i];
}

struct Entry {
  std::string kernel, who;
  // one call on state s (inputs fixed per state), output kept opaque
  std::function<void(int)> call;
  // outputs at state s, row-major like the generated kernels
  std::function<std::vector<double>(int)> value;
  std::vector<double> samples;
  double median = 0;
};

std::string machine() {
  std::string cpu = "unknown CPU";
  if (FILE *f = fopen("/proc/cpuinfo", "r")) {
    char line[512];
    while (fgets(line, sizeof line, f)) {
      std::string s(line);
      if (s.rfind("model name", 0) == 0) {
        cpu = s.substr(s.find(':') + 2);
        cpu.erase(cpu.find_last_not_of("\n") + 1);
        break;
      }
    }
    fclose(f);
  }
  return cpu;
}

template <class T>
struct States {
  int n;
  std::vector<T> q, qd, qdd, tau;  // STATES x n each
  const T *Q(int s) const { return &q[s * n]; }
  const T *QD(int s) const { return &qd[s * n]; }
  const T *QDD(int s) const { return &qdd[s * n]; }
  const T *TAU(int s) const { return &tau[s * n]; }
};

template <class T, class Data>
PModel<T> build_model(pinocchio::FrameIndex &fid) {
  PModel<double> m;
#if URDF_MODELS
  if constexpr (Data::from_urdf) {
    // Pinocchio's URDF parser on the URDF file itself: fixed base (no root
    // joint), mimic joints as mimic joints
    pinocchio::urdf::buildModel(std::string(Data::urdf), m, false, true);
    if (m.nv != Data::n) {
      fprintf(stderr, "%s: Pinocchio's model has %d velocity coordinates, the generated kernels %d\n", Data::urdf,
              m.nv, Data::n);
      exit(3);
    }
    for (int k = 0; k < Data::n; ++k) {
      if (!m.existJointName(Data::names[k]) || m.joints[m.getJointId(Data::names[k])].idx_v() != k) {
        fprintf(stderr, "%s: coordinate %d of the generated kernels, `%s`, is not Pinocchio's coordinate %d\n",
                Data::urdf, k, Data::names[k], k);
        exit(3);
      }
    }
    if (!m.existFrame(Data::frame_name, pinocchio::BODY)) {
      fprintf(stderr, "%s: no body frame `%s`\n", Data::urdf, Data::frame_name);
      exit(3);
    }
    fid = m.getFrameId(Data::frame_name, pinocchio::BODY);
    for (int k = 0; k < Data::n; ++k) m.armature[k] = Data::rotor_inertia[k];
    return m.template cast<T>();
  }
#endif
  if constexpr (!Data::from_urdf) {
    typedef typename PModel<double>::JointCollection Joints;
    std::vector<pinocchio::JointIndex> ids;
    for (int i = 0; i < Data::nj; ++i) {
      const JointData &j = Data::joints[i];
      if (j.q_index != i) {
        fprintf(stderr, "joint %d drives coordinate %d: Pinocchio needs one joint per coordinate in order\n", i,
                j.q_index);
        exit(3);
      }
      Eigen::Matrix3d r;
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) r(a, b) = j.rotation[3 * a + b];
      pinocchio::SE3 place(r, Eigen::Vector3d(j.translation[0], j.translation[1], j.translation[2]));
      pinocchio::JointIndex parent = j.parent < 0 ? 0 : ids[j.parent];
      pinocchio::JointIndex id;
      if (j.axis_sign > 0)
        id = m.addJoint(parent, typename Joints::JointModelRZ(), place, "j" + std::to_string(i));
      else
        id = m.addJoint(parent, typename Joints::JointModelRevoluteUnaligned(0.0, 0.0, -1.0), place,
                        "j" + std::to_string(i));
      ids.push_back(id);
      Eigen::Matrix3d ic;
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) ic(a, b) = j.inertia[3 * a + b];
      m.appendBodyToJoint(id, pinocchio::Inertia(j.mass, Eigen::Vector3d(j.com[0], j.com[1], j.com[2]), ic),
                          pinocchio::SE3::Identity());
    }
    for (int k = 0; k < Data::n; ++k) m.armature[k] = Data::rotor_inertia[k];
    m.gravity.linear(Eigen::Vector3d(Data::gravity[0], Data::gravity[1], Data::gravity[2]));
    const FrameData &fr = Data::frame;
    Eigen::Matrix3d r;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) r(a, b) = fr.rotation[3 * a + b];
    pinocchio::JointIndex fj = fr.joint < 0 ? 0 : ids[fr.joint];
    fid = m.addFrame(PModel<double>::Frame(
        fr.name, fj, pinocchio::SE3(r, Eigen::Vector3d(fr.translation[0], fr.translation[1], fr.translation[2])),
        pinocchio::OP_FRAME));
  }
  return m.template cast<T>();
}

// Per coordinate, the range the random states are drawn from: the model
// file's limits for a shipped model; for a URDF-derived one Pinocchio's
// position limits (the URDF's), or [-pi, pi] for a continuous joint and for
// limits wider than a turn.
template <class Data, class M>
void state_limits(const M &model, double *lo, double *hi) {
  if constexpr (Data::from_urdf) {
    for (int k = 0; k < Data::n; ++k) {
      const auto &jm = model.joints[model.getJointId(Data::names[k])];
      double l = double(model.lowerPositionLimit[jm.idx_q()]), h = double(model.upperPositionLimit[jm.idx_q()]);
      if (jm.nq() != 1 || !std::isfinite(l) || !std::isfinite(h) || h - l > 2 * M_PI || h <= l) {
        l = -M_PI;
        h = M_PI;
      }
      lo[k] = l;
      hi[k] = h;
    }
  } else {
    for (int k = 0; k < Data::n; ++k) {
      lo[k] = Data::lower[k];
      hi[k] = Data::upper[k];
    }
  }
}

// Pinocchio's configuration vector for the coordinates `q` (angles and
// positions, the generated kernels' order, which build_model checked is
// Pinocchio's velocity order): a continuous joint is (cos, sin).
template <class M, class V>
V configuration(const M &model, const V &q) {
  V c(model.nq);
  for (pinocchio::JointIndex j = 1; j < (pinocchio::JointIndex)model.njoints; ++j) {
    const auto &jm = model.joints[j];
    if (jm.nq() == 2) {
      c[jm.idx_q()] = std::cos(q[jm.idx_v()]);
      c[jm.idx_q() + 1] = std::sin(q[jm.idx_v()]);
    } else if (jm.nq() == 1) {
      c[jm.idx_q()] = q[jm.idx_v()];
    }
  }
  return c;
}

// Whether the model has a mimic joint (which Pinocchio 4.1's aba,
// computeCoriolisMatrix and analytical derivatives do not take).
template <class M>
bool has_mimic(const M &model) {
  for (pinocchio::JointIndex j = 1; j < (pinocchio::JointIndex)model.njoints; ++j)
    if (model.joints[j].shortname() == "JointModelMimic") return true;
  return false;
}

template <class M>
std::vector<double> rows(const M &a) {
  std::vector<double> v;
  for (int i = 0; i < a.rows(); ++i)
    for (int j = 0; j < a.cols(); ++j) v.push_back(double(a(i, j)));
  return v;
}

template <class T>
std::vector<double> vec(const T *p, int k) {
  return std::vector<double>(p, p + k);
}

// Our f64 kernel `k` at state s of `st` (inputs widened to double): the
// reference of every value check.
template <class R, int n, class S>
std::vector<double> ref_value(const std::string &k, const S &st, int s) {
  double q[n], qd[n], qdd[n], tau[n];
  for (int i = 0; i < n; ++i) {
    q[i] = double(st.q[s * n + i]);
    qd[i] = double(st.qd[s * n + i]);
    qdd[i] = double(st.qdd[s * n + i]);
    tau[i] = double(st.tau[s * n + i]);
  }
  std::vector<double> o(4 * n * n + 64);
  auto one = [&](void (*f)(const double *, const double *, const double *, double *), const double *x,
                 int size) {
    f(q, qd, x, o.data());
    return std::vector<double>(o.begin(), o.begin() + size);
  };
  auto two = [&](std::vector<double> a, std::vector<double> b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
  };
  if (k == "M") return one(R::mass_matrix, qdd, n * n);
  if (k == "C") return one(R::coriolis_matrix, qdd, n * n);
  if (k == "C qd") return one(R::coriolis_vector, qdd, n);
  if (k == "G") return one(R::gravity, qdd, n);
  if (k == "M+C+G") return one(R::mcg, qdd, 2 * n * n + n);
  if (k == "M+Cqd+G") return one(R::mcqg, qdd, n * n + 2 * n);
  if (k == "ID") return one(R::inverse_dynamics, qdd, n);
  if (k == "FD") return one(R::forward_dynamics, tau, n);
  if (k == "FK") return one(R::fk, qdd, 16);
  if (k == "J") return one(R::jacobian, qdd, 6 * n);
  if constexpr (R::derivatives) {
    if (k == "ID d/dq") return one(R::id_dq, qdd, n * n);
    if (k == "ID d/dqd") return one(R::id_dqd, qdd, n * n);
    if (k == "FD d/dq") return one(R::fd_dq, tau, n * n);
    if (k == "FD d/dqd") return one(R::fd_dqd, tau, n * n);
    if (k == "ID d/dq+d/dqd") return two(one(R::id_dq, qdd, n * n), one(R::id_dqd, qdd, n * n));
    if (k == "FD d/dq+d/dqd") return two(one(R::fd_dq, tau, n * n), one(R::fd_dqd, tau, n * n));
  }
  fprintf(stderr, "no reference for kernel %s\n", k.c_str());
  exit(4);
}

// The kernels of one model in precision T; `Ours`, `Cas` give the functions,
// `Ref` our f64 kernels (the reference of the checks).
template <class T, class Data, class Ours, class Cas, class Ref>
void run_model(const char *name, bool f32) {
  constexpr int n = Data::n;
  constexpr bool derivatives = Ours::derivatives;
  using VecT = Eigen::Matrix<T, Eigen::Dynamic, 1>;
  using MatT = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
  pinocchio::FrameIndex fid;
  PModel<T> model = build_model<T, Data>(fid);
  PModel<T> model_nog = model;
  model_nog.gravity.setZero();
  PData<T> data(model), data_nog(model_nog);
  const bool mimic = has_mimic(model);
  double lo[n], hi[n];
  state_limits<Data>(model, lo, hi);
  VecT visc(n);
  for (int k = 0; k < n; ++k) visc[k] = T(Data::viscous[k]);

  // random states inside the limits; tau = ID(q, qd, qdd) by our f64 kernel
  std::mt19937_64 rng(20261218);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  States<T> st{n, std::vector<T>(STATES * n), std::vector<T>(STATES * n), std::vector<T>(STATES * n),
               std::vector<T>(STATES * n)};
  for (int s = 0; s < STATES; ++s) {
    double q[n], qd[n], qdd[n], tau[n];
    for (int k = 0; k < n; ++k) {
      q[k] = double(T(lo[k] + (hi[k] - lo[k]) * u(rng)));
      qd[k] = double(T(2.0 * u(rng) - 1.0));
      qdd[k] = double(T(2.0 * u(rng) - 1.0));
    }
    Ref::inverse_dynamics(q, qd, qdd, tau);
    for (int k = 0; k < n; ++k) {
      st.q[s * n + k] = T(q[k]);
      st.qd[s * n + k] = T(qd[k]);
      st.qdd[s * n + k] = T(qdd[k]);
      st.tau[s * n + k] = T(tau[k]);
    }
  }
  // Pinocchio's configurations, made once per state (not timed)
  std::vector<VecT> config;
  for (int s = 0; s < STATES; ++s) config.push_back(configuration(model, VecT(Eigen::Map<const VecT>(st.Q(s), n))));
  auto qv = [&](int s) -> const VecT & { return config[s]; };
  auto qdv = [&](int s) { return Eigen::Map<const VecT>(st.QD(s), n); };
  auto qddv = [&](int s) { return Eigen::Map<const VecT>(st.QDD(s), n); };
  auto tauv = [&](int s) { return Eigen::Map<const VecT>(st.TAU(s), n); };

  std::vector<T> out(4 * n * n + 64);
  T *o = out.data();
  std::vector<Entry> es;
  auto add = [&](const std::string &k, const std::string &who, std::function<void(int)> call,
                 std::function<std::vector<double>(int)> value) {
    es.push_back(Entry{k, who, call, value, {}, 0});
  };
  // --- ours
  auto ours = [&](const std::string &k, void (*f)(const T *, const T *, const T *, T *), int size,
                  bool fd_input) {
    auto x = [&, fd_input](int s) { return fd_input ? st.TAU(s) : st.QDD(s); };
    add(k, "generated", [=](int s) { f(st.Q(s), st.QD(s), x(s), o); },
        [=](int s) { f(st.Q(s), st.QD(s), x(s), o); return vec(o, size); });
  };
  ours("M", Ours::mass_matrix, n * n, false);
  ours("C", Ours::coriolis_matrix, n * n, false);
  ours("C qd", Ours::coriolis_vector, n, false);
  ours("G", Ours::gravity, n, false);
  ours("M+C+G", Ours::mcg, 2 * n * n + n, false);
  ours("M+Cqd+G", Ours::mcqg, n * n + 2 * n, false);
  ours("ID", Ours::inverse_dynamics, n, false);
  ours("FD", Ours::forward_dynamics, n, true);
  ours("FK", Ours::fk, 16, false);
  ours("J", Ours::jacobian, 6 * n, false);
  if constexpr (derivatives) {
    ours("ID d/dq", Ours::id_dq, n * n, false);
    ours("ID d/dqd", Ours::id_dqd, n * n, false);
    ours("FD d/dq", Ours::fd_dq, n * n, true);
    ours("FD d/dqd", Ours::fd_dqd, n * n, true);
    // both partials from the kernels returning them together (checked
    // against the two separate kernels, the reference of these rows)
    ours("ID d/dq+d/dqd", Ours::id_pair, 2 * n * n, false);
    ours("FD d/dq+d/dqd", Ours::fd_pair, 2 * n * n, true);
  }
  // --- Pinocchio
  auto sym = [&](PData<T> &d) {
    d.M.template triangularView<Eigen::StrictlyLower>() =
        d.M.transpose().template triangularView<Eigen::StrictlyLower>();
  };
  auto pin_m = [&](int s) { pinocchio::crba(model, data, qv(s)); sym(data); };
  add("M", "Pinocchio", [&](int s) { pin_m(s); clobber(); }, [&](int s) { pin_m(s); return rows(data.M); });
  if (!mimic)
    add("C", "Pinocchio", [&](int s) { pinocchio::computeCoriolisMatrix(model, data, qv(s), qdv(s)); clobber(); },
        [&](int s) { pinocchio::computeCoriolisMatrix(model, data, qv(s), qdv(s)); return rows(data.C); });
  VecT zero = VecT::Zero(n);
  add("C qd", "Pinocchio", [&](int s) { pinocchio::rnea(model_nog, data_nog, qv(s), qdv(s), zero); clobber(); },
      [&](int s) { pinocchio::rnea(model_nog, data_nog, qv(s), qdv(s), zero); return rows(data_nog.tau); });
  add("G", "Pinocchio", [&](int s) { pinocchio::computeGeneralizedGravity(model, data, qv(s)); clobber(); },
      [&](int s) { pinocchio::computeGeneralizedGravity(model, data, qv(s)); return rows(data.g); });
  auto pin_mcg = [&](int s) {
    pin_m(s);
    pinocchio::computeCoriolisMatrix(model, data, qv(s), qdv(s));
    pinocchio::computeGeneralizedGravity(model, data, qv(s));
  };
  if (!mimic)
    add("M+C+G", "Pinocchio", [&](int s) { pin_mcg(s); clobber(); },
        [&](int s) {
          pin_mcg(s);
          auto v = rows(data.M);
          auto c = rows(data.C);
          auto g = rows(data.g);
          v.insert(v.end(), c.begin(), c.end());
          v.insert(v.end(), g.begin(), g.end());
          return v;
        });
  // M, C qd and G as a Pinocchio user gets them: crba, nonLinearEffects
  // (C qd + G) and computeGeneralizedGravity, C qd = nle - g
  VecT cqd(n);
  auto pin_mcqg = [&](int s) {
    pin_m(s);
    pinocchio::nonLinearEffects(model, data, qv(s), qdv(s));
    pinocchio::computeGeneralizedGravity(model, data, qv(s));
    cqd = data.nle - data.g;
  };
  add("M+Cqd+G", "Pinocchio", [&](int s) { pin_mcqg(s); clobber(); },
      [&](int s) {
        pin_mcqg(s);
        auto v = rows(data.M);
        auto c = rows(cqd);
        auto g = rows(data.g);
        v.insert(v.end(), c.begin(), c.end());
        v.insert(v.end(), g.begin(), g.end());
        return v;
      });
  VecT tmp(n);
  auto pin_id = [&](int s) {
    pinocchio::rnea(model, data, qv(s), qdv(s), qddv(s));
    data.tau.array() += visc.array() * qdv(s).array();
  };
  add("ID", "Pinocchio", [&](int s) { pin_id(s); clobber(); }, [&](int s) { pin_id(s); return rows(data.tau); });
  auto pin_fd = [&](int s) {
    tmp = tauv(s) - (visc.array() * qdv(s).array()).matrix();
    pinocchio::aba(model, data, qv(s), qdv(s), tmp);
  };
  if (!mimic)
    add("FD", "Pinocchio", [&](int s) { pin_fd(s); clobber(); }, [&](int s) { pin_fd(s); return rows(data.ddq); });
  auto pin_fk = [&](int s) {
    pinocchio::forwardKinematics(model, data, qv(s));
    pinocchio::updateFramePlacement(model, data, fid);
  };
  add("FK", "Pinocchio", [&](int s) { pin_fk(s); clobber(); },
      [&](int s) {
        pin_fk(s);
        Eigen::Matrix<T, 4, 4> h = data.oMf[fid].toHomogeneousMatrix();
        return rows(h);
      });
  MatT jac = MatT::Zero(6, n);
  add("J", "Pinocchio",
      [&](int s) { pinocchio::computeFrameJacobian(model, data, qv(s), fid, pinocchio::LOCAL_WORLD_ALIGNED, jac); clobber(); },
      [&](int s) {
        jac.setZero();
        pinocchio::computeFrameJacobian(model, data, qv(s), fid, pinocchio::LOCAL_WORLD_ALIGNED, jac);
        return rows(jac);
      });
  // Pinocchio's analytical derivatives (Carpentier & Mansard, RSS 2018): one
  // call gives all partials (RNEA: d/dq, d/dv and the upper triangle of M;
  // ABA: d/dq, d/dv and M^-1), so they stand against our two derivative
  // kernels together. Output matrices preallocated (n x n, zeroed once; the
  // value checks below run state after state and would see any
  // accumulation). Viscous friction as in ID and FD: + B on d/dqd of ID;
  // FD runs on tau - B qd, so its d/dqd gets - M^-1 B.
  if (derivatives && !mimic) {
    auto rdq = std::make_shared<MatT>(MatT::Zero(n, n)), rdv = std::make_shared<MatT>(MatT::Zero(n, n)),
         rda = std::make_shared<MatT>(MatT::Zero(n, n));
    auto pin_did = [&, rdq, rdv, rda](int s) {
      pinocchio::computeRNEADerivatives(model, data, qv(s), qdv(s), qddv(s), *rdq, *rdv, *rda);
      rdv->diagonal() += visc;
    };
    add("ID d/dq+d/dqd", "Pinocchio", [=](int s) { pin_did(s); clobber(); },
        [=](int s) {
          pin_did(s);
          auto v = rows(*rdq);
          auto w = rows(*rdv);
          v.insert(v.end(), w.begin(), w.end());
          return v;
        });
    auto adq = std::make_shared<MatT>(MatT::Zero(n, n)), adv = std::make_shared<MatT>(MatT::Zero(n, n)),
         adt = std::make_shared<MatT>(MatT::Zero(n, n));
    auto pin_dfd = [&, adq, adv, adt](int s) {
      tmp = tauv(s) - (visc.array() * qdv(s).array()).matrix();
      pinocchio::computeABADerivatives(model, data, qv(s), qdv(s), tmp, *adq, *adv, *adt);
      adv->noalias() -= *adt * visc.asDiagonal();
    };
    add("FD d/dq+d/dqd", "Pinocchio", [=](int s) { pin_dfd(s); clobber(); },
        [=](int s) {
          pin_dfd(s);
          auto v = rows(*adq);
          auto w = rows(*adv);
          v.insert(v.end(), w.begin(), w.end());
          return v;
        });
  }
  // --- CasADi (the functions models.hpp lists for the model: a model with
  // a mimic joint has no ABA and no Coriolis-matrix trace)
  const std::vector<CasFn<T>> cas_fns = Cas::fns();
  auto find = [&](const std::string &key) -> const CasFn<T> * {
    for (const auto &f : cas_fns)
      if (key == f.key) return &f;
    return nullptr;
  };
  auto cas = [&](const std::string &k, const std::string &key, int r, int cols, bool fd_input) {
    const CasFn<T> *fn = find(key);
    if (!fn) return;
    auto cp = std::make_shared<Casadi<T>>(fn->f, fn->work);
    auto x = [&, fd_input](int s) { return fd_input ? st.TAU(s) : st.QDD(s); };
    add(k, std::string("CasADi ") + fn->form, [=](int s) { (*cp)(st.Q(s), st.QD(s), x(s), o); clobber(); },
        [=](int s) {
          (*cp)(st.Q(s), st.QD(s), x(s), o);
          auto v = vec(o, r * cols);
          col_to_row(v, 0, r, cols);
          return v;
        });
  };
  cas("M", "ne_m", n, n, false);
  cas("C qd", "ne_cqd", n, 1, false);
  cas("G", "ne_g", n, 1, false);
  cas("ID", "ne_id", n, 1, false);
  cas("FD", "aba_fd", n, 1, true);
  cas("FK", "fk", 4, 4, false);
  cas("J", "jac", 6, n, false);
  if (const CasFn<T> *fn = find("lag_mcg")) {
    auto cp = std::make_shared<Casadi<T>>(fn->f, fn->work);
    add("M+C+G", std::string("CasADi ") + fn->form,
        [=](int s) { (*cp)(st.Q(s), st.QD(s), st.QDD(s), o, o + n * n, o + 2 * n * n); clobber(); },
        [=](int s) {
          (*cp)(st.Q(s), st.QD(s), st.QDD(s), o, o + n * n, o + 2 * n * n);
          auto v = vec(o, 2 * n * n + n);
          col_to_row(v, 0, n, n);
          col_to_row(v, n * n, n, n);
          return v;
        });
  }
  if (find("ne_m") && find("ne_cqd") && find("ne_g")) {
    // M, C qd, G by the three traces called one after the other
    auto cm = std::make_shared<Casadi<T>>(find("ne_m")->f, find("ne_m")->work),
         cc = std::make_shared<Casadi<T>>(find("ne_cqd")->f, find("ne_cqd")->work),
         cg = std::make_shared<Casadi<T>>(find("ne_g")->f, find("ne_g")->work);
    auto call = [=](int s) {
      (*cm)(st.Q(s), st.QD(s), st.QDD(s), o);
      (*cc)(st.Q(s), st.QD(s), st.QDD(s), o + n * n);
      (*cg)(st.Q(s), st.QD(s), st.QDD(s), o + n * n + n);
    };
    add("M+Cqd+G", std::string("CasADi ") + Cas::mcqg_form, [=](int s) { call(s); clobber(); },
        [=](int s) {
          call(s);
          auto v = vec(o, n * n + 2 * n);
          col_to_row(v, 0, n, n);
          return v;
        });
  }
  if constexpr (derivatives) {
    cas("ID d/dq", "ne_id_dq", n, n, false);
    cas("ID d/dqd", "ne_id_dqd", n, n, false);
    cas("FD d/dq", "aba_fd_dq", n, n, true);
    cas("FD d/dqd", "aba_fd_dqd", n, n, true);
  }
  if (mimic)
    fprintf(stderr,
            "%s %s: a mimic joint: no Pinocchio C, M+C+G, FD or derivatives, no CasADi ABA or Coriolis matrix "
            "(Pinocchio 4.1's aba, computeCoriolisMatrix and analytical derivatives do not take mimic joints)\n",
            name, f32 ? "f32" : "f64");

  // --- value checks against our kernel (the first entry of each kernel is ours);
  // the reference is our f64 kernel at the same (rounded) inputs
  for (auto &e : es) {
    double worst = 0;  // the largest |diff| / max|ref| over the states
    for (int s = 0; s < CHECK_STATES; ++s) {
      std::vector<double> got = e.value(s);
      std::vector<double> ref = ref_value<Ref, n>(e.kernel, st, s);
      if (got.size() != ref.size()) {
        fprintf(stderr, "%s %s %s: %zu outputs, reference %zu\n", name, e.kernel.c_str(), e.who.c_str(),
                got.size(), ref.size());
        exit(4);
      }
      double scale = 0, err = 0;
      size_t at = 0;
      for (size_t i = 0; i < ref.size(); ++i) scale = std::max(scale, std::fabs(ref[i]));
      for (size_t i = 0; i < ref.size(); ++i) {
        double d = std::fabs(got[i] - ref[i]);
        if (!(d <= err)) { err = d; at = i; }
      }
      double tol = tolerance(f32) * std::max(scale, 1e-300);
      worst = std::max(worst, err / std::max(scale, 1e-300));
      if (!(err <= tol)) {
        fprintf(stderr,
                "MISMATCH %s %s %s (%s) at state %d, entry %zu: %.17g vs reference %.17g "
                "(|diff| %.3g > %.3g = %.0e x max|ref| %.3g)\n",
                name, f32 ? "f32" : "f64", e.kernel.c_str(), e.who.c_str(), s, at, got[at], ref[at], err, tol,
                tolerance(f32), scale);
        exit(5);
      }
    }
    if (CHECKS) fprintf(CHECKS, "%s\t%s\t%s\t%s\t%.3e\n", name, f32 ? "f32" : "f64", e.kernel.c_str(), e.who.c_str(), worst);
  }
  if (CHECKS) fflush(CHECKS);
  fprintf(stderr, "%s %s: %zu entries agree at %d states (tolerance %.0e of each output's max magnitude)\n",
          name, f32 ? "f32" : "f64", es.size(), CHECK_STATES, tolerance(f32));

  // --- calibrate batch sizes (~20 us a batch), then interleaved rounds
  using clk = std::chrono::steady_clock;
  std::vector<int> batch(es.size());
  for (size_t i = 0; i < es.size(); ++i) {
    auto t0 = clk::now();
    int calls = 0;
    while (std::chrono::duration<double>(clk::now() - t0).count() < 2e-3) {
      for (int s = 0; s < STATES; ++s) es[i].call(s);
      calls += STATES;
    }
    double per = std::chrono::duration<double>(clk::now() - t0).count() / calls;
    batch[i] = std::max(STATES, int(std::ceil(20e-6 / per / STATES)) * STATES);
  }
  std::vector<size_t> order(es.size());
  for (size_t i = 0; i < es.size(); ++i) order[i] = i;
  for (int r = 0; r < ROUNDS; ++r) {
    std::rotate(order.begin(), order.begin() + 1, order.end());
    for (size_t i : order) {
      auto t0 = clk::now();
      for (int c = 0; c < batch[i]; c += STATES)
        for (int s = 0; s < STATES; ++s) es[i].call(s);
      es[i].samples.push_back(std::chrono::duration<double, std::nano>(clk::now() - t0).count() / batch[i]);
    }
  }
  for (auto &e : es) {
    std::sort(e.samples.begin(), e.samples.end());
    e.median = e.samples[e.samples.size() / 2];
  }
  // --- table rows: model | prec | kernel | generated | Pinocchio | ratio | CasADi | ratio | CasADi form
  std::vector<std::string> kernels;
  for (auto &e : es)
    if (std::find(kernels.begin(), kernels.end(), e.kernel) == kernels.end()) kernels.push_back(e.kernel);
  for (auto &k : kernels) {
    double ours_ns = 0, pin = 0, ca = 0;
    std::string form = "";
    for (auto &e : es) {
      if (e.kernel != k) continue;
      if (e.who == "generated") ours_ns = e.median;
      else if (e.who == "Pinocchio") pin = e.median;
      else { ca = e.median; form = e.who.substr(e.who.find(' ') == std::string::npos ? e.who.size() : e.who.find(' ') + 1); }
    }
    auto cell = [](double v) {
      char b[64];
      if (v == 0) return std::string("—");
      snprintf(b, sizeof b, v < 100 ? "%.1f" : "%.0f", v);
      return std::string(b);
    };
    auto ratio = [&](double v) {
      char b[64];
      if (v == 0 || ours_ns == 0) return std::string("—");
      snprintf(b, sizeof b, "%.1fx", v / ours_ns);
      return std::string(b);
    };
    printf("| %s | %s | %s | %s | %s | %s | %s | %s | %s |\n", name, f32 ? "f32" : "f64", k.c_str(),
           cell(ours_ns).c_str(), cell(pin).c_str(), ratio(pin).c_str(), cell(ca).c_str(), ratio(ca).c_str(),
           form.empty() ? "—" : form.c_str());
  }
  fflush(stdout);
}

}  // namespace

// Compiled once per precision (-DPRECISION=64 or 32: the models in that
// precision; with -DURDF_MODELS=1 the URDF-derived ones) and once with
// -DPRECISION=0 (main), then linked together: one TU instantiating
// Pinocchio for both scalars needs too much memory.
void run_f64(int rounds, FILE *checks);
void run_f32(int rounds, FILE *checks);
void run_urdf_f64(int rounds, FILE *checks);
void run_urdf_f32(int rounds, FILE *checks);

#if PRECISION == 64 && !URDF_MODELS
void run_f64(int rounds, FILE *checks) {
  ROUNDS = rounds;
  CHECKS = checks;
  RUN_MODELS_F64();
}
#elif PRECISION == 32 && !URDF_MODELS
void run_f32(int rounds, FILE *checks) {
  ROUNDS = rounds;
  CHECKS = checks;
  RUN_MODELS_F32();
}
#elif PRECISION == 64
void run_urdf_f64(int rounds, FILE *checks) {
  ROUNDS = rounds;
  CHECKS = checks;
  RUN_URDF_MODELS_F64();
}
#elif PRECISION == 32
void run_urdf_f32(int rounds, FILE *checks) {
  ROUNDS = rounds;
  CHECKS = checks;
  RUN_URDF_MODELS_F32();
}
#else
// harness [rounds] [checks.tsv]: the table on stdout; with a second
// argument, the largest relative difference of every value check to that file
int main(int argc, char **argv) {
  int rounds = argc > 1 ? std::max(3, atoi(argv[1])) : 201;
  FILE *checks = argc > 2 ? fopen(argv[2], "w") : nullptr;
  if (argc > 2 && !checks) {
    perror(argv[2]);
    return 1;
  }
  fprintf(stderr, "machine: %s; %d rounds, %d states\n", machine().c_str(), rounds, STATES);
  printf("| model | precision | kernel | generated (ns) | Pinocchio (ns) | Pinocchio / generated | CasADi (ns) | CasADi / generated | CasADi form |\n");
  printf("|---|---|---|---:|---:|---:|---:|---:|---|\n");
  run_f64(rounds, checks);
  run_urdf_f64(rounds, checks);
  run_f32(rounds, checks);
  run_urdf_f32(rounds, checks);
  if (checks) fclose(checks);
  return 0;
}
#endif
