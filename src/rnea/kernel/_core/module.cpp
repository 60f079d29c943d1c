// rnea._core: the nanobind bindings of the kernel drivers and the CSV codec.
//
// Every array is checked here, once per call (dtype, C-contiguity, shape), so that the
// C++ below reads raw memory it understands; each call then releases the GIL.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include <algorithm>
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "csv.hpp"
#include "drivers.hpp"
#include "regressor.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace {

using In = nb::ndarray<nb::ro, nb::device::cpu>;
using Out = nb::ndarray<nb::device::cpu>;

std::string shape_text(const std::vector<int64_t>& shape) {
    std::string s = "(";
    for (size_t i = 0; i < shape.size(); ++i) {
        if (i) s += ", ";
        s += shape[i] < 0 ? std::string("*") : std::to_string(shape[i]);
    }
    return s + (shape.size() == 1 ? ",)" : ")");
}

template <class T, class A>
void check(const A& a, const char* name, std::vector<int64_t> shape) {
    bool ok = a.dtype() == nb::dtype<T>() && a.ndim() == shape.size();
    int64_t stride = 1;
    for (size_t d = a.ndim(); ok && d-- > 0;) {
        if (shape[d] >= 0 && int64_t(a.shape(d)) != shape[d]) ok = false;
        if (a.shape(d) > 1 && a.stride(d) != stride) ok = false;
        stride *= int64_t(a.shape(d));
    }
    if (!ok) {
        std::string got = "(";
        for (size_t d = 0; d < a.ndim(); ++d) got += (d ? ", " : "") + std::to_string(a.shape(d));
        got += a.ndim() == 1 ? ",)" : ")";
        throw std::invalid_argument(std::string("rnea._core: ") + name + " must be a C-contiguous " +
                                    (sizeof(T) == 8   ? "float64"
                                     : sizeof(T) == 4 ? "int32"
                                                      : "uint8") +
                                    " array of shape " +
                                    shape_text(shape) + ", got shape " + got);
    }
}

const double* din(const In& a, const char* name, std::vector<int64_t> shape) {
    check<double>(a, name, shape);
    return static_cast<const double*>(a.data());
}

double* dout(const Out& a, const char* name, std::vector<int64_t> shape) {
    check<double>(a, name, shape);
    return static_cast<double*>(a.data());
}

// The tree constants of Model.kernel_constants, for n joints: parent (n,) int32 with
// -1 <= parent[j] < j (parents first: no cycle), 0 <= tip < n.
rnea::Chain chain(const In& C, const In& k, const In& A, const In& G, const In& Ttip,
                  const In& parent, int tip, int64_t n) {
    if (n < 1 || n > 100000) throw std::invalid_argument("rnea._core: bad number of joints");
    rnea::Chain c;
    check<int32_t>(parent, "parent", {n});
    c.parent = static_cast<const int32_t*>(parent.data());
    for (int64_t j = 0; j < n; ++j)
        if (c.parent[j] < -1 || c.parent[j] >= j)
            throw std::invalid_argument("rnea._core: parent[j] must be -1 or an earlier link");
    if (tip < 0 || tip >= n) throw std::invalid_argument("rnea._core: tip must be a link");
    c.tip = tip;
    c.C = din(C, "C", {n, 4, 12});
    c.k = din(k, "k", {n});
    c.A = din(A, "A", {n, 6});
    c.G = din(G, "G", {n, 6, 6});
    c.Ttip = din(Ttip, "Ttip", {12});
    c.n = int(n);
    c.com = rnea::com_mask(c.G, int(n));
    c.rigid = rnea::rigid_inertias(c.G, int(n));
    rnea::tree_plan(c);
    return c;
}

// chain() with a floating base of inertia Gb (6, 6) in {b}.
rnea::Chain floating_chain(const In& C, const In& k, const In& A, const In& G, const In& Ttip,
                           const In& parent, int tip, const In& Gb, int64_t n) {
    rnea::Chain c = chain(C, k, A, G, Ttip, parent, tip, n);
    c.Gb = din(Gb, "Gb", {6, 6});
    c.base_com = rnea::com_mask(c.Gb, 1) == 1;
    c.rigid = c.rigid && rnea::rigid_inertia(c.Gb);
    rnea::tree_plan(c);  // again: the root links' pushes into the base
    return c;
}

