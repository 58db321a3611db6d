/// @file linear_response.hpp  The elastic modulus tensor by linear response,
///   G2 = d2U/dF dF - Xi^T H^+ Xi,   C from G2 and G1 = dU/dF (elastic/moduli.hpp),
/// and, in a scene with a shape energy (flexible walls), the two routes apart: C^S from the
/// grains' terms with every term relaxed, G2_grains = A - Xi^T H^+ (Xi + Xi_w), and C^E from the
/// relaxed total energy, G2_energy = (A + A_w) - (Xi + Xi_w)^T H^+ (Xi + Xi_w) (A_w, Xi_w the
/// shape energy's d2U/dF dF and d2U/dx dF; docs/ELASTIC.md "Walls with a shape energy"),
/// with a sparse factorisation of the Hessian H over the free degrees of freedom (Eigen's
/// simplicial LDL^T, or CHOLMOD's supernodal LL^T where built: linalg/factorisation.hpp).
///
/// Null space, handled exactly rather than by a tether:
/// - rattlers (fewer than D + 1 contacts, removed iteratively) are taken out of H and Xi: their
///   coordinates are not relaxed (their contacts carry no force in a relaxed packing);
/// - held boundary vertices are not coordinates at all: they move with F only
///   (scene/basic_scene.hpp), and free ones are relaxed with the grains;
/// - a translation-invariant scene (PBC) has the D uniform translations of the active grains in
///   the null space of H, and every column of Xi is orthogonal to them (Newton's third law). The
///   columns are projected onto the complement, one active grain is pinned (its D rows and columns
///   dropped, which removes exactly the translations), and the solution is projected back onto
///   the complement: that is H^+ Xi to round-off, independent of which grain is pinned;
/// - a rotation-invariant scene (points that nothing holds, boundary/unbounded.hpp) has the
///   D (D - 1) / 2 rotations of the active points about their centroid in the null space as well,
///   and at a balanced state every column of Xi is orthogonal to them too (differentiate
///   r_F(x) . dU/dx(F x) = 0, which holds at every x and F for the rotation r_F of F x, at g = 0).
///   They are projected out in the same way, with D (D - 1) / 2 more coordinates pinned: those
///   where the rotations about the pinned grain are largest and independent (a column-pivoted QR
///   picks them), so that no rigid motion survives the pins.
/// Any further zero or negative pivot of the factorisation (an unstable or floppy state) is
/// counted and reported; the result is then flagged, never silently used.
/// The smallest non-trivial eigenvalues of H come from Lanczos on H^+ (Spectra), with the same
/// factorisation; below 200 free coordinates from a dense eigensolver.
#pragma once

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <Spectra/SymEigsSolver.h>

#include "granvox/core/clock.hpp"
#if defined(GRANVOX_COMPILED_INSTANCES)
// The compiled-instances mode only: the scenes whose instances are declared at the end (the top
// floor, granvox/instances.hpp); a program of the headers alone does not see the walls.
#include "granvox/instances.hpp"
#endif
#include "granvox/analysis/contacts.hpp"
#include "granvox/elastic/moduli.hpp"
#include "granvox/energy/term.hpp"
#include "granvox/linalg/factorisation.hpp"

