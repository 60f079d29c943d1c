// rnea._core: the nanobind bindings of the kernel drivers: a Model object, one method per
// algorithm, either base.
//
// A Model copies and checks the model's constants once; its per-thread workspaces are
// kept across calls. Every row array of a call is checked here (dtype, C-contiguity,
// shape), so that the C++ below reads raw memory it understands; each call then
// releases the GIL.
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

#include "drivers.hpp"
#include "contacts.hpp"
#include "contact_qp.hpp"
#include "derivatives.hpp"
#include "kinematics.hpp"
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

// A checked copy of an array of that shape.
template <class T>
std::vector<T> copy(const In& a, const char* name, std::vector<int64_t> shape) {
    check<T>(a, name, shape);
    const T* p = static_cast<const T*>(a.data());
    int64_t count = 1;
    for (int64_t d : shape) count *= d;
    return std::vector<T>(p, p + count);
}

// One robot as the drivers read it: the constants of Model.kernel_constants (and a
// floating base's inertia Gb), copied and checked once, the tree's plan, and the
// workspaces of the threads of its calls.
class CoreModel {
   public:
    CoreModel(const In& C, const In& k, const In& A, const In& G, const In& Ttip,
              const In& parent, int tip, const std::optional<In>& Gb) {
        if (parent.ndim() != 1) throw std::invalid_argument("rnea._core: parent must be 1-d");
        const int64_t n = parent.shape(0);
        if (n < 1 || n > 100000) throw std::invalid_argument("rnea._core: bad number of joints");
        parent_ = copy<int32_t>(parent, "parent", {n});
        for (int64_t j = 0; j < n; ++j)
            if (parent_[j] < -1 || parent_[j] >= j)
                throw std::invalid_argument("rnea._core: parent[j] must be -1 or an earlier link");
        if (tip < 0 || tip >= n) throw std::invalid_argument("rnea._core: tip must be a link");
        C_ = copy<double>(C, "C", {n, 4, 12});
        k_ = copy<double>(k, "k", {n});
        A_ = copy<double>(A, "A", {n, 6});
        G_ = copy<double>(G, "G", {n, 6, 6});
        Ttip_ = copy<double>(Ttip, "Ttip", {12});
        c_.C = C_.data();
        c_.k = k_.data();
        c_.A = A_.data();
        c_.G = G_.data();
        c_.Ttip = Ttip_.data();
        c_.parent = parent_.data();
        c_.n = int(n);
        c_.tip = tip;
        c_.com = rnea::com_mask(c_.G, int(n));
        c_.rigid = rnea::rigid_inertias(c_.G, int(n));
        if (Gb) {
            Gb_ = copy<double>(*Gb, "Gb", {6, 6});
            c_.Gb = Gb_.data();
            c_.base_com = rnea::com_mask(c_.Gb, 1) == 1;
            c_.rigid = c_.rigid && rnea::rigid_inertia(c_.Gb);
        }
        rnea::tree_plan(c_);
        rnea::joint_constants(c_);
        // The regressor's slots: the links, after the base (slot 0) of a floating model.
        const int fb = floating() ? 1 : 0;
        if (fb) slot_parent_.push_back(-1);
        for (int64_t j = 0; j < n; ++j) slot_parent_.push_back(parent_[j] + fb);
    }
    CoreModel(const CoreModel&) = delete;
    CoreModel& operator=(const CoreModel&) = delete;

    int n() const { return c_.n; }
    int nv() const { return floating() ? c_.n + 6 : c_.n; }
    bool floating() const { return c_.Gb != nullptr; }
    const rnea::Chain& chain() const { return c_; }
    rnea::Workspaces& workspaces() { return ws_; }
    const std::vector<int32_t>& slot_parent() const { return slot_parent_; }

   private:
    std::vector<double> C_, k_, A_, G_, Ttip_, Gb_;
    std::vector<int32_t> parent_, slot_parent_;
    rnea::Chain c_;
    rnea::Workspaces ws_;
};

using Opt = std::optional<In>;

// The gravity (3,) in {s} a floating base's call takes (nullptr for a fixed base, which
// takes none).
const double* base_gravity(bool floating, const Opt& g) {
    if (floating) {
        if (!g) throw std::invalid_argument("rnea._core: a floating base needs g");
        return din(*g, "g", {3});
    }
    if (g) throw std::invalid_argument("rnea._core: a fixed base takes no g");
    return nullptr;
}