// The floating base's rows: pose (N, 7), twist (N, 6), dtwist (N, 6) or None, g (3,).
void base_rows(rnea::Rows& r, const In& pose, const In& twist, const std::optional<In>& dtwist,
               const In& g) {
    r.pose = din(pose, "pose", {r.N, 7});
    r.twist = din(twist, "twist", {r.N, 6});
    r.dtwist = dtwist ? din(*dtwist, "dtwist", {r.N, 6}) : nullptr;
    r.g = din(g, "g", {3});
}

int64_t joints(const In& q) {
    if (q.ndim() != 2) throw std::invalid_argument("rnea._core: q must have shape (N, n)");
    return q.shape(1);
}

// Rows of (q, qd, qdd or tau) with the ends vdot0 (6,), ftip (1 or N, 6) and the loads
// fext (1 or N, n, 6), or None.
rnea::Rows rows(const rnea::Chain& c, const In& q, const In& qd, const In& qdd,
                const char* qdd_name, const In& vdot0, const In& ftip,
                const std::optional<In>& fext, bool state = true, int64_t qdd_cols = -1) {
    const int64_t N = q.shape(0), n = c.n;
    rnea::Rows r;
    r.m = c;
    r.N = N;
    r.q = state ? din(q, "q", {N, n}) : nullptr;  // state false: a simulation's own arrays
    r.qd = state ? din(qd, "qd", {N, n}) : nullptr;
    // qdd_cols: n by default; n + 6 for the tau of a floating base (its wrench first).
    r.qdd = din(qdd, qdd_name, {N, qdd_cols < 0 ? n : qdd_cols});
    r.vdot0 = din(vdot0, "vdot0", {6});
    if (ftip.ndim() != 2 || !(ftip.shape(0) == 1 || int64_t(ftip.shape(0)) == N))
        throw std::invalid_argument("rnea._core: ftip must have shape (1, 6) or (N, 6)");
    r.ftip = din(ftip, "ftip", {-1, 6});
    r.nftip = ftip.shape(0);
    r.fext = nullptr;
    r.nfext = 0;
    if (fext) {
        const In& f = *fext;
        if (f.ndim() != 3 || !(f.shape(0) == 1 || int64_t(f.shape(0)) == N))
            throw std::invalid_argument("rnea._core: fext must have shape (1, b, 6) or (N, b, 6)");
        r.fext = din(f, "fext", {-1, r.bodies(), 6});
        r.nfext = f.shape(0);
    }
    return r;
}

// coulomb: (n,) the same both ways, or (3, n) the rows coulomb_pos, coulomb_neg, offset.
rnea::JointTerms joint_terms(int64_t n, const In& armature, const In& viscous, const In& coulomb,
                             const In& vscale) {
    const double* arm = din(armature, "armature", {n});
    const double* vis = din(viscous, "viscous", {n});
    const double* vs = din(vscale, "vscale", {n});
    if (coulomb.ndim() == 2) {
        const double* c = din(coulomb, "coulomb", {3, n});
        return {arm, vis, c, vs, c + n, c + 2 * n};
    }
    const double* c = din(coulomb, "coulomb", {n});
    return {arm, vis, c, vs, c, nullptr};
}

int threads_arg(int threads) {
    if (threads < 1) throw std::invalid_argument("rnea._core: threads must be at least 1");
    return threads;
}

}  // namespace