namespace granvox::elastic {

/// Options of linear_response().
template <class T>
struct linear_response_params {
    bool remove_rattlers = true;
    /// Number of smallest non-trivial Hessian eigenvalues to report; 0 (the default): none. A
    /// diagnostic, not needed for C or its checks: the factorisation already counts negative
    /// and zero pivots (a packing that is not a minimum, or unjammed, is not ok without them),
    /// and the Lanczos iterations cost several times C itself (3D N = 64: 4.2 ms with four,
    /// 0.44 ms without; examples/03_elastic_tensor.cpp).
    int hessian_eigenvalues = 0;
    /// A pivot d of LDL^T is counted as zero when |d| <= pivot_tol max|d|.
    T pivot_tol = T(64) * std::numeric_limits<T>::epsilon();
    /// The factorisation of H (linalg/factorisation.hpp). supernodal throws
    /// std::invalid_argument where it is not built (no CHOLMOD, or T is not double).
    linalg::factorisation factorisation = linalg::factorisation::automatic;
    /// automatic: supernodal from this many free coordinates on (where built); -1: by dimension,
    /// from the crossover measured on PBC packings (docs/BENCHMARKS.md): 3D from 1400 on (N ~ 470),
    /// 2D never (simplicial was 2-3x faster up to N = 2048, 4100 coordinates).
    long supernodal_min_dof = -1;
};

/// What linear_response() returns.
template <int D, class T>
struct linear_response_result {
    voigt_matrix<D, T> C_energy; ///< C^E, (1/V) E : G2_energy : E (symmetric)
    voigt_matrix<D, T> C_stress; ///< C^S (row = strain, column = stress)
    mat<D, T> stress;            ///< virial Sigma of the material terms (compression positive)
    mat<D, T> G1;                ///< dU/dF of the material terms at F = I (-V Sigma)
    /// Of the material terms, d2U/dF dF and Xi^T H^+ (Xi + Xi_w); row = response (component of
    /// dU/dF), column = strain: the slope of G1 is G2_affine - G2_relaxation.
    strain_matrix<D, T> G2_affine, G2_relaxation;
    /// The relaxed total energy W(F) (every term: the shape energy too): its dW/dF and its
    /// d2W/dF dF (symmetric). Without a shape energy, G1 and G2_affine - G2_relaxation.
    mat<D, T> G1_energy;
    strain_matrix<D, T> G2_energy;
    std::vector<T> hessian_eigenvalues; ///< smallest non-trivial eigenvalues of H, ascending
    long rattlers = 0;
    long contacts = 0;         ///< contacts between non-rattlers
    long free_dof = 0;         ///< coordinates relaxed (after removing rattlers and pins)
    long zero_pivots = 0;      ///< further (unexpected) zero modes
    long negative_pivots = 0;  ///< H not positive semidefinite on the free coordinates
    double seconds_factor = 0; ///< analyse + factorise
    double seconds_total = 0;
    bool ok = true; ///< false when H had further zero or negative pivots
    std::string diagnosis;
    std::string factorisation;      ///< the one used: "simplicial" or "supernodal" ("" if none)
    std::string factorisation_note; ///< why the requested one was not used, if it was not

    /// The tensor of definition d.
    const voigt_matrix<D, T>& C(definition d) const {
        return d == definition::energy ? C_energy : C_stress;
    }
};

namespace detail {

/// y = H^+ x on the complement of the rigid motions of the active coordinates (translations,
/// rotations where the scene has them): project, solve with the pinned factorisation, embed,
/// project. Indices: active coordinate -> reduced (-1 pin).
template <int D, class T, class Factor>
struct pseudo_inverse_op {
    using Scalar = T;
    using vector = Eigen::Matrix<T, Eigen::Dynamic, 1>;
    using block = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
    const Factor* factor;
    const std::vector<int>* reduced; ///< active coordinate -> reduced index, -1 if pinned
    Eigen::Index n_active;
    Eigen::Index n_reduced;
    bool translations;
    /// Orthonormal rotations of the active coordinates about their centroid (orthogonal to the
    /// translations), n_active x (their number); none without rotational zero modes.
    const block* rotations = nullptr;

    Eigen::Index rows() const { return n_active; }
    Eigen::Index cols() const { return n_active; }
    /// The rigid motions removed.
    Eigen::Index modes() const {
        return (translations ? D : 0) + (rotations ? rotations->cols() : 0);
    }