// The map from rows of a robot's coordinates to its kernel joints (drivers.hpp's
// CoordMap): the arrays of rnea.model.coordinates.Coordinates (source, scale, shift,
// carrier) and the kernel joints' terms, copied and checked once.
class CoordinateMap {
   public:
    CoordinateMap(const In& source, const In& scale, const Opt& shift, const In& carrier,
                  const Opt& armature, const Opt& viscous, const Opt& coulomb,
                  const Opt& vscale, const Opt& vsource, const Opt& balls, int nq) {
        if (source.ndim() != 1 || carrier.ndim() != 1)
            throw std::invalid_argument("rnea._core: source and carrier must be 1-d");
        const int64_t n = source.shape(0), nu = carrier.shape(0);
        if (n < 1 || n > 100000 || nu < 1 || nu > n)
            throw std::invalid_argument("rnea._core: a map needs 1 <= nu <= n columns");
        if (nq < 0) nq = int(nu);
        src_ = copy<int32_t>(source, "source", {n});
        vsrc_ = vsource ? copy<int32_t>(*vsource, "vsource", {n}) : src_;
        carrier_ = copy<int32_t>(carrier, "carrier", {nu});
        scale_ = copy<double>(scale, "scale", {n});
        if (shift) shift_ = copy<double>(*shift, "shift", {n});
        // A ball's kernel joints: read no column, its velocity joints carry its columns.
        std::vector<int32_t> ball_of(size_t(n), -1);
        int64_t nball = 0;
        if (balls) {
            if (balls->ndim() != 2) throw std::invalid_argument("rnea._core: balls must be 2-d");
            nball = balls->shape(0);
            ball_ = copy<int32_t>(*balls, "balls", {nball, 8});
            flags_.assign(size_t(n), 0);
            for (int64_t b = 0; b < nball; ++b) {
                const int32_t* e = ball_.data() + 8 * b;
                if (e[0] < 0 || e[0] + 4 > nq || e[1] < 0 || e[1] + 3 > nu)
                    throw std::invalid_argument("rnea._core: a ball's columns out of range");
                for (int k = 0; k < 6; ++k) {
                    const int32_t j = e[2 + k];
                    if (j < 0 || j >= n || ball_of[j] >= 0 || src_[j] != -1)
                        throw std::invalid_argument(
                            "rnea._core: a ball's kernel joints must be distinct, with source -1");
                    ball_of[j] = int32_t(k < 3 ? -2 : e[1] + k - 3);
                    flags_[j] = uint8_t(k < 3 ? rnea::STILL | rnea::GIVEN : rnea::HOME);
                }
            }
        }
        for (int64_t j = 0; j < n; ++j)
            if (ball_of[j] == -1 && (src_[j] < 0 || src_[j] >= nq || vsrc_[j] < 0 || vsrc_[j] >= nu))
                throw std::invalid_argument("rnea._core: source[j] must be a column 0..nu-1");
        std::vector<uint8_t> carries(size_t(n), 0);
        for (int64_t k = 0; k < nu; ++k) {
            const int32_t j = carrier_[k];
            const bool ok = j >= 0 && j < n && !carries[j] &&
                            (ball_of[j] == -1 ? vsrc_[j] == k && scale_[j] == 1.0 : ball_of[j] == k);
            if (!ok)
                throw std::invalid_argument(
                    "rnea._core: carrier[c] must be distinct kernel joints reading column c "
                    "with scale 1");
            carries[j] = 1;
        }
        for (int64_t j = 0; j < n; ++j)
            if (!carries[j] && ball_of[j] == -1) mimic_.push_back(int32_t(j));
        for (int64_t j = 0; j < n; ++j)
            if (ball_of[j] >= 0 && !carries[j])
                throw std::invalid_argument("rnea._core: a ball's velocity joints carry its columns");
        const bool any = armature || viscous || coulomb || vscale;
        if (any && !(armature && viscous && coulomb && vscale))
            throw std::invalid_argument("rnea._core: joint terms need all four arrays");
        if (any) {
            arm_ = copy<double>(*armature, "armature", {n});
            vis_ = copy<double>(*viscous, "viscous", {n});
            coul_ = copy<double>(*coulomb, "coulomb", {3, n});
            vs_ = copy<double>(*vscale, "vscale", {n});
        }
        c_.n = int(n);
        c_.nu = int(nu);
        c_.nq = nq;
        c_.nmimic = int(mimic_.size());
        c_.nball = int(nball);
        c_.ball = ball_.data();
        c_.flags = flags_.empty() ? nullptr : flags_.data();
        c_.vsrc = vsrc_.data();
        c_.src = src_.data();
        c_.scale = scale_.data();
        c_.shift = shift ? shift_.data() : nullptr;
        c_.carrier = carrier_.data();
        c_.mimic = mimic_.data();
        c_.terms = any;
        if (any) {
            const double* c = coul_.data();
            c_.jt = {arm_.data(), vis_.data(), c, vs_.data(), c + n, c + 2 * n};
            auto nonzero = [](const double* a, int64_t count) {
                return std::any_of(a, a + count, [](double x) { return x != 0.0; });
            };
            c_.coulomb = nonzero(c, 2 * n);
            c_.offset = nonzero(c + 2 * n, n);
            c_.armature = nonzero(arm_.data(), n);
        }
    }
    CoordinateMap(const CoordinateMap&) = delete;
    CoordinateMap& operator=(const CoordinateMap&) = delete;

    const rnea::CoordMap& map() const { return c_; }

   private:
    std::vector<int32_t> src_, vsrc_, carrier_, mimic_, ball_;
    std::vector<uint8_t> flags_;
    std::vector<double> scale_, shift_, arm_, vis_, coul_, vs_;
    rnea::CoordMap c_;
};

// A floating base's rows (pose (N, 7), twist (N, 6), dtwist (N, 6) or None; gravity g
// (3,) in {s}) into r: required with a floating base, refused with a fixed one. state
// false: g only (a simulation's poses are its own outputs).
void base_rows(const CoreModel& M, rnea::Rows& r, const Opt& pose, const Opt& twist,
               const Opt& dtwist, const Opt& g, bool state = true) {
    if (!M.floating()) {
        if (pose || twist || dtwist || g)
            throw std::invalid_argument("rnea._core: a fixed base takes no pose, twist or g");
        return;
    }
    if (!g || (state && !(pose && twist)))
        throw std::invalid_argument("rnea._core: a floating base needs its pose, twist and g");
    if (state) {
        r.pose = din(*pose, "pose", {r.N, 7});
        r.twist = din(*twist, "twist", {r.N, 6});
        r.dtwist = dtwist ? din(*dtwist, "dtwist", {r.N, 6}) : nullptr;
    }
    r.g = din(*g, "g", {3});
}

int64_t row_count(const In& q, const char* name) {
    if (q.ndim() != 2)
        throw std::invalid_argument(std::string("rnea._core: ") + name + " must have shape (N, k)");
    return q.shape(0);
}

// Rows of (q, qd, qdd or tau) with the ends vdot0 (6,), ftip (1 or N, 6) and the loads
// fext (1 or N, b, 6), or None. state false: no q, qd (a simulation's own arrays).
void row_arrays(rnea::Rows& r, int64_t N, const In& q, const In& qd, const In& qdd,
                const char* qdd_name, const In& vdot0, const In& ftip, const Opt& fext,
                bool state = true, int64_t qdd_cols = -1) {
    // The joints' columns: n, or the map's nu (nq for q).
    const int64_t n = r.map != nullptr ? r.map->nu : r.m.n;
    const int64_t nq = r.map != nullptr ? r.map->nq : n;
    r.N = N;
    if (state) {
        r.q = din(q, "q", {N, nq});
        r.qd = din(qd, "qd", {N, n});
    }
    // qdd_cols: n by default; nv for the tau of a floating base (its wrench first).
    r.qdd = din(qdd, qdd_name, {N, qdd_cols < 0 ? n : qdd_cols});
    r.vdot0 = din(vdot0, "vdot0", {6});
    if (ftip.ndim() != 2 || !(ftip.shape(0) == 1 || int64_t(ftip.shape(0)) == N))
        throw std::invalid_argument("rnea._core: ftip must have shape (1, 6) or (N, 6)");
    r.ftip = din(ftip, "ftip", {-1, 6});
    r.nftip = ftip.shape(0);
    if (fext) {
        const In& f = *fext;
        if (f.ndim() != 3 || !(f.shape(0) == 1 || int64_t(f.shape(0)) == N))
            throw std::invalid_argument("rnea._core: fext must have shape (1, b, 6) or (N, b, 6)");
        r.fext = din(f, "fext", {-1, r.bodies(), 6});
        r.nfext = f.shape(0);
    }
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

// The arguments of a call on a table's columns: the columns (at least `used` of them),
// each a 1-d float64 array of N rows at any stride (0: one value for every row), read
// where they lie (the pointers and strides, in elements, kept here); the stats arrays
// peak (K,) float64 and bad (K,) int64, C-contiguous.
using Col = nb::ndarray<nb::ro, double, nb::ndim<1>, nb::device::cpu>;
struct ColumnArgs {
    std::vector<const double*> ptr;
    std::vector<int64_t> stride;
    rnea::Columns columns;
    rnea::ColumnStats stats;
    ColumnArgs(const std::vector<Col>& cols, int64_t N, int64_t used, const Out& peak,
               const Out& bad) {
        if (int64_t(cols.size()) < used)
            throw std::invalid_argument("rnea._core: too few columns for the model");
        for (const Col& c : cols) {
            if (int64_t(c.shape(0)) != N)
                throw std::invalid_argument("rnea._core: every column must have N rows");
            ptr.push_back(static_cast<const double*>(c.data()));
            stride.push_back(N > 1 ? int64_t(c.stride(0)) : 0);
        }
        columns = rnea::Columns{ptr.data(), stride.data(), int(cols.size())};
        const int64_t K = columns.count;
        double* pk = dout(peak, "peak", {K});
        const bool ok = bad.dtype() == nb::dtype<int64_t>() && bad.ndim() == 1 &&
                        int64_t(bad.shape(0)) == K && (K < 2 || bad.stride(0) == 1);
        if (!ok)
            throw std::invalid_argument("rnea._core: bad must be a C-contiguous int64 array (K,)");
        stats = rnea::ColumnStats{pk, static_cast<int64_t*>(bad.data())};
    }
    ColumnArgs(const ColumnArgs&) = delete;  // columns points into ptr and stride
    ColumnArgs& operator=(const ColumnArgs&) = delete;
};

// The data of a column call's output o, float64 (N, k) at any strides (the shape as the
// message names it, e.g. "(N, nv)").
double* strided_out(const Out& o, const char* name, int64_t N, int64_t k, const char* shape) {
    if (o.dtype() != nb::dtype<double>() || o.ndim() != 2 || int64_t(o.shape(0)) != N ||
        int64_t(o.shape(1)) != k)
        throw std::invalid_argument(std::string("rnea._core: ") + name + " must be float64 " +
                                    shape);
    return static_cast<double*>(o.data());
}

int threads_arg(int threads) {
    if (threads < 1) throw std::invalid_argument("rnea._core: threads must be at least 1");
    return threads;
}

}  // namespace