NB_MODULE(_core, m) {
    m.doc() = "rnea's compiled core: the Newton-Euler drivers and the CSV number codec";
    m.attr("LANES") = rnea::LANES;

    m.def("newton_euler",
          [](In C, In k, In A, In G, In Ttip, In parent, int tip, In q, In qd, In qdd, In vdot0,
             In ftip, std::optional<In> fext, Out tau, Out T, Out V, Out Vd, Out F, bool dump,
             int threads) {
              rnea::Rows r = rows(chain(C, k, A, G, Ttip, parent, tip, joints(q)), q, qd, qdd,
                                  "qdd", vdot0, ftip, fext);
              const int64_t N = r.N, n = r.m.n;
              double* t = dout(tau, "tau", {N, n});
              double *pT = nullptr, *pV = nullptr, *pVd = nullptr, *pF = nullptr;
              if (dump) {
                  pT = dout(T, "T", {n, 12, N});
                  pV = dout(V, "V", {n, 6, N});
                  pVd = dout(Vd, "Vd", {n, 6, N});
                  pF = dout(F, "F", {n, 6, N});
              }
              threads = threads_arg(threads);
              nb::gil_scoped_release release;
              rnea::newton_euler(r, t, dump, pT, pV, pVd, pF, threads);
          },
          "C"_a, "k"_a, "A"_a, "G"_a, "Ttip"_a, "parent"_a, "tip"_a, "q"_a, "qd"_a, "qdd"_a,
          "vdot0"_a, "ftip"_a, "fext"_a.none(), "tau"_a, "T"_a, "V"_a, "Vd"_a, "F"_a, "dump"_a,
          "threads"_a,
          "tau (N, n) = ID(q, qd, qdd, ftip, fext) for q, qd, qdd (N, n), ftip (1 or N, 6),\n"
          "fext (1 or N, n, 6) or None; with dump, T (n, 12, N) and V, Vd, F (n, 6, N) too\n"
          "(else not touched).");

    m.def("floating_newton_euler",
          [](In C, In k, In A, In G, In Ttip, In parent, int tip, In Gb, In q, In qd, In qdd,
             In pose, In twist, In dtwist, In g, In vdot0, In ftip, std::optional<In> fext, Out tau,
             Out T, Out V, Out Vd, Out F, bool dump, int threads) {
              const rnea::Chain c = floating_chain(C, k, A, G, Ttip, parent, tip, Gb, joints(q));
              // vdot0 (6,): set_ends writes it, set_base overwrites it: gravity is g.
              rnea::Rows r = rows(c, q, qd, qdd, "qdd", vdot0, ftip, fext);
              base_rows(r, pose, twist, dtwist, g);
              const int64_t N = r.N, n = r.m.n;
              double* t = dout(tau, "tau", {N, n + 6});
              double *pT = nullptr, *pV = nullptr, *pVd = nullptr, *pF = nullptr;
              if (dump) {
                  pT = dout(T, "T", {n + 1, 12, N});
                  pV = dout(V, "V", {n + 1, 6, N});
                  pVd = dout(Vd, "Vd", {n + 1, 6, N});
                  pF = dout(F, "F", {n + 1, 6, N});
              }
              threads = threads_arg(threads);
              nb::gil_scoped_release release;
              rnea::newton_euler(r, t, dump, pT, pV, pVd, pF, threads);
          },
          "C"_a, "k"_a, "A"_a, "G"_a, "Ttip"_a, "parent"_a, "tip"_a, "Gb"_a, "q"_a, "qd"_a,
          "qdd"_a, "pose"_a, "twist"_a, "dtwist"_a, "g"_a, "vdot0"_a, "ftip"_a, "fext"_a.none(), "tau"_a,
          "T"_a, "V"_a, "Vd"_a, "F"_a, "dump"_a, "threads"_a,
          "A floating base: tau (N, n + 6) = (residual wrench (m, f) on {b}, joint torques)\n"
          "for q, qd, qdd (N, n), the base's pose (N, 7), twist, dtwist (N, 6), gravity g (3,)\n"
          "in {s}, fext (1 or N, n + 1, 6) or None; dumps (n + 1, ...), 0 the base.");

    m.def("floating_mass_matrix",
          [](In C, In k, In A, In G, In Ttip, In parent, int tip, In Gb, In q, In armature,
             Out Mq, int threads) {
              const rnea::Chain c = floating_chain(C, k, A, G, Ttip, parent, tip, Gb, joints(q));
              const int64_t N = q.shape(0), n = c.n;
              rnea::Rows r;
              r.m = c;
              r.N = N;
              r.q = din(q, "q", {N, n});
              r.qd = r.qdd = r.vdot0 = r.ftip = r.fext = nullptr;
              r.nftip = 1;
              r.nfext = 0;
              const double* arm = din(armature, "armature", {n});
              double* out = dout(Mq, "Mq", {N, n + 6, n + 6});
              threads = threads_arg(threads);
              nb::gil_scoped_release release;
              rnea::mass_matrix(r, arm, out, threads);
          },
          "C"_a, "k"_a, "A"_a, "G"_a, "Ttip"_a, "parent"_a, "tip"_a, "Gb"_a, "q"_a,
          "armature"_a, "Mq"_a, "threads"_a,
          "Mq (N, n + 6, n + 6) = M(q) + diag(0, armature) by the CRBA, the base's body twist\n"
          "first.");

    m.def("floating_forward_dynamics",
          [](In C, In k, In A, In G, In Ttip, In parent, int tip, In Gb, In q, In qd, In tau,
             In pose, In twist, In g, In vdot0, In ftip, std::optional<In> fext, In armature,
             In viscous, In coulomb, In vscale, Out qdd, Out ok, int threads) {
              const rnea::Chain c = floating_chain(C, k, A, G, Ttip, parent, tip, Gb, joints(q));
              rnea::Rows r = rows(c, q, qd, tau, "tau", vdot0, ftip, fext, true, c.n + 6);
              base_rows(r, pose, twist, std::nullopt, g);
              const rnea::JointTerms jt = joint_terms(r.m.n, armature, viscous, coulomb, vscale);
              double* out = dout(qdd, "qdd", {r.N, r.m.n + 6});
              check<uint8_t>(ok, "ok", {r.N});
              uint8_t* pok = static_cast<uint8_t*>(ok.data());
              threads = threads_arg(threads);
              nb::gil_scoped_release release;
              rnea::forward_dynamics(r, jt, out, pok, threads);
          },
          "C"_a, "k"_a, "A"_a, "G"_a, "Ttip"_a, "parent"_a, "tip"_a, "Gb"_a, "q"_a, "qd"_a,
          "tau"_a, "pose"_a, "twist"_a, "g"_a, "vdot0"_a, "ftip"_a, "fext"_a.none(), "armature"_a,
          "viscous"_a, "coulomb"_a, "vscale"_a, "qdd"_a, "ok"_a, "threads"_a,
          "A floating base: (Vdot_b, qdd) (N, n + 6) by the ABA from tau (N, n + 6) (the wrench\n"
          "(m, f) on {b} first), the base's pose (N, 7) and twist (N, 6), gravity g (3,) in {s}.");

    m.def("mass_matrix",
          [](In C, In k, In A, In G, In Ttip, In parent, int tip, In q, In armature, Out Mq,
             int threads) {
              const rnea::Chain c = chain(C, k, A, G, Ttip, parent, tip, joints(q));
              const int64_t N = q.shape(0), n = c.n;
              rnea::Rows r;
              r.m = c;
              r.N = N;
              r.q = din(q, "q", {N, n});
              r.qd = r.qdd = r.vdot0 = r.ftip = r.fext = nullptr;
              r.nftip = 1;
              r.nfext = 0;
              const double* arm = din(armature, "armature", {n});
              double* out = dout(Mq, "Mq", {N, n, n});
              threads = threads_arg(threads);
              nb::gil_scoped_release release;
              rnea::mass_matrix(r, arm, out, threads);
          },
          "C"_a, "k"_a, "A"_a, "G"_a, "Ttip"_a, "parent"_a, "tip"_a, "q"_a, "armature"_a,
          "Mq"_a, "threads"_a,
          "Mq (N, n, n) = M(q) + diag(armature) for q (N, n), by the CRBA.");

    m.def("forward_dynamics",
          [](In C, In k, In A, In G, In Ttip, In parent, int tip, In q, In qd, In tau,
             In vdot0, In ftip, std::optional<In> fext, In armature, In viscous, In coulomb,
             In vscale, Out qdd, Out ok, int threads) {
              rnea::Rows r = rows(chain(C, k, A, G, Ttip, parent, tip, joints(q)), q, qd, tau,
                                  "tau", vdot0, ftip, fext);
              const rnea::JointTerms jt = joint_terms(r.m.n, armature, viscous, coulomb, vscale);
              double* out = dout(qdd, "qdd", {r.N, r.m.n});
              check<uint8_t>(ok, "ok", {r.N});
              uint8_t* pok = static_cast<uint8_t*>(ok.data());
              threads = threads_arg(threads);
              nb::gil_scoped_release release;
              rnea::forward_dynamics(r, jt, out, pok, threads);
          },
          "C"_a, "k"_a, "A"_a, "G"_a, "Ttip"_a, "parent"_a, "tip"_a, "q"_a, "qd"_a, "tau"_a,
          "vdot0"_a, "ftip"_a, "fext"_a.none(), "armature"_a, "viscous"_a, "coulomb"_a,
          "vscale"_a, "qdd"_a, "ok"_a, "threads"_a,
          "qdd (N, n) = (M + diag(armature))^-1 (tau - ID(q, qd, 0, ftip, fext) - friction(qd)) by\n"
          "the ABA; ok (N,) uint8 = 0 and qdd = NaN where a D_i <= 0 or q is not finite.");

    m.def("simulate",
          [](In C, In k, In A, In G, In Ttip, In parent, int tip, In t, In tau, In ftip,
             std::optional<In> fext, In vdot0, In armature, In viscous, In coulomb, In vscale,
             double dt, Out q, Out qd, Out qdd) {
              const rnea::Chain c = chain(C, k, A, G, Ttip, parent, tip, joints(tau));
              const int64_t K = tau.shape(0), n = c.n;
              if (K < 1) throw std::invalid_argument("rnea._core: simulate needs a row");
              const double* pt = din(t, "t", {K});
              double* pq = dout(q, "q", {K, n});
              double* pqd = dout(qd, "qd", {K, n});
              double* pqdd = dout(qdd, "qdd", {K, n});
              rnea::Rows r = rows(c, tau, tau, tau, "tau", vdot0, ftip, fext);
              const rnea::JointTerms jt = joint_terms(n, armature, viscous, coulomb, vscale);
              rnea::SimResult res;
              {
                  nb::gil_scoped_release release;
                  res = rnea::simulate(r, jt, pt, dt, pq, pqd, pqdd);
              }
              return std::make_tuple(res.status, res.row, res.time);
          },
          "C"_a, "k"_a, "A"_a, "G"_a, "Ttip"_a, "parent"_a, "tip"_a, "t"_a, "tau"_a, "ftip"_a,
          "fext"_a.none(), "vdot0"_a, "armature"_a, "viscous"_a, "coulomb"_a, "vscale"_a,
          "dt"_a, "q"_a, "qd"_a, "qdd"_a,
          "kernel.simulate_rows: RK4 from (q[0], qd[0]) at t[0] through t (K,) under tau (K, n);\n"
          "fills q[1:], qd[1:], qdd; returns (status, row, time).");

    m.def("simulate_floating",
          [](In C, In k, In A, In G, In Ttip, In parent, int tip, In Gb, In t, In tau, In ftip,
             std::optional<In> fext, In vdot0, In g, In armature, In viscous, In coulomb,
             In vscale, double dt, Out pose, Out twist, Out q, Out qd, Out acc) {
              if (tau.ndim() != 2 || tau.shape(1) < 7)
                  throw std::invalid_argument("rnea._core: tau must have shape (K, n + 6)");
              const int64_t K = tau.shape(0), n = int64_t(tau.shape(1)) - 6;
              const rnea::Chain c = floating_chain(C, k, A, G, Ttip, parent, tip, Gb, n);
              if (K < 1) throw std::invalid_argument("rnea._core: simulate needs a row");
              const double* pt = din(t, "t", {K});
              double* pp = dout(pose, "pose", {K, 7});
              double* ptw = dout(twist, "twist", {K, 6});
              double* pq = dout(q, "q", {K, n});
              double* pqd = dout(qd, "qd", {K, n});
              double* pacc = dout(acc, "acc", {K, n + 6});
              rnea::Rows r = rows(c, tau, tau, tau, "tau", vdot0, ftip, fext, false, n + 6);
              r.g = din(g, "g", {3});
              const rnea::JointTerms jt = joint_terms(n, armature, viscous, coulomb, vscale);
              rnea::SimResult res;
              {
                  nb::gil_scoped_release release;
                  res = rnea::simulate_floating(r, jt, pt, dt, pp, ptw, pq, pqd, pacc);
              }
              return std::make_tuple(res.status, res.row, res.time);
          },
          "C"_a, "k"_a, "A"_a, "G"_a, "Ttip"_a, "parent"_a, "tip"_a, "Gb"_a, "t"_a, "tau"_a,
          "ftip"_a, "fext"_a.none(), "vdot0"_a, "g"_a, "armature"_a, "viscous"_a, "coulomb"_a,
          "vscale"_a, "dt"_a, "pose"_a, "twist"_a, "q"_a, "qd"_a, "acc"_a,
          "kernel.simulate_floating_rows: RK4 on SE(3) x R^n from row 0 through t (K,) under\n"
          "tau (K, n + 6); fills pose, twist, q, qd from row 1, acc; returns (status, row, time).");

    m.def("csv_lines",
          [](In buf) {
              check<uint8_t>(buf, "buf", {-1});
              return rnea::csv_lines(static_cast<const char*>(buf.data()), buf.shape(0));
          },
          "buf"_a, "Lines in buf (uint8): the newlines, plus one for a last line without its own.");

    m.def("csv_parse",
          [](In buf, int ncol, In slot, Out out, int threads) {
              check<uint8_t>(buf, "buf", {-1});
              check<int32_t>(slot, "slot", {ncol});
              if (out.ndim() != 2) throw std::invalid_argument("rnea._core: out must be 2-d");
              const int64_t rows_ = out.shape(1);
              double* o = dout(out, "out", {-1, rows_});
              const int32_t* s = static_cast<const int32_t*>(slot.data());
              for (int j = 0; j < ncol; ++j)
                  if (s[j] >= int64_t(out.shape(0)))
                      throw std::invalid_argument("rnea._core: slot beyond out's rows");
              threads = threads_arg(threads);
              nb::gil_scoped_release release;
              return rnea::csv_parse(static_cast<const char*>(buf.data()), buf.shape(0), ncol, s,
                                     o, rows_, threads);
          },
          "buf"_a, "ncol"_a, "slot"_a, "out"_a, "threads"_a,
          "Parse the whole data lines buf (uint8) of ncol fields into out (k, csv_lines(buf)),\n"
          "field j into row slot[j] (int32, -1: skipped); the rows parsed, or -1 when the\n"
          "piece is not plain (quotes, spaces, blank lines, nan, ragged lines...).");

    m.def("csv_max_field", &rnea::csv_max_field, "precision"_a,
          "Bytes a value takes at most in csv_format, with its separator (precision 0: shortest).");

    m.def("csv_format",
          [](nb::sequence columns, int64_t lo, int64_t hi, Out out, int threads, int precision) {
              std::vector<In> keep;
              std::vector<const double*> cols;
              for (nb::handle h : columns) {
                  In c = nb::cast<In>(h);
                  check<double>(c, "a column", {-1});
                  if (int64_t(c.shape(0)) < hi)
                      throw std::invalid_argument("rnea._core: a column is shorter than hi");
                  cols.push_back(static_cast<const double*>(c.data()));
                  keep.push_back(c);
              }
              check<uint8_t>(out, "out", {-1});
              if (precision < 0 || precision > 100)
                  throw std::invalid_argument("rnea._core: precision must be 0..100");
              if (lo < 0 || hi < lo)
                  throw std::invalid_argument("rnea._core: bad row range");
              const int64_t ncol = int64_t(cols.size());
              if ((hi - lo) * ncol * rnea::csv_max_field(precision) > int64_t(out.shape(0)))
                  throw std::invalid_argument("rnea._core: the format buffer is too small");
              threads = threads_arg(threads);
              nb::gil_scoped_release release;
              return rnea::csv_format(cols.data(), int32_t(ncol), lo, hi,
                                      static_cast<char*>(out.data()), threads, precision);
          },
          "columns"_a, "lo"_a, "hi"_a, "out"_a, "threads"_a, "precision"_a = 0,
          "Rows lo..hi-1 of the float64 columns as CSV lines (LF) into out (uint8, of at least\n"
          "(hi - lo) * len(columns) * csv_max_field(precision) bytes); the bytes written.\n"
          "precision 0: shortest round trip laid out as polars does; else %.<precision>g.");

    m.def("_sincos",
          [](In x, Out s, Out c) {
              const int64_t N = x.ndim() == 1 ? int64_t(x.shape(0)) : -1;
              const double* px = din(x, "x", {N});
              double* ps = dout(s, "s", {N});
              double* pc = dout(c, "c", {N});
              for (int64_t b = 0; b < N; b += rnea::LANES) {
                  const int nl = int(std::min<int64_t>(rnea::LANES, N - b));
                  rnea::sincos_lanes(1.0, px + b, ps + b, pc + b, nl);
              }
          },
          "x"_a, "s"_a, "c"_a, "s, c (N,) = the kernel's sin x, cos x (a test hook).");

    m.def("isas", &rnea::isas, "The instruction sets this CPU can run the drivers with.");
    m.def("_use_isa", &rnea::use_isa, "name"_a,
          "Run the drivers with this instruction set from now on (a test hook); False if the\n"
          "CPU can't.");

    m.def("isa", &rnea::isa, "The instruction set the drivers run with on this CPU.");

    m.def("regressor",
          [](In T, In V, In Vd, In A, In parent, int fb, Out Y, int threads) {
              const int64_t slots = T.ndim() == 3 ? int64_t(T.shape(0)) : -1;
              const int64_t N = T.ndim() == 3 ? int64_t(T.shape(2)) : -1;
              if (slots < 1 || (fb != 0 && fb != 1) || slots - fb < 1)
                  throw std::invalid_argument("rnea._core: bad regressor slots");
              const double* pT = din(T, "T", {slots, 12, N});
              const double* pV = din(V, "V", {slots, 6, N});
              const double* pVd = din(Vd, "Vd", {slots, 6, N});
              const double* pA = din(A, "A", {slots - fb, 6});
              check<int32_t>(parent, "parent", {slots});
              const int32_t* pp = static_cast<const int32_t*>(parent.data());
              for (int64_t k = 0; k < slots; ++k)
                  if (pp[k] < -1 || pp[k] >= k)
                      throw std::invalid_argument("rnea._core: parent[k] must be -1 or earlier");
              const int64_t P = Y.ndim() == 3 ? int64_t(Y.shape(2)) : -1;
              if (P < 10 * slots) throw std::invalid_argument("rnea._core: Y has too few columns");
              double* pY = dout(Y, "Y", {N, 6 * fb + slots - fb, P});
              threads = threads_arg(threads);
              nb::gil_scoped_release release;
              rnea::regressor_rows(pT, pV, pVd, pA, pp, int(slots), fb, N, P, pY, threads);
          },
          "T"_a, "V"_a, "Vd"_a, "A"_a, "parent"_a, "fb"_a, "Y"_a, "threads"_a,
          "The rigid bodies' columns of the regressor Y (N, 6 fb + n, P) from the kernel's\n"
          "dump T (slots, 12, N), V, Vd (slots, 6, N), screws A (n, 6) and parent slots\n"
          "(slots,) int32 (fb = 1: slot 0 the floating base); see rnea.kernel.regressor.");

    void bind_derivatives(nb::module_&);  // below
    bind_derivatives(m);
}