    /// Removes the mean of every Cartesian component from each column, then the rotations.
    template <class M>
    void project(M& v) const {
        if (rotations)
            for (Eigen::Index c = 0; c < v.cols(); ++c)
                v.col(c) -= *rotations * (rotations->transpose() * v.col(c));
        if (!translations)
            return;
        for (Eigen::Index c = 0; c < v.cols(); ++c)
            for (int a = 0; a < D; ++a) {
                T mean = 0;
                for (Eigen::Index k = a; k < n_active; k += D)
                    mean += v(k, c);
                mean /= T(n_active / D);
                for (Eigen::Index k = a; k < n_active; k += D)
                    v(k, c) -= mean;
            }
    }

    /// v <- H^+ v, column by column (one block solve).
    template <class M>
    void apply(M& v) const {
        project(v);
        block b(n_reduced, v.cols());
        for (Eigen::Index k = 0; k < n_active; ++k)
            if ((*reduced)[std::size_t(k)] >= 0)
                b.row((*reduced)[std::size_t(k)]) = v.row(k);
        const block u = factor->solve(b);
        for (Eigen::Index k = 0; k < n_active; ++k) {
            const int r = (*reduced)[std::size_t(k)];
            if (r >= 0)
                v.row(k) = u.row(r);
            else
                v.row(k).setZero();
        }
        project(v);
    }