NB_MODULE(_core, m) {
    m.doc() = "rnea's compiled core: the Newton-Euler drivers";
    m.attr("LANES") = rnea::LANES;

    nb::class_<CoordinateMap>(
        m, "CoordinateMap",
        "A map from rows of nu coordinates to a model's n kernel joints, copied and checked\n"
        "once: kernel joint j reads column source[j] (n,) int32, q_k = scale[j] q + shift[j]\n"
        "(shift (n,) or None: nothing added), qd_k and qdd_k scale[j] times theirs; carrier\n"
        "(nu,) int32 the kernel joint that is each column (scale 1); the forces back by P^T\n"
        "in a fixed order (carrier's, then the other joints in increasing order). The\n"
        "kernel joints' terms (armature, viscous (n,), coulomb (3, n), vscale (n,), all or\n"
        "None) added to tau_k first, as rnea.inverse_dynamics adds them. Ball joints: balls\n"
        "(nb, 8) int32, each its quaternion's first q column, its first v column and its 6\n"
        "kernel joints (positioning first; source -1 there), the q rows nq columns wide\n"
        "(-1: nu), vsource (n,) int32 each joint's v column (None: source).")
        .def(nb::init<const In&, const In&, const Opt&, const In&, const Opt&, const Opt&,
                      const Opt&, const Opt&, const Opt&, const Opt&, int>(),
             "source"_a, "scale"_a, "shift"_a.none(), "carrier"_a,
             "armature"_a.none() = nb::none(), "viscous"_a.none() = nb::none(),
             "coulomb"_a.none() = nb::none(), "vscale"_a.none() = nb::none(),
             "vsource"_a.none() = nb::none(), "balls"_a.none() = nb::none(), "nq"_a = -1)
        .def_prop_ro("n", [](const CoordinateMap& c) { return c.map().n; }, "Kernel joints.")
        .def_prop_ro("nu", [](const CoordinateMap& c) { return c.map().nu; }, "Columns.")
        .def_prop_ro("mimics", [](const CoordinateMap& c) { return c.map().nmimic; },
                     "Mimic joints: kernel joints that are no column, no ball's.")
        .def_prop_ro("balls", [](const CoordinateMap& c) { return c.map().nball; }, "Balls.")
        .def(
            "ball_sincos",
            [](const CoordinateMap& c, In q, Out S, Out C) {
                const int64_t N = row_count(q, "q");
                const double* pq = din(q, "q", {N, c.map().nq});
                double* ps = dout(S, "S", {N, c.map().nball, 3});
                double* pc = dout(C, "C", {N, c.map().nball, 3});
                nb::gil_scoped_release release;
                rnea::ball_sincos(c.map(), pq, N, ps, pc);
            },
            "q"_a, "S"_a, "C"_a,
            "S, C (N, nb, 3) sin and cos of each ball's positioning angles (a, b, g),\n"
            "R = Rx(a) Ry(b) Rz(g), of its quaternion in rows q (N, nq), as inverse dynamics\n"
            "stages them (from R, no angles).");

    nb::class_<CoreModel>(m, "Model",
                          "One robot for the drivers: Model.kernel_constants (C, k, A, G, Ttip,\n"
                          "parent, tip) and a floating base's inertia Gb (6, 6) in {b} or None,\n"
                          "copied and checked once; its threads' workspaces kept across calls.")
        .def(nb::init<const In&, const In&, const In&, const In&, const In&, const In&, int,
                      const Opt&>(),
             "C"_a, "k"_a, "A"_a, "G"_a, "Ttip"_a, "parent"_a, "tip"_a,
             "Gb"_a.none() = nb::none())
        .def_prop_ro("n", &CoreModel::n, "Joints.")
        .def_prop_ro("nv", &CoreModel::nv, "Velocity coordinates: n, or n + 6 (the base first).")
        .def_prop_ro("floating", &CoreModel::floating, "Whether the base floats.")
        .def("newton_euler",
             [](CoreModel& M, In q, In qd, In qdd, In vdot0, In ftip, Opt fext, Out tau, Out T,
                Out V, Out Vd, Out F, bool dump, int threads, Opt pose, Opt twist, Opt dtwist,
                Opt g, const CoordinateMap* coordinates, std::optional<Out> own,
                std::optional<Out> kernel_tau, bool fma) {
                 rnea::Rows r(M.chain());
                 r.fma = fma;
                 int64_t cols = M.nv();  // tau's: the kernel's, or the coordinates'
                 if (coordinates != nullptr) {
                     r.map = &coordinates->map();
                     if (r.map->n != M.n())
                         throw std::invalid_argument("rnea._core: the map is of another model");
                     if (r.map->flags != nullptr)  // GIVEN joints' sin and cos are of q itself
                         for (int j = 0; j < M.n(); ++j)
                             if ((r.map->flags[j] & rnea::GIVEN) && M.chain().k[j] != 1.0)
                                 throw std::invalid_argument(
                                     "rnea._core: a ball's positioning joint needs k = 1");
                     cols = M.nv() - M.n() + r.map->nu;
                 } else if (own || kernel_tau) {
                     throw std::invalid_argument(
                         "rnea._core: own and kernel_tau need a coordinate map");
                 }
                 row_arrays(r, row_count(q, "q"), q, qd, qdd, "qdd", vdot0, ftip, fext);
                 base_rows(M, r, pose, twist, dtwist, g);
                 const int64_t N = r.N, b = r.bodies();
                 double* t = dout(tau, "tau", {N, cols});
                 double* po = own ? dout(*own, "own", {N, r.map->nmimic}) : nullptr;
                 if (kernel_tau) r.kernel_tau = dout(*kernel_tau, "kernel_tau", {N, M.nv()});
                 double *pT = nullptr, *pV = nullptr, *pVd = nullptr, *pF = nullptr;
                 if (dump) {
                     pT = dout(T, "T", {b, 12, N});
                     pV = dout(V, "V", {b, 6, N});
                     pVd = dout(Vd, "Vd", {b, 6, N});
                     pF = dout(F, "F", {b, 6, N});
                 }
                 threads = threads_arg(threads);
                 nb::gil_scoped_release release;
                 rnea::newton_euler(r, t, dump, pT, pV, pVd, pF, threads, M.workspaces(), po);
             },
             "q"_a, "qd"_a, "qdd"_a, "vdot0"_a, "ftip"_a, "fext"_a.none(), "tau"_a, "T"_a, "V"_a,
             "Vd"_a, "F"_a, "dump"_a, "threads"_a, "pose"_a.none() = nb::none(),
             "twist"_a.none() = nb::none(), "dtwist"_a.none() = nb::none(),
             "g"_a.none() = nb::none(), "coordinates"_a.none() = nb::none(),
             "own"_a.none() = nb::none(), "kernel_tau"_a.none() = nb::none(),
             "fma"_a = false,
             "tau (N, nv) = ID(q, qd, qdd, ftip, fext) for q, qd, qdd (N, n), ftip (1 or N, 6),\n"
             "fext (1 or N, b, 6) or None (b = n, or n + 1 with a floating base, 0 the base's);\n"
             "with dump, T (b, 12, N) and V, Vd, F (b, 6, N) too (else not touched). A\n"
             "floating base: its pose (N, 7), twist, dtwist (N, 6) or None, gravity g (3,) in\n"
             "{s}; tau's first 6 its residual wrench (m, f) on {b}. With coordinates (a\n"
             "CoordinateMap of nu columns): q, qd, qdd (N, nu) the coordinates' rows, tau\n"
             "(N, nv - n + nu) = P^T (tau_k + the map's joint terms), own (N, n - nu) or None\n"
             "the other kernel joints' (the mimics') own tau_k; a ball's positioning joints\n"
             "take sin and cos of their angles from its quaternion; kernel_tau (N, nv) or\n"
             "None the kernel's own tau (no joint terms). fma: the recursion's fused\n"
             "multiply-add build where this CPU's set has one (fma_isa()), else the exact one.")
        .def("newton_euler_columns",
             [](CoreModel& M, int64_t N, const std::vector<Col>& cols, In vdot0, Opt g, Out tau,
                Out peak, Out bad, int threads) {
                 const ColumnArgs a(cols, N, 3 * M.n() + 6 + (M.floating() ? 19 : 0), peak, bad);
                 const double* v0 = din(vdot0, "vdot0", {6});
                 const double* pg = base_gravity(M.floating(), g);
                 double* pt = strided_out(tau, "tau", N, M.nv(), "(N, nv)");
                 threads = threads_arg(threads);
                 nb::gil_scoped_release release;
                 rnea::newton_euler_columns(M.chain(), N, a.columns, v0, pg, pt, tau.stride(0),
                                            tau.stride(1), a.stats, threads, M.workspaces());
             },
             "N"_a, "columns"_a, "vdot0"_a, "g"_a.none(), "tau"_a, "peak"_a, "bad"_a,
             "threads"_a,
             "tau (N, nv) at any strides = ID(q, qd, qdd, ftip) of N rows of columns (each a\n"
             "1-d float64 array of N rows at any stride, 0 for a constant): q1..qn, qd1..qdn,\n"
             "qdd1..qddn, ftip (6) and with a floating base its pose (7), twist (6), dtwist\n"
             "(6), gravity g (3,) in {s} (vdot0 zero); the columns after those only scanned.\n"
             "peak (K,) and bad (K,) int64 accumulate each column's largest finite |x| and\n"
             "its count of values that are not finite. The bits of newton_euler's tau.")
        .def("mass_matrix_columns",
             [](CoreModel& M, int64_t N, const std::vector<Col>& cols, In armature, Out Mq,
                Out peak, Out bad, int threads) {
                 const ColumnArgs a(cols, N, M.n(), peak, bad);
                 const double* arm = din(armature, "armature", {M.n()});
                 double* pm =
                     strided_out(Mq, "Mq", N, int64_t(M.nv()) * M.nv(), "(N, nv * nv)");
                 threads = threads_arg(threads);
                 nb::gil_scoped_release release;
                 rnea::mass_matrix_columns(M.chain(), N, a.columns, arm, pm, Mq.stride(0),
                                           Mq.stride(1), a.stats, threads, M.workspaces());
             },
             "N"_a, "columns"_a, "armature"_a, "Mq"_a, "peak"_a, "bad"_a, "threads"_a,
             "Mq (N, nv * nv) at any strides = M(q) + diag(armature), row-major entries, of N\n"
             "rows of columns q1..qn (1-d float64 arrays of N rows at any stride; any after\n"
             "them only scanned into peak and bad as newton_euler_columns scans them).")
        .def("forward_dynamics_columns",
             [](CoreModel& M, int64_t N, const std::vector<Col>& cols, In vdot0, In armature,
                In viscous, In coulomb, In vscale, Out qdd, Out ok, Out peak, Out bad,
                int threads, Opt g) {
                 const ColumnArgs a(cols, N, 3 * M.n() + 6 + (M.floating() ? 19 : 0), peak, bad);
                 const double* v0 = din(vdot0, "vdot0", {6});
                 const double* pg = base_gravity(M.floating(), g);
                 const rnea::JointTerms jt = joint_terms(M.n(), armature, viscous, coulomb, vscale);
                 double* pq = strided_out(qdd, "qdd", N, M.nv(), "(N, nv)");
                 check<uint8_t>(ok, "ok", {N});
                 uint8_t* pok = static_cast<uint8_t*>(ok.data());
                 threads = threads_arg(threads);
                 nb::gil_scoped_release release;
                 rnea::forward_dynamics_columns(M.chain(), N, a.columns, jt, v0, pg, pq,
                                                qdd.stride(0), qdd.stride(1), pok, a.stats,
                                                threads, M.workspaces());
             },
             "N"_a, "columns"_a, "vdot0"_a, "armature"_a, "viscous"_a, "coulomb"_a, "vscale"_a,
             "qdd"_a, "ok"_a, "peak"_a, "bad"_a, "threads"_a, "g"_a.none() = nb::none(),
             "qdd (N, nv) at any strides and ok (N,) uint8 by the ABA, as forward_dynamics, of N\n"
             "rows of columns q1..qn, qd1..qdn, tau1..taun, ftip (6) and with a floating base\n"
             "its pose (7), twist (6) and the wrench on it (6), gravity g (3,) in {s} (vdot0\n"
             "zero), the base's accelerations first (1-d float64 arrays of N rows at any\n"
             "stride; any after them only scanned into peak and bad).")
        .def("mass_matrix",
             [](CoreModel& M, In q, In armature, Out Mq, int threads) {
                 rnea::Rows r(M.chain());
                 r.N = row_count(q, "q");
                 r.q = din(q, "q", {r.N, M.n()});
                 const double* arm = din(armature, "armature", {M.n()});
                 double* out = dout(Mq, "Mq", {r.N, M.nv(), M.nv()});
                 threads = threads_arg(threads);
                 nb::gil_scoped_release release;
                 rnea::mass_matrix(r, arm, out, threads, M.workspaces());
             },
             "q"_a, "armature"_a, "Mq"_a, "threads"_a,
             "Mq (N, nv, nv) = M(q) + diag(armature) for q (N, n), by the CRBA (a floating\n"
             "base's body twist first).")
        .def("forward_dynamics",
             [](CoreModel& M, In q, In qd, In tau, In vdot0, In ftip, Opt fext, In armature,
                In viscous, In coulomb, In vscale, Out qdd, Out ok, int threads, Opt pose,
                Opt twist, Opt g) {
                 rnea::Rows r(M.chain());
                 row_arrays(r, row_count(q, "q"), q, qd, tau, "tau", vdot0, ftip, fext, true,
                            M.nv());
                 base_rows(M, r, pose, twist, std::nullopt, g);
                 const rnea::JointTerms jt = joint_terms(M.n(), armature, viscous, coulomb, vscale);
                 double* out = dout(qdd, "qdd", {r.N, M.nv()});
                 check<uint8_t>(ok, "ok", {r.N});
                 uint8_t* pok = static_cast<uint8_t*>(ok.data());
                 threads = threads_arg(threads);
                 nb::gil_scoped_release release;
                 rnea::forward_dynamics(r, jt, out, pok, threads, M.workspaces());
             },
             "q"_a, "qd"_a, "tau"_a, "vdot0"_a, "ftip"_a, "fext"_a.none(), "armature"_a,
             "viscous"_a, "coulomb"_a, "vscale"_a, "qdd"_a, "ok"_a, "threads"_a,
             "pose"_a.none() = nb::none(), "twist"_a.none() = nb::none(),
             "g"_a.none() = nb::none(),
             "qdd (N, nv) = (M + diag(armature))^-1 (tau - ID(q, qd, 0, ftip, fext) -\n"
             "friction(qd)) by the ABA from tau (N, nv); ok (N,) uint8 = 0 and qdd = NaN where\n"
             "a D_i <= 0 or q is not finite. A floating base: its pose (N, 7), twist (N, 6),\n"
             "gravity g (3,); qdd's first 6 its Vdot_b.")
        .def("simulate",
             [](CoreModel& M, In t, In tau, In ftip, Opt fext, In vdot0, In armature, In viscous,
                In coulomb, In vscale, double dt, Out q, Out qd, Out qdd,
                std::optional<Out> pose, std::optional<Out> twist, Opt g) {
                 const int64_t K = row_count(tau, "tau"), n = M.n();
                 if (K < 1) throw std::invalid_argument("rnea._core: simulate needs a row");
                 rnea::Rows r(M.chain());
                 row_arrays(r, K, tau, tau, tau, "tau", vdot0, ftip, fext, false, M.nv());
                 base_rows(M, r, std::nullopt, std::nullopt, std::nullopt, g, false);
                 const double* pt = din(t, "t", {K});
                 double* pq = dout(q, "q", {K, n});
                 double* pqd = dout(qd, "qd", {K, n});
                 double* pqdd = dout(qdd, "qdd", {K, M.nv()});
                 double *pp = nullptr, *ptw = nullptr;
                 if (M.floating()) {
                     if (!pose || !twist)
                         throw std::invalid_argument("rnea._core: a floating base needs pose, twist");
                     pp = dout(*pose, "pose", {K, 7});
                     ptw = dout(*twist, "twist", {K, 6});
                 }
                 const rnea::JointTerms jt = joint_terms(n, armature, viscous, coulomb, vscale);
                 rnea::SimResult res;
                 {
                     nb::gil_scoped_release release;
                     res = rnea::simulate(r, jt, pt, dt, pp, ptw, pq, pqd, pqdd, M.workspaces());
                 }
                 return std::make_tuple(res.status, res.row, res.time);
             },
             "t"_a, "tau"_a, "ftip"_a, "fext"_a.none(), "vdot0"_a, "armature"_a, "viscous"_a,
             "coulomb"_a, "vscale"_a, "dt"_a, "q"_a, "qd"_a, "qdd"_a,
             "pose"_a.none() = nb::none(), "twist"_a.none() = nb::none(),
             "g"_a.none() = nb::none(),
             "RK4 from (q[0], qd[0]) at t[0] through t (K,) under tau (K, nv); fills q[1:],\n"
             "qd[1:], qdd (K, nv); a floating base also pose (K, 7), twist (K, 6) from row 1\n"
             "(row 0 the initial state), with gravity g (3,). Returns (status, row, time).")
        .def("id_derivatives",
             [](CoreModel& M, In q, In qd, In qdd, In vdot0, In ftip, Opt fext, In armature,
                In viscous, In coulomb, In vscale, Out dq, Out dqd, Out dqdd, int threads,
                Opt pose, Opt twist, Opt dtwist, Opt g) {
                 rnea::Rows r(M.chain());
                 row_arrays(r, row_count(q, "q"), q, qd, qdd, "qdd", vdot0, ftip, fext);
                 base_rows(M, r, pose, twist, dtwist, g);
                 const rnea::JointTerms jt = joint_terms(M.n(), armature, viscous, coulomb, vscale);
                 const int64_t N = r.N, nv = M.nv();
                 double* pq = dout(dq, "dq", {N, nv, nv});
                 double* pqd = dout(dqd, "dqd", {N, nv, nv});
                 double* pqdd = dout(dqdd, "dqdd", {N, nv, nv});
                 threads = threads_arg(threads);
                 nb::gil_scoped_release release;
                 rnea::id_derivatives(r, jt, pq, pqd, pqdd, threads, M.workspaces());
             },
             "q"_a, "qd"_a, "qdd"_a, "vdot0"_a, "ftip"_a, "fext"_a.none(), "armature"_a,
             "viscous"_a, "coulomb"_a, "vscale"_a, "dq"_a, "dqd"_a, "dqdd"_a, "threads"_a,
             "pose"_a.none() = nb::none(), "twist"_a.none() = nb::none(),
             "dtwist"_a.none() = nb::none(), "g"_a.none() = nb::none(),
             "dq, dqd, dqdd (N, nv, nv) = d tau_i / d (q_j, qd_j, qdd_j) of ID(q, qd, qdd, ftip,\n"
             "fext) + armature qdd + friction(qd), [row][i][j]. A floating base (its pose,\n"
             "twist, dtwist, g as newton_euler's): the base first (rows: its residual wrench\n"
             "(m, f); columns: a body twist (w, v) right-multiplying its pose, its body twist,\n"
             "its twist's derivative).")
        .def("regressor",
             [](CoreModel& M, In T, In V, In Vd, Out Y, int threads) {
                 const int fb = M.floating() ? 1 : 0;
                 const int64_t slots = M.n() + fb;
                 const int64_t N = T.ndim() == 3 ? int64_t(T.shape(2)) : -1;
                 const double* pT = din(T, "T", {slots, 12, N});
                 const double* pV = din(V, "V", {slots, 6, N});
                 const double* pVd = din(Vd, "Vd", {slots, 6, N});
                 const int64_t P = Y.ndim() == 3 ? int64_t(Y.shape(2)) : -1;
                 if (P < 10 * slots) throw std::invalid_argument("rnea._core: Y has too few columns");
                 double* pY = dout(Y, "Y", {N, M.nv(), P});
                 threads = threads_arg(threads);
                 nb::gil_scoped_release release;
                 rnea::regressor_rows(pT, pV, pVd, M.chain().A, M.slot_parent().data(),
                                      int(slots), fb, N, P, pY, threads);
             },
             "T"_a, "V"_a, "Vd"_a, "Y"_a, "threads"_a,
             "The rigid bodies' columns of the regressor Y (N, nv, P) from newton_euler's dump\n"
             "T (b, 12, N), V, Vd (b, 6, N) (b = n, or n + 1 with the base first); see\n"
             "rnea.kernel.regressor.")
        .def("kinematics",
             [](CoreModel& M, In q, Opt qd, Opt qdd, Opt slots, Opt frame_M, int reference,
                Opt body_slots, Opt bodies, Opt body_G, double mass, Opt P, std::optional<Out> T,
                std::optional<Out> Q, std::optional<Out> J, std::optional<Out> V, std::optional<Out> A,
                std::optional<Out> com, std::optional<Out> vcom, std::optional<Out> h,
                std::optional<Out> Ag, int threads, Opt pose, Opt twist, Opt dtwist) {
                 rnea::Rows r(M.chain());
                 const int64_t N = row_count(q, "q"), n = M.n(), nv = M.nv();
                 r.N = N;
                 r.q = din(q, "q", {N, n});
                 r.qd = qd ? din(*qd, "qd", {N, n}) : nullptr;
                 r.qdd = qdd ? din(*qdd, "qdd", {N, n}) : nullptr;
                 if (M.floating()) {
                     if (!(pose && twist))
                         throw std::invalid_argument("rnea._core: a floating base needs its pose, twist");
                     r.pose = din(*pose, "pose", {N, 7});
                     r.twist = din(*twist, "twist", {N, 6});
                     r.dtwist = dtwist ? din(*dtwist, "dtwist", {N, 6}) : nullptr;
                 } else if (pose || twist || dtwist) {
                     throw std::invalid_argument("rnea._core: a fixed base takes no pose or twist");
                 }
                 // A slot: 0 the base, j + 1 kernel joint j's link.
                 auto slot_array = [&](const Opt& a, const char* name, int64_t& count) {
                     if (!a) {
                         count = 0;
                         return static_cast<const int32_t*>(nullptr);
                     }
                     count = a->ndim() == 1 ? int64_t(a->shape(0)) : -1;
                     check<int32_t>(*a, name, {count});
                     const int32_t* p = static_cast<const int32_t*>(a->data());
                     for (int64_t e = 0; e < count; ++e)
                         if (p[e] < 0 || p[e] > n)
                             throw std::invalid_argument(std::string("rnea._core: ") + name +
                                                         " must be slots 0..n");
                     return p;
                 };
                 rnea::KinFrames f;
                 int64_t k = 0, nbody = 0;
                 f.slot = slot_array(slots, "slots", k);
                 f.k = int(k);
                 if (k) {
                     if (!frame_M) throw std::invalid_argument("rnea._core: frames need M");
                     f.M = din(*frame_M, "M", {k, 12});
                 }
                 if (reference < 0 || reference > 2)
                     throw std::invalid_argument("rnea._core: reference must be 0, 1 or 2");
                 f.reference = reference;
                 rnea::KinBodies b;
                 b.slot = slot_array(body_slots, "body_slots", nbody);
                 b.nb = int(nbody);
                 if (nbody) {
                     if (!(bodies && body_G))
                         throw std::invalid_argument("rnea._core: bodies need their constants");
                     b.body = din(*bodies, "bodies", {nbody, 10});
                     b.G = din(*body_G, "body_G", {nbody, 6, 6});
                     for (int64_t e = 0; e < nbody; ++e)
                         if (b.slot[e] == 0 && !M.floating())
                             throw std::invalid_argument("rnea._core: a fixed base has no body");
                 }
                 b.mass = mass;
                 rnea::KinOut o;
                 int64_t cols = nv;  // J's and Ag's: the kernel's, or the user's through P
                 if (P) {
                     const int64_t nu = P->ndim() == 2 ? int64_t(P->shape(1)) : -1;
                     o.P = din(*P, "P", {n, nu});
                     if (nu < 1 || nu > n)
                         throw std::invalid_argument("rnea._core: P must have 1 to n columns");
                     o.nu = int(nu);
                     cols = nv - n + nu;
                 }
                 auto out = [](const std::optional<Out>& a, const char* name,
                               std::vector<int64_t> shape) {
                     return a ? dout(*a, name, shape) : nullptr;
                 };
                 o.T = out(T, "T", {N, k, 4, 4});
                 o.Q = out(Q, "Q", {N, k, 7});
                 o.J = out(J, "J", {N, k, 6, cols});
                 o.V = out(V, "V", {N, k, 6});
                 o.A = out(A, "A", {N, k, 6});
                 o.com = out(com, "com", {N, 3});
                 o.vcom = out(vcom, "vcom", {N, 3});
                 o.h = out(h, "h", {N, 6});
                 o.Ag = out(Ag, "Ag", {N, 6, cols});
                 if ((o.com || o.vcom || o.h || o.Ag) && !(nbody && mass > 0.0))
                     throw std::invalid_argument("rnea._core: the centroidal outputs need bodies with mass");
                 threads = threads_arg(threads);
                 nb::gil_scoped_release release;
                 rnea::kinematics(r, f, b, o, threads, M.workspaces());
             },
             "q"_a, "qd"_a.none() = nb::none(), "qdd"_a.none() = nb::none(),
             "slots"_a.none() = nb::none(), "M"_a.none() = nb::none(), "reference"_a = 0,
             "body_slots"_a.none() = nb::none(), "bodies"_a.none() = nb::none(),
             "body_G"_a.none() = nb::none(), "mass"_a = 0.0, "P"_a.none() = nb::none(),
             "T"_a.none() = nb::none(), "Q"_a.none() = nb::none(),
             "J"_a.none() = nb::none(), "V"_a.none() = nb::none(), "A"_a.none() = nb::none(),
             "com"_a.none() = nb::none(), "vcom"_a.none() = nb::none(),
             "h"_a.none() = nb::none(), "Ag"_a.none() = nb::none(), "threads"_a = 1,
             "pose"_a.none() = nb::none(), "twist"_a.none() = nb::none(),
             "dtwist"_a.none() = nb::none(),
             "Frame kinematics of rows q (N, n) (qd, qdd (N, n) or None: zeros), gravity off:\n"
             "for k frames (slots (k,) int32, 0 the base, j + 1 kernel joint j's link; M (k, 12)\n"
             "each frame's pose [R | p] in its slot), in reference 0 local, 1 world, 2 aligned:\n"
             "T (N, k, 4, 4) T_{0,f}, Q (N, k, 7) as (x, y, z, qw, qx, qy, qz) (qw >= 0),\n"
             "J (N, k, 6, nv), V, A (N, k, 6) the twist and spatial acceleration; for the\n"
             "bodies (body_slots (nb,) int32; bodies (nb, 10) m, c (3,), the inertia about c\n"
             "(xx, xy, xz, yy, yz, zz) in the slot; body_G (nb, 6, 6); mass their sum): com,\n"
             "vcom (N, 3), h (N, 6) = (k_G, l), Ag (N, 6, nv). With P (n, nu), qd = P u: J's\n"
             "and Ag's columns the nu of u (after a floating base's 6). Each output None or\n"
             "written in place. A floating base: its pose (N, 7), twist, dtwist (N, 6).")
        .def("contacts",
             [](CoreModel& M, In q, Opt qd, In pose, In twist, Opt dtwist, In slots, In frame_M,
                In kind, In point, In weight, Opt screw, Opt joint, Opt carries, double height, double speed,
                double scale, double rtol, bool find_active, bool solve, bool apply, Out tau,
                Out active, Out x, Out pc, std::optional<Out> ok, std::optional<Out> qp,
                std::optional<Out> d, std::optional<Out> b, std::optional<Out> R, int threads,
                Opt qcol) {
                 const int64_t N = row_count(q, "q"), n = M.n();
                 const int64_t width = qcol ? int64_t(q.shape(1)) : n;
                 const int64_t F = slots.ndim() == 1 ? int64_t(slots.shape(0)) : -1;
                 const int64_t k = kind.ndim() == 1 ? int64_t(kind.shape(0)) : -1, a = F - k - 1;
                 if (!M.floating() || k < 1 || a < 0 || (find_active && !qd) || (solve && !qp) ||
                     (apply && !ok) || (a > 0 && !(screw && joint && carries)))
                     throw std::invalid_argument(
                         "rnea._core: contacts need a floating base, k >= 1 contacts, the base's "
                         "frame, qd to find the active ones, qp to solve, ok to apply, the carriers' screws");
                 rnea::Rows r(M.chain());
                 r.N = N;
                 r.q = din(q, "q", {N, width});
                 r.qd = qd ? din(*qd, "qd", {N, width}) : nullptr;
                 r.pose = din(pose, "pose", {N, 7});
                 r.twist = din(twist, "twist", {N, 6});
                 r.dtwist = dtwist ? din(*dtwist, "dtwist", {N, 6}) : nullptr;
                 auto u8 = [](const Out& arr, const char* name, std::vector<int64_t> shape) {
                     check<uint8_t>(arr, name, shape);
                     return static_cast<uint8_t*>(arr.data());
                 };
                 check<int32_t>(slots, "slots", {F});
                 check<int32_t>(kind, "kind", {k});
                 rnea::KinFrames f;
                 f.k = int(F);
                 f.slot = static_cast<const int32_t*>(slots.data());
                 f.M = din(frame_M, "M", {F, 12});
                 f.reference = 2;  // aligned: the twists at the frames' origins in {0}'s axes
                 for (int64_t e = 0; e < F; ++e)
                     if (f.slot[e] < 0 || f.slot[e] > n || (e == k && f.slot[e]) || (e > k && !f.slot[e]))
                         throw std::invalid_argument("rnea._core: slots must be the contacts', 0, the carriers'");
                 rnea::ContactSpec s;
                 s.k = int(k);
                 s.kind = static_cast<const int32_t*>(kind.data());
                 for (int64_t e = 0; e < k; ++e)
                     if (s.kind[e] < 0 || s.kind[e] > 2) throw std::invalid_argument("rnea._core: kind 0, 1 or 2");
                 s.point = din(point, "point", {k, 3});
                 s.weight = din(weight, "weight", {k});
                 s.screw = a ? din(*screw, "screw", {a, 6}) : nullptr;
                 if (a) check<int32_t>(*joint, "joint", {a});
                 s.joint = a ? static_cast<const int32_t*>(joint->data()) : nullptr;
                 if (a) check<uint8_t>(*carries, "carries", {k, a});
                 s.carries = a ? static_cast<const uint8_t*>(carries->data()) : nullptr;
                 s.height = height, s.speed = speed, s.scale = scale, s.rtol = rtol;
                 if (qcol) {
                     check<int32_t>(*qcol, "qcol", {n});
                     s.qcol = static_cast<const int32_t*>(qcol->data());
                     s.qwidth = width;
                     for (int64_t e = 0; e < n; ++e)
                         if (s.qcol[e] < 0 || s.qcol[e] >= width)
                             throw std::invalid_argument("rnea._core: qcol must be columns of q");
                 }
                 rnea::ContactOut o;
                 o.find_active = find_active, o.solve = solve, o.apply = apply;
                 o.tau_cols = tau.ndim() == 2 ? std::max<int64_t>(6, tau.shape(1)) : -1;
                 o.tau = dout(tau, "tau", {N, o.tau_cols});
                 for (int64_t e = 0; e < a; ++e)
                     if (s.joint[e] < 0 || (apply && 6 + s.joint[e] >= o.tau_cols))
                         throw std::invalid_argument("rnea._core: joint must be columns of tau, less 6");
                 o.active = u8(active, "active", {N, k});
                 o.x = dout(x, "x", {N, k, 6});
                 o.pc = dout(pc, "pc", {N, k, 3});
                 o.ok = ok ? u8(*ok, "ok", {N}) : nullptr;
                 o.qp = qp ? u8(*qp, "qp", {N}) : nullptr;
                 o.d = d ? dout(*d, "d", {N, k, 3}) : nullptr;
                 o.b = b ? dout(*b, "b", {N, 6}) : nullptr;
                 o.R = R ? dout(*R, "R", {N, k, 9}) : nullptr;
                 threads = threads_arg(threads);
                 nb::gil_scoped_release release;
                 rnea::contact_rows(r, f, s, o, threads, M.workspaces());
             },
             "q"_a, "qd"_a.none(), "pose"_a, "twist"_a, "dtwist"_a.none(), "slots"_a, "M"_a,
             "kind"_a, "point"_a, "weight"_a, "screw"_a.none(), "joint"_a.none(), "carries"_a.none(), "height"_a,
             "speed"_a, "scale"_a, "rtol"_a, "find_active"_a, "solve"_a, "apply"_a, "tau"_a,
             "active"_a, "x"_a, "pc"_a, "ok"_a.none() = nb::none(), "qp"_a.none() = nb::none(),
             "d"_a.none() = nb::none(), "b"_a.none() = nb::none(), "R"_a.none() = nb::none(),
             "threads"_a = 1, "qcol"_a.none() = nb::none(),
             "Contact wrenches of rows (rnea.kernel.contacts): frames slots (F,) int32, M (F, 12):\n"
             "the k contacts', the base (slot 0), the a carriers' (j + 1, increasing); kind (k,)\n"
             "int32 0 free 1 point 2 surface, point (k, 3), weight (k,), screw (a, 6), joint (a,)\n"
             "int32 their columns of tau less 6, carries (k, a) uint8; the model may be the part\n"
             "of a robot that carries the contacts. tau (N, 6 + n) the robot's inverse dynamics\n"
             "(less J^T x with apply), active (N, k)\n"
             "uint8 (found with find_active), x (N, k, 6) (solved with solve), pc (N, k, 3); ok,\n"
             "qp (N,) uint8; d (N, k, 3), b (N, 6), R (N, k, 9) for the QP; qcol (n,) int32 the\n"
             "model's joints' columns of q, qd (None: q, qd (N, n)). See contacts.hpp.");

    m.def("contact_qp_points",
          [](const In& Aw, const In& b, const In& R, const In& cols, const In& mu, double tol,
             int newton, int prox_newton, const In& prox, Out u, Out ok, int threads) {
              if (Aw.ndim() != 3 || cols.ndim() != 1 || prox.ndim() != 1)
                  throw std::invalid_argument("rnea._core: Aw must be (N, 6, m), cols (q,)");
              if (Aw.shape(0) == 0) return;  // (an empty array's strides are not checked)
              rnea::PointRows P;
              P.N = int64_t(Aw.shape(0));
              P.m = int(Aw.shape(2));
              P.q = int(cols.shape(0));
              P.Aw = din(Aw, "Aw", {P.N, 6, P.m});
              P.b = din(b, "b", {P.N, 6});
              P.R = P.q ? din(R, "R", {P.N, P.q, 3, 3}) : nullptr;  // no cones: unused
              if (P.q) check<int32_t>(cols, "cols", {P.q});
              P.cols = static_cast<const int32_t*>(cols.data());
              for (int c = 0; c < P.q; ++c)
                  if (P.cols[c] < 0 || P.cols[c] + 3 > P.m)
                      throw std::invalid_argument("rnea._core: cols must be columns of u");
              P.mu = P.q ? din(mu, "mu", {P.q}) : nullptr;
              P.tol = tol;
              P.newton = newton;
              P.prox_newton = prox_newton;
              P.nprox = int(prox.shape(0));
              P.prox = din(prox, "prox", {P.nprox});
              double* pu = dout(u, "u", {P.N, P.m});
              check<uint8_t>(ok, "ok", {P.N});
              uint8_t* pok = static_cast<uint8_t*>(ok.data());
              threads = threads_arg(threads);
              nb::gil_scoped_release release;
              rnea::contact_qp_points(P, pu, pok, threads);
          },
          "Aw"_a, "b"_a, "R"_a, "cols"_a, "mu"_a, "tol"_a, "newton"_a, "prox_newton"_a,
          "prox"_a, "u"_a, "ok"_a, "threads"_a = 1,
          "The contact QP of rows of point and free contacts (rnea.kernel.contact_qp): u (N, m)\n"
          "the least |u| with Aw u = b (Aw (N, 6, m), b (N, 6)) and the q point forces\n"
          "u[cols[c]:cols[c]+3] (cols (q,) int32) in their exact cones (R (N, q, 3, 3) the\n"
          "contact frames, mu (q,)), the least residual where infeasible; ok (N,) uint8. See\n"
          "contact_qp.hpp.");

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

    m.def("gather_columns",
          [](int64_t N, const std::vector<Col>& cols, Out out, Out peak, Out bad, int threads) {
              const ColumnArgs a(cols, N, 0, peak, bad);
              double* po = dout(out, "out", {N, int64_t(a.columns.count)});
              threads = threads_arg(threads);
              nb::gil_scoped_release release;
              rnea::gather_columns(N, a.columns, po, a.stats, threads);
          },
          "N"_a, "columns"_a, "out"_a, "peak"_a, "bad"_a, "threads"_a,
          "out (N, K) row-major = the K columns (1-d float64 arrays of N rows at any stride),\n"
          "with their stats as newton_euler_columns scans them.");
    m.def("isas", &rnea::isas, "The instruction sets this CPU can run the drivers with.");
    m.def("_use_isa", &rnea::use_isa, "name"_a,
          "Run the drivers with this instruction set from now on (a test hook); False if the\n"
          "CPU can't.");

    m.def("isa", &rnea::isa, "The instruction set the drivers run with on this CPU.");
    m.def("fma_isa", &rnea::fma_isa,
          "The fused multiply-add build inverse dynamics runs with on request (fma=True):\n"
          "'avx512f_fma' or 'avx2_fma', '' where this build or CPU has none.");

}