// The derivatives of inverse dynamics (derivatives.hpp).
#include "derivatives.hpp"

void bind_derivatives(nb::module_& m) {
    m.def("id_derivatives",
          [](In C, In k, In A, In G, In Ttip, In parent, int tip, In q, In qd, In qdd,
             In vdot0, In ftip, std::optional<In> fext, In armature, In viscous, In coulomb,
             In vscale, Out dq, Out dqd, Out dqdd, int threads) {
              rnea::Rows r = rows(chain(C, k, A, G, Ttip, parent, tip, joints(q)), q, qd, qdd,
                                  "qdd", vdot0, ftip, fext);
              const rnea::JointTerms jt = joint_terms(r.m.n, armature, viscous, coulomb, vscale);
              const int64_t N = r.N, n = r.m.n;
              double* pq = dout(dq, "dq", {N, n, n});
              double* pqd = dout(dqd, "dqd", {N, n, n});
              double* pqdd = dout(dqdd, "dqdd", {N, n, n});
              threads = threads_arg(threads);
              nb::gil_scoped_release release;
              rnea::id_derivatives(r, jt, pq, pqd, pqdd, threads);
          },
          "C"_a, "k"_a, "A"_a, "G"_a, "Ttip"_a, "parent"_a, "tip"_a, "q"_a, "qd"_a, "qdd"_a,
          "vdot0"_a, "ftip"_a, "fext"_a.none(), "armature"_a, "viscous"_a, "coulomb"_a,
          "vscale"_a, "dq"_a, "dqd"_a, "dqdd"_a, "threads"_a,
          "dq, dqd, dqdd (N, n, n) = d tau_i / d (q_j, qd_j, qdd_j) of ID(q, qd, qdd, ftip,\n"
          "fext) + armature qdd + friction(qd), [row][i][j].");

    m.def("floating_id_derivatives",
          [](In C, In k, In A, In G, In Ttip, In parent, int tip, In Gb, In q, In qd, In qdd,
             In pose, In twist, In dtwist, In g, In vdot0, In ftip, std::optional<In> fext,
             In armature, In viscous, In coulomb, In vscale, Out dq, Out dqd, Out dqdd,
             int threads) {
              const rnea::Chain c = floating_chain(C, k, A, G, Ttip, parent, tip, Gb, joints(q));
              rnea::Rows r = rows(c, q, qd, qdd, "qdd", vdot0, ftip, fext);
              base_rows(r, pose, twist, dtwist, g);
              const rnea::JointTerms jt = joint_terms(r.m.n, armature, viscous, coulomb, vscale);
              const int64_t N = r.N, nv = r.m.n + 6;
              double* pq = dout(dq, "dq", {N, nv, nv});
              double* pqd = dout(dqd, "dqd", {N, nv, nv});
              double* pqdd = dout(dqdd, "dqdd", {N, nv, nv});
              threads = threads_arg(threads);
              nb::gil_scoped_release release;
              rnea::id_derivatives(r, jt, pq, pqd, pqdd, threads);
          },
          "C"_a, "k"_a, "A"_a, "G"_a, "Ttip"_a, "parent"_a, "tip"_a, "Gb"_a, "q"_a, "qd"_a,
          "qdd"_a, "pose"_a, "twist"_a, "dtwist"_a, "g"_a, "vdot0"_a, "ftip"_a, "fext"_a.none(),
          "armature"_a, "viscous"_a, "coulomb"_a, "vscale"_a, "dq"_a, "dqd"_a, "dqdd"_a,
          "threads"_a,
          "A floating base: dq, dqd, dqdd (N, n + 6, n + 6), the base first (rows: its\n"
          "residual wrench (m, f); columns: a body twist (w, v) right-multiplying its pose,\n"
          "its body twist, its twist's derivative), [row][i][j].");
}