    void perform_op(const T* x_in, T* y_out) const {
        vector v = Eigen::Map<const vector>(x_in, n_active);
        apply(v);
        Eigen::Map<vector>(y_out, n_active) = v;
    }
};

/// The rotations of the active points (positions x at the active coordinates dof_of, D a point)
/// about `centre`, one column per rotation axis (2D: one), not normalised: the motion
/// e_a x (p - centre) of every point p.
template <int D, class T, class State>
Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>
rotation_generators(const State& x, const std::vector<Eigen::Index>& dof_of,
                    const vec<D, T>& centre) {
    const auto n = Eigen::Index(dof_of.size());
    Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> r(n, D * (D - 1) / 2);
    for (Eigen::Index k = 0; k < n; k += D) {
        const vec<D, T> p = x.template segment<D>(dof_of[std::size_t(k)]) - centre;
        if constexpr (D == 2) {
            r(k, 0) = -p[1];
            r(k + 1, 0) = p[0];
        } else {
            for (int a = 0; a < 3; ++a)
                r.block(k, a, 3, 1) = vec<3, T>::Unit(a).cross(p);
        }
    }
    return r;
}

/// The rotations of the active points about their centroid, orthonormal: n_active x r,
/// r = D (D - 1) / 2 unless the points are collinear (3D: 2) or fewer than two.
template <int D, class T, class State>
Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>
rotation_modes(const State& x, const std::vector<Eigen::Index>& dof_of) {
    using block = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
    const auto n = Eigen::Index(dof_of.size());
    const Eigen::Index points = n / D;
    block out(n, 0);
    if (points < 2)
        return out;
    vec<D, T> c = vec<D, T>::Zero();
    for (Eigen::Index k = 0; k < n; k += D)
        c += x.template segment<D>(dof_of[std::size_t(k)]);
    c /= T(points);
    Eigen::ColPivHouseholderQR<block> qr(rotation_generators<D, T>(x, dof_of, c));
    qr.setThreshold(T(1e-10));
    const Eigen::Index rank = qr.rank();
    out = qr.householderQ() * block::Identity(n, rank);
    return out;
}

/// Marks `count` more coordinates to pin, besides those already pinned (the first active point,
/// which removes the translations): the ones where the rotations about that point are largest
/// and independent (column-pivoted QR of their transpose), so that the pinned rows of the rigid
/// motions are invertible and no rigid motion satisfies every pin.
template <int D, class T, class State>
void pin_rotations(const State& x, const std::vector<Eigen::Index>& dof_of, Eigen::Index count,
                   std::vector<char>& pinned) {
    using block = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
    if (count == 0)
        return;
    const auto n = Eigen::Index(dof_of.size());
    const block r = rotation_generators<D, T>(x, dof_of, x.template segment<D>(dof_of[0]));
    std::vector<Eigen::Index> free;
    for (Eigen::Index k = 0; k < n; ++k)
        if (!pinned[std::size_t(k)])
            free.push_back(k);
    block rt(r.cols(), Eigen::Index(free.size())); // the unpinned rows, one row per rotation
    for (std::size_t j = 0; j < free.size(); ++j)
        rt.col(Eigen::Index(j)) = r.row(free[j]).transpose();
    Eigen::ColPivHouseholderQR<block> qr(rt);
    const auto& perm = qr.colsPermutation().indices();
    for (Eigen::Index j = 0; j < count; ++j)
        pinned[std::size_t(free[std::size_t(perm[j])])] = 1;
}

/// The k smallest eigenvalues of H over the active coordinates, rigid motions excluded.
template <int D, class T, class Factor>
std::vector<T> smallest_eigenvalues(const pseudo_inverse_op<D, T, Factor>& op,
                                    const Eigen::SparseMatrix<T>& H,
                                    const std::vector<Eigen::Index>& dof_of, int k) {
    using dense = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
    const bool translations = op.translations;
    const auto n = Eigen::Index(dof_of.size());
    const Eigen::Index nontrivial = n - op.modes();
    k = int(std::min<Eigen::Index>(k, nontrivial));
    std::vector<T> out;
    if (k <= 0)
        return out;
    if (n < 200 || k + 2 >= nontrivial) {
        // Dense: H_active + c (T T^T + R R^T) moves the translations T and the rotations R
        // (orthonormal) above the spectrum.
        const dense hf = dense(H);
        dense ha(n, n);
        for (Eigen::Index i = 0; i < n; ++i)
            for (Eigen::Index j = 0; j < n; ++j)
                ha(i, j) = hf(dof_of[std::size_t(i)], dof_of[std::size_t(j)]);
        // c exceeds every eigenvalue of H (Gershgorin)
        const T c = T(2) * (ha.cwiseAbs().rowwise().sum().maxCoeff() + T(1));
        if (translations) {
            const T w = c / T(n / D);
            for (Eigen::Index i = 0; i < n; ++i)
                for (Eigen::Index j = i % D; j < n; j += D)
                    ha(i, j) += w;
        }
        if (op.rotations)
            ha += c * (*op.rotations) * op.rotations->transpose();
        Eigen::SelfAdjointEigenSolver<dense> es(ha, Eigen::EigenvaluesOnly);
        for (int i = 0; i < k; ++i)
            out.push_back(es.eigenvalues()[i]);
        return out;
    }
    // Lanczos on H^+ (largest eigenvalues 1 / lambda_min) with the factorisation at hand.
    const Eigen::Index ncv = std::min<Eigen::Index>(nontrivial, std::max(2 * k + 1, 24));
    pseudo_inverse_op<D, T, Factor> opm = op; // Spectra takes the operator by non-const reference
    Spectra::SymEigsSolver<pseudo_inverse_op<D, T, Factor>> eigs(opm, k, ncv);
    eigs.init();
    eigs.compute(Spectra::SortRule::LargestAlge, 1000, T(1e-10));
    if (eigs.info() != Spectra::CompInfo::Successful)
        return out;
    const auto mu = eigs.eigenvalues();
    for (Eigen::Index i = 0; i < mu.size(); ++i)
        out.push_back(T(1) / mu[i]);
    std::sort(out.begin(), out.end());
    return out;
}

} // namespace detail

/// A copy of scene s whose rattlers (net.rattler) touch nothing: their radii shrunk by 1e-9, so
/// that H, Xi, A and the stress of the copy are those of the packing without them (the
/// condensed tessellation's voxels take them out the same way).
template <class Scene, class Network>
Scene without_rattlers(const Scene& s, const Network& net) {
    Scene out(s);
    typename Scene::radius_vector r = s.radius();
    for (Eigen::Index k = 0; k < r.size(); ++k)
        if (net.rattler[std::size_t(k)])
            r[k] *= typename Scene::scalar(1e-9);
    out.set_radius(r);
    return out;
}

/// The modulus tensors C^E and C^S of scene s in the relaxed state x (linear response).
template <class Scene>
linear_response_result<Scene::dim, typename Scene::scalar>
linear_response(Scene& s, const typename Scene::dof_vector& x,
                const linear_response_params<typename Scene::scalar>& prm = {}) {
    constexpr int D = Scene::dim;
    using T = typename Scene::scalar;
    using vector = Eigen::Matrix<T, Eigen::Dynamic, 1>;
    if (prm.factorisation == linalg::factorisation::supernodal && !linalg::have_supernodal<T>)
        throw std::invalid_argument(
            "linear_response: the supernodal factorisation needs granvox built with CHOLMOD "
            "(Debian libsuitesparse-dev) and the scalar double");
    const auto t0 = std::chrono::steady_clock::now();
    linear_response_result<D, T> out;
    const T V = s.volume(x);
    const int n = int(s.size());
    const auto net = contact_network_of(s, x);

    // Rattlers are taken out of the packing, not held: removing only their coordinates would
    // hold them at their affine positions, and a contact of a rattler (however small its
    // overlap: a harmonic contact has its full stiffness at any overlap) would then tie its
    // partner, grain or wall vertex, to a point that in truth gives way (a rattler has no
    // stiffness of its own; the finite-strain protocol, which relaxes it, agrees: test
    // "rattlers that touch", boundary/walls). Their radii are
    // shrunk by 1e-9, so that they touch nothing and H, Xi, A and the stress are those of the
    // packing without them.
    // Only terms whose contacts come and go (overlaps) make rattlers: a node of a spring network
    // is held by its bonds whatever their number.
    const bool remove_rattlers = prm.remove_rattlers && Scene::has_contact_terms;
    std::optional<Scene> without;
    if (remove_rattlers && net.n_rattlers > 0)
        without.emplace(without_rattlers(s, net));
    Scene& m = without ? *without : s;

    out.stress = m.stress(x);
    out.G1 = m.strain_gradient(x);
    out.G2_affine = m.strain_hessian(x);
    const auto xi = m.mixed_hessian(x);
    // The relaxation responds to every term: with free vertices the shape energy of flexible
    // walls adds to the right-hand side, d x / d F = -H^+ (Xi + Xi_w), while the grains' dU/dF is
    // of the material terms (scene/basic_scene.hpp): the slope of the grains' G1 is
    // A - Xi^T H^+ (Xi + Xi_w). The relaxed total energy has (A + A_w) - (Xi + Xi_w)^T H^+ (...).
    constexpr bool shape_energy = Scene::has_structure_terms;
    const bool structure = shape_energy && s.free_vertices() > 0;
    typename Scene::mixed_matrix xi_structure;
    if (structure)
        xi_structure = m.mixed_hessian(x, term_set::every);
    const auto& xi_rhs = structure ? xi_structure : xi;
    out.G1_energy = shape_energy ? m.strain_gradient(x, term_set::every) : out.G1;
    const strain_matrix<D, T> energy_affine =
        shape_energy ? m.strain_hessian(x, term_set::every) : out.G2_affine;
    strain_matrix<D, T> energy_relaxation = strain_matrix<D, T>::Zero();
    const Eigen::SparseMatrix<T> H = m.hessian(x);

    // Free coordinates: non-rattler grains, then free boundary vertices.
    out.rattlers = remove_rattlers ? net.n_rattlers : 0;
    out.contacts = net.n_contacts;
    std::vector<int> active_of(std::size_t(s.dof()), -1); // dof -> active index
    std::vector<Eigen::Index> dof_of;                     // active index -> dof
    for (int k = 0; k < n; ++k)
        if (!remove_rattlers || !net.rattler[std::size_t(k)])
            for (int a = 0; a < D; ++a) {
                active_of[std::size_t(D * k + a)] = int(dof_of.size());
                dof_of.push_back(D * k + a);
            }
    for (Eigen::Index k = s.grain_dof(); k < s.dof(); ++k) {
        active_of[std::size_t(k)] = int(dof_of.size());
        dof_of.push_back(k);
    }
    const auto n_active = Eigen::Index(dof_of.size());
    constexpr bool translations = Scene::translation_invariant;
    const std::string rigid = Scene::rotation_invariant ? "rigid motions" : "translations";
    // Rotations of the active points about their centroid, orthonormal, and the coordinates to
    // pin besides the first active grain so that none of them survives (see the file comment).
    using block = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
    block rotations;
    std::vector<char> pinned(std::size_t(n_active), 0);
    for (Eigen::Index k = 0; k < std::min<Eigen::Index>(translations ? D : 0, n_active); ++k)
        pinned[std::size_t(k)] = 1;
    if constexpr (Scene::rotation_invariant) {
        static_assert(translations, "a rotation-invariant scene is translation invariant");
        rotations = detail::rotation_modes<D, T>(x, dof_of);
        detail::pin_rotations<D, T>(x, dof_of, rotations.cols(), pinned);
    }
    const auto n_pinned = Eigen::Index(std::count(pinned.begin(), pinned.end(), char(1)));

    out.G2_relaxation.setZero();
    mat<D, T> volume_relaxation = mat<D, T>::Zero();
    bool relaxed_volume = false;
    if (n_active > n_pinned) {
        // Pin the coordinates that remove the rigid motions (the first active grain for the
        // translations).
        std::vector<int> reduced(std::size_t(n_active), -1);
        Eigen::Index n_reduced = 0;
        for (Eigen::Index k = 0; k < n_active; ++k)
            if (!pinned[std::size_t(k)])
                reduced[std::size_t(k)] = int(n_reduced++);
        // Lower triangle of H over the reduced coordinates. dof -> reduced is increasing, so the
        // filtered columns stay sorted and are written in place (no triplet sort).
        Eigen::SparseMatrix<T> Hr(n_reduced, n_reduced);
        Hr.reserve(H.nonZeros() / 2 + n_reduced);
        for (int col = 0; col < H.outerSize(); ++col) {
            const int ca = active_of[std::size_t(col)];
            const int cr = ca < 0 ? -1 : reduced[std::size_t(ca)];
            if (cr < 0)
                continue;
            Hr.startVec(cr);
            for (typename Eigen::SparseMatrix<T>::InnerIterator it(H, col); it; ++it) {
                const int ra = active_of[std::size_t(it.row())];
                const int rr = ra < 0 ? -1 : reduced[std::size_t(ra)];
                if (rr >= cr)
                    Hr.insertBack(rr, cr) = it.value();
            }
        }
        Hr.finalize();

        out.free_dof = long(n_reduced);

        // Xi in the active coordinates. A scene whose energy is invariant under a rotation of
        // everything (grains, cell, walls) has dU/dF . W = 0 for every antisymmetric W at every
        // state, so Xi(:, ab) = Xi(:, ba): D (D + 1) / 2 solves instead of D^2. Checked, not
        // assumed; otherwise all D^2 columns are solved.
        block xa(n_active, D * D), xr(n_active, D * D);
        for (Eigen::Index k = 0; k < n_active; ++k) {
            xa.row(k) = xi.row(dof_of[std::size_t(k)]);
            xr.row(k) = xi_rhs.row(dof_of[std::size_t(k)]);
        }
        T asym = 0;
        for (int a = 0; a < D; ++a)
            for (int b = a + 1; b < D; ++b)
                asym = std::max({asym, (xa.col(a * D + b) - xa.col(b * D + a)).norm(),
                                 (xr.col(a * D + b) - xr.col(b * D + a)).norm()});
        const bool symmetric =
            asym <= T(1e3) * std::numeric_limits<T>::epsilon() * std::max(xa.norm(), xr.norm());
        std::vector<int> solved;            // the columns ab solved
        std::array<int, D * D> solved_of{}; // F component ab -> its solved column
        for (int a = 0; a < D; ++a)
            for (int b = 0; b < D; ++b) {
                if (symmetric && b < a) {
                    solved_of[std::size_t(a * D + b)] = solved_of[std::size_t(b * D + a)];
                    continue;
                }
                solved_of[std::size_t(a * D + b)] = int(solved.size());
                solved.push_back(a * D + b);
            }

        const auto finish = [&](const auto& factor) {
            using factor_type = std::decay_t<decltype(factor)>;
            out.factorisation = std::string(factor_type::name());
            const linalg::inertia in =
                linalg::count_inertia(vector(factor.pivots()), prm.pivot_tol);
            out.zero_pivots += in.zero;
            out.negative_pivots += in.negative;
            if (out.zero_pivots || out.negative_pivots) {
                out.ok = false;
                out.diagnosis = "Hessian over the free coordinates has " +
                                std::to_string(out.zero_pivots) + " zero and " +
                                std::to_string(out.negative_pivots) +
                                " negative pivots beyond the removed rattlers and " + rigid;
            }
            detail::pseudo_inverse_op<D, T, factor_type> op{
                &factor,   &reduced,     n_active,
                n_reduced, translations, rotations.cols() > 0 ? &rotations : nullptr};
            block rhs(n_active, Eigen::Index(solved.size())), lhs(rhs.rows(), rhs.cols());
            for (std::size_t c = 0; c < solved.size(); ++c) {
                const int ab = solved[c], ba = (ab % D) * D + ab / D;
                rhs.col(Eigen::Index(c)) =
                    symmetric ? block((xr.col(ab) + xr.col(ba)) / T(2)) : block(xr.col(ab));
                lhs.col(Eigen::Index(c)) =
                    symmetric ? block((xa.col(ab) + xa.col(ba)) / T(2)) : block(xa.col(ab));
            }
            block u = rhs;
            op.apply(u);
            op.project(lhs);
            // g(p, q) = (P Xi)_p^T H^+ (P Xi_rhs)_q over the solved columns: row = response
            // (the component p of dU/dF), column = strain applied (q).
            const auto expand = [&](const block& g, strain_matrix<D, T>& out_g) {
                for (int p = 0; p < D * D; ++p)
                    for (int q = 0; q < D * D; ++q)
                        out_g(p, q) = g(solved_of[std::size_t(p)], solved_of[std::size_t(q)]);
            };
            expand(lhs.transpose() * u, out.G2_relaxation);
            if (!structure) // otherwise not symmetric in general (the shape term is not in A)
                out.G2_relaxation = (out.G2_relaxation + out.G2_relaxation.transpose()) / T(2);
            if (structure) { // (P Xi_rhs)^T H^+ (P Xi_rhs): symmetric
                op.project(rhs);
                expand(rhs.transpose() * u, energy_relaxation);
                energy_relaxation = (energy_relaxation + energy_relaxation.transpose()) / T(2);
            } else {
                energy_relaxation = out.G2_relaxation;
            }
            if (s.free_vertices() > 0) {
                // The volume relaxes with the free vertices: dV/dF_q = V delta + dV/dx . dx/dF_q,
                // dx/dF_q = -H^+ Xi_rhs(:, q) (u holds H^+ Xi_rhs over the solved columns).
                const vector vg_all = s.volume_gradient(x);
                vector vg(n_active);
                for (Eigen::Index k = 0; k < n_active; ++k)
                    vg[k] = vg_all[dof_of[std::size_t(k)]];
                const vector w = -(u.transpose() * vg) / V;
                for (int q = 0; q < D * D; ++q)
                    volume_relaxation(q / D, q % D) = w[solved_of[std::size_t(q)]];
                relaxed_volume = true;
            }

            if (prm.hessian_eigenvalues > 0)
                out.hessian_eigenvalues =
                    detail::smallest_eigenvalues<D, T>(op, H, dof_of, prm.hessian_eigenvalues);
        };

        const auto tf = std::chrono::steady_clock::now();
        const auto factor_seconds = [&] { return seconds_since(tf); };
        bool done = false;
#if defined(GRANVOX_HAVE_CHOLMOD) // supernodal_factor exists only then
        if constexpr (linalg::have_supernodal<T>) {
            // automatic: the measured crossover unless the caller set one (see the params).
            const long supernodal_from = prm.supernodal_min_dof >= 0 ? prm.supernodal_min_dof
                                         : D == 3                    ? 1400
                                                  : std::numeric_limits<long>::max();
            if (prm.factorisation == linalg::factorisation::supernodal ||
                (prm.factorisation == linalg::factorisation::automatic &&
                 n_reduced >= supernodal_from)) {
                linalg::supernodal_factor f;
                if (f.compute(Hr)) {
                    out.seconds_factor = factor_seconds();
                    finish(f);
                    done = true;
                } else {
                    out.factorisation_note = "supernodal LL^T failed (H not positive definite on "
                                             "the free coordinates): simplicial LDL^T instead";
                }
            }
        }
#endif
        if (!done) {
            linalg::simplicial_factor<T> f;
            const bool factored = f.compute(Hr);
            out.seconds_factor = factor_seconds();
            if (!factored) { // Eigen stops at an exactly zero pivot
                out.factorisation = std::string(linalg::simplicial_factor<T>::name());
                out.ok = false;
                // How singular: the zero and negative eigenvalues of H over the reduced
                // coordinates (dense, where that is affordable), else at least one zero mode.
                const Eigen::Index dense_limit = 3000;
                if (n_reduced <= dense_limit) {
                    using dense = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
                    const dense hd = dense(Hr).template selfadjointView<Eigen::Lower>();
                    Eigen::SelfAdjointEigenSolver<dense> es(hd, Eigen::EigenvaluesOnly);
                    // Round-off of an eigenvalue is ~ n eps max|lambda|.
                    const linalg::inertia in =
                        linalg::count_inertia(es.eigenvalues(), T(n_reduced) * prm.pivot_tol);
                    out.zero_pivots = in.zero;
                    out.negative_pivots += in.negative;
                    out.diagnosis = "Hessian over the free coordinates is singular: " +
                                    std::to_string(out.zero_pivots) + " zero and " +
                                    std::to_string(out.negative_pivots) +
                                    " negative eigenvalues beyond the removed rattlers and " +
                                    rigid + " (floppy or unstable: no modulus tensor)";
                } else {
                    out.zero_pivots = 1;
                    out.diagnosis = "Hessian over the free coordinates is singular (an exactly "
                                    "zero pivot beyond the removed rattlers and " +
                                    rigid + ")";
                }
            } else {
                finish(f);
            }
        }
    }

    const strain_matrix<D, T> g2 = out.G2_affine - out.G2_relaxation;
    out.G2_energy = energy_affine - energy_relaxation;
    out.C_energy = energy_moduli<D, T>(out.G2_energy, V);
    out.C_stress =
        stress_moduli<D, T>(g2, out.G1, V, relaxed_volume ? &volume_relaxation : nullptr);
    out.seconds_total = seconds_since(t0);
    return out;
}

} // namespace granvox::elastic

/// linear_response for scene S (instances.hpp).
#define GRANVOX_LINEAR_RESPONSE_INSTANCES(S)                                                       \
    GRANVOX_INSTANTIATE granvox::elastic::linear_response_result<S::dim, S::scalar>                \
    granvox::elastic::linear_response<S>(                                                          \
        S&, const S::dof_vector&, const ::granvox::elastic::linear_response_params<S::scalar>&);

#if defined(GRANVOX_COMPILED_INSTANCES) && !defined(GRANVOX_INSTANTIATE)
#define GRANVOX_INSTANTIATE extern template
GRANVOX_INSTANCE_SCENES(GRANVOX_LINEAR_RESPONSE_INSTANCES)
#undef GRANVOX_INSTANTIATE
#endif
