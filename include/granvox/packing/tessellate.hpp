/// @file tessellate.hpp  A tessellation assembled from voxel packings: n^D voxels of one edge
/// matrix sharing their walls (boundary/wall_mesh.hpp), each filled with a packing of a library
/// by an assignment (homogeneous, layers, or any map), ready to have its interior (and some
/// exterior) vertices freed (tessellation_free_mask, flexible walls), relaxed and measured
/// (simulate_tessellation); the reference it is compared with (the mean C of its voxels), and the
/// test for an unjammed one.
///
/// A library packing fits a voxel of the tessellation when its own voxel has the same shape: it
/// is then scaled by f = (det H / det H_k)^(1/D), positions and radii alike, so that the overlaps
/// (and, with them, pN^2, the contact network and the anisotropy) are those of the packing as
/// jammed; its moduli scale by f^-D (harmonic) as its pressure does. One scale rule for every
/// route (tessellate, design, Python): the tessellation's voxel is that of the library's first
/// packing of its shape (scale_packing): packing 0's wherever the library shares one shape,
/// whichever packings are assigned, so that an assignment of a library is one tessellation bit
/// for bit (a homogeneous tessellation of packing k holds copies of it scaled onto packing 0's
/// voxel); a library that mixes shapes (FLEX voxels re-seated each in its own parallelepiped)
/// takes the first packing of the shape assigned.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "granvox/core/enum_names.hpp"
#include "granvox/elastic/measurement.hpp"
#include "granvox/minimize/choice.hpp"
#include "granvox/packing/jamming.hpp"
#include "granvox/packing/voxel_start.hpp"
#include "granvox/scene/walled_scene.hpp"

namespace granvox {

/// A packing in one voxel with held vertices at H c_k (voxel_mesh): grain centres (one per
/// column, the voxel's vertex 0 at the origin), radii and the edge matrix H.
template <int D, class T = double>
struct voxel_packing {
    Eigen::Matrix<T, D, Eigen::Dynamic> x;
    Eigen::Matrix<T, Eigen::Dynamic, 1> radius;
    mat<D, T> h = mat<D, T>::Identity();
};

/// How packings are assigned to the voxels: one packing everywhere, or the lower and the upper
/// layers along the last axis (c_{D-1} < n - n/2: the lower half, the middle layer with it when n
/// is odd).
enum class tessellation_pattern { homogeneous, layers };

inline constexpr enum_names<tessellation_pattern, 2> tessellation_pattern_names{
    "assignment",
    {{{tessellation_pattern::homogeneous, "homogeneous"},
      {tessellation_pattern::layers, "layers"}}}};

/// The library index of each of the n^D voxels (voxel index sum_a c_a n^a): `first` everywhere
/// (homogeneous) or in the lower layers and `second` in the upper ones (layers).
template <int D>
std::vector<int> tessellation_assignment(tessellation_pattern p, int n, int first, int second) {
    const int cells = lattice_cells<D>(n), layer = lattice_cells<D - 1>(n);
    std::vector<int> out(std::size_t(cells), first);
    if (p == tessellation_pattern::layers)
        for (int c = 0; c < cells; ++c)
            if (c / layer >= n - n / 2)
                out[std::size_t(c)] = second;
    return out;
}

/// Whether packing p's voxel is a multiple of edge matrix h (f H_p = H within 1e-9 of |H|, f > 0).
template <int D, class T>
bool fits_voxel(const voxel_packing<D, T>& p, const mat<D, T>& h) {
    using std::pow;
    if (!(p.h.determinant() > T(0)))
        return false;
    const T f = pow(h.determinant() / p.h.determinant(), T(1) / T(D));
    return (f * p.h - h).norm() <= T(1e-9) * h.norm();
}

/// The factor f that scales packing p's voxel onto edge matrix h (f H_p = H within 1e-9 of |H|);
/// throws std::invalid_argument when the shapes differ.
template <int D, class T>
T voxel_scale(const voxel_packing<D, T>& p, const mat<D, T>& h) {
    using std::pow;
    const T f = pow(h.determinant() / p.h.determinant(), T(1) / T(D));
    if (!fits_voxel(p, h))
        throw std::invalid_argument("a voxel packing of another shape cannot fill this "
                                    "tessellation's voxels (its edge matrix is not a multiple "
                                    "of the tessellation's; a FLEX voxel re-seated in the "
                                    "parallelepiped fitted to its walls has a shape of its own)");
    return f;
}

/// The parallelepiped nearest to a voxel's wall vertices: origin t and edge matrix H, and the
/// largest distance of a vertex from its corner t + H c_k.
template <int D, class T>
struct fitted_voxel {
    vec<D, T> origin = vec<D, T>::Zero();
    mat<D, T> h = mat<D, T>::Identity();
    T distance = 0;
};

/// A voxel whose wall vertices lie within this fraction of its smallest grain radius of the
/// fitted parallelepiped (fit_parallelepiped) fills it; farther, its copies would not share faces.
inline constexpr double voxel_fit_tolerance = 0.1;

/// The t and H that minimise sum_k |b_k - t - H c_k|^2 over the wall vertices b (one column per
/// vertex of voxel_mesh, whose vertex k is the corner H c_k, c_k in {0, 1}^D): linear least
/// squares. A FIX voxel's vertices are their parallelepiped (distance 0 to round-off); a FLEX
/// voxel jammed with free vertices moves them almost affinely, along its soft shear and by a few
/// per cent of volume (docs/PHYSICS.md, section 2), so its packing fits the fitted voxel to within
/// the distance. Throws std::invalid_argument unless b has a voxel's number of vertices.
template <int D, class T>
fitted_voxel<D, T> fit_parallelepiped(const Eigen::Matrix<T, D, Eigen::Dynamic>& b) {
    const wall_mesh<D, T> unit = voxel_mesh<D, T>(mat<D, T>::Identity());
    const int v = unit.vertices();
    if (b.cols() != v)
        throw std::invalid_argument("a voxel has " + std::to_string(v) + " wall vertices, not " +
                                    std::to_string(b.cols()));
    Eigen::Matrix<T, Eigen::Dynamic, D + 1> a(v, D + 1);
    Eigen::Matrix<T, Eigen::Dynamic, D> rhs(v, D);
    for (int k = 0; k < v; ++k) {
        a(k, 0) = T(1);
        a.row(k).template tail<D>() = unit.vertex[std::size_t(k)].transpose();
        rhs.row(k) = b.col(k).transpose();
    }
    const Eigen::Matrix<T, D + 1, D> sol = a.colPivHouseholderQr().solve(rhs);
    fitted_voxel<D, T> f;
    f.origin = sol.row(0).transpose();
    f.h = sol.template bottomRows<D>().transpose();
    for (int k = 0; k < v; ++k)
        f.distance = std::max(f.distance,
                              T((b.col(k) - f.origin - f.h * unit.vertex[std::size_t(k)]).norm()));
    return f;
}

/// The packing of a single-voxel scene (fixed_scene, or flexible_scene with its vertices held
/// at the corners of its edge matrix) in state x.
template <class Scene>
voxel_packing<Scene::dim, typename Scene::scalar>
voxel_packing_of(const Scene& s, const typename Scene::dof_vector& x) {
    constexpr int D = Scene::dim;
    using T = typename Scene::scalar;
    return {Eigen::Map<const Eigen::Matrix<T, D, Eigen::Dynamic>>(x.data(), D, s.size()),
            s.radius(), s.boundary().geometry().cell()};
}

/// A library of voxel packings: `count` packings of `grains` bidisperse grains
/// (bidisperse_radii), each jammed alone in a FIX voxel of edge matrix h by prm (from a random
/// start at prm.fast_phi_start_2d or _3d, seeds first_seed, first_seed + 1, ...). A seed that fails
/// to jam is left out and counted in *failed (if given), its diagnosis in *why.
template <int D, class T = double>
std::vector<voxel_packing<D, T>>
jam_voxel_library(int grains, int count, std::uint64_t first_seed, const jamming_params<T>& prm,
                  const std::type_identity_t<mat<D, T>>& h = mat<D, T>::Identity(),
                  int* failed = nullptr, std::string* why = nullptr) {
    std::vector<voxel_packing<D, T>> out;
    for (int k = 0; k < count; ++k) {
        auto [s, x] = voxel_start<fixed_scene<D, harmonic, T>>(bidisperse_radii<T>(grains),
                                                               prm.fast_start_fraction(D), h,
                                                               first_seed + std::uint64_t(k));
        const auto r = jam(s, x, prm);
        if (r.converged) {
            out.push_back(voxel_packing_of(s, x));
        } else {
            if (failed)
                ++*failed;
            if (why)
                *why = r.diagnosis;
        }
    }
    return out;
}

/// The library packing whose voxel a tessellation of `assign` takes (the scale rule, file
/// comment): the library's first packing of the shape of assign[0]'s voxel; packing 0 wherever
/// the library shares one shape.
template <int D, class T>
std::size_t scale_packing(const std::vector<voxel_packing<D, T>>& library,
                          const std::vector<int>& assign) {
    const mat<D, T>& h = library.at(std::size_t(assign.at(0))).h;
    for (std::size_t k = 0; k < library.size(); ++k)
        if (fits_voxel(library[k], h))
            return k;
    return std::size_t(assign[0]);
}

/// Packing p scaled onto a voxel of edge matrix h (voxel_scale): positions and radii times f.
template <int D, class T>
voxel_packing<D, T> scaled_to(const voxel_packing<D, T>& p, const mat<D, T>& h) {
    const T f = voxel_scale(p, h);
    return {f * p.x, f * p.radius, h};
}

/// The library with every packing scaled onto the first one's voxel (scaled_to): what a search
/// over assignments uses, so that any packing may fill the voxel that sets the scale.
template <int D, class T>
std::vector<voxel_packing<D, T>> scaled_library(std::vector<voxel_packing<D, T>> library) {
    if (!library.empty()) {
        const mat<D, T> h = library.front().h;
        for (auto& p : library)
            p = scaled_to(p, h);
    }
    return library;
}

/// Throws std::invalid_argument unless `assign` names one packing of a library of `library`
/// packings for each of the n^D voxels.
template <int D>
void check_assignment(const std::vector<int>& assign, int n, std::size_t library) {
    const std::size_t cells = std::size_t(lattice_cells<D>(n));
    if (assign.size() != cells)
        throw std::invalid_argument("the assignment names " + std::to_string(assign.size()) +
                                    " packings for " + std::to_string(cells) + " voxels");
    for (const int k : assign)
        if (k < 0 || std::size_t(k) >= library)
            throw std::invalid_argument("the assignment names packing " + std::to_string(k) +
                                        " of a library of " + std::to_string(library));
}

/// Scene (fixed_scene or flexible_scene) and state of the n^D tessellation with voxel c holding
/// library packing assign[c], scaled onto the voxel of library packing scale_packing().
/// Flexible walls:
/// the FLEX shape energy over the whole mesh (springs off the diagonals of `plane`'s faces), the
/// vertices marked in `free` in the state (empty: every vertex held). Throws
/// std::invalid_argument on an assignment of the wrong length or out of the library, a packing
/// of another voxel shape, or free vertices with fixed walls.
template <class Scene>
std::pair<Scene, typename Scene::dof_vector>
tessellate(const std::vector<voxel_packing<Scene::dim, typename Scene::scalar>>& library,
           const std::vector<int>& assign, int n, const std::vector<bool>& free = {},
           wall_form form = wall_form::per_triangle, voxel_plane plane = voxel_plane::xy) {
    constexpr int D = Scene::dim;
    using T = typename Scene::scalar;
    using walls_type = typename Scene::boundary_type;
    if (n < 1)
        throw std::invalid_argument("a tessellation needs n >= 1 voxels per side");
    check_assignment<D>(assign, n, library.size());
    const std::size_t cells = assign.size();
    const mat<D, T> h = library[scale_packing(library, assign)].h;
    std::vector<int> grains;
    Eigen::Index total = 0;
    for (const int k : assign) {
        grains.push_back(int(library[std::size_t(k)].radius.size()));
        total += grains.back();
    }
    walls_type w = walls_type::tessellation(h, n, grains, form);
    typename Scene::radius_vector radius(total);
    typename Scene::dof_vector x(D * total);
    Eigen::Index next = 0;
    for (std::size_t c = 0; c < cells; ++c) {
        const voxel_packing<D, T> p = scaled_to(library[std::size_t(assign[c])], h);
        const auto& cell = w.mesh().cells[c]; // its vertex 0: the voxel's origin
        const vec<D, T> origin = w.mesh().vertex[std::size_t(cell.vertices[0])];
        for (Eigen::Index i = 0; i < p.radius.size(); ++i, ++next) {
            radius[next] = p.radius[i];
            x.template segment<D>(D * next) = origin + p.x.col(i);
        }
    }
    Scene s(std::move(w), radius);
    if constexpr (walls_type::flexible)
        rest_shape(s) = wall_shape<D, T>::flex(s.boundary().mesh(), plane);
    if (!free.empty()) {
        if constexpr (walls_type::flexible)
            x = s.set_free(x, free);
        else
            throw std::invalid_argument("fixed walls hold every vertex: free vertices need "
                                        "flexible walls");
    }
    return {std::move(s), std::move(x)};
}

/// A packing re-seated in the parallelepiped fitted to its walls (reseat_voxel).
template <int D, class T = double>
struct reseated_voxel {
    voxel_packing<D, T> packing; ///< at force balance in the fitted voxel, walls held
    fitted_voxel<D, T> fit;
    minimize::result<T> relaxation;
};

/// The packing x, radius of a voxel whose wall vertices `walls` are close to but not exactly a
/// parallelepiped (a FLEX voxel relaxed with free vertices), re-seated in the parallelepiped
/// fitted to them (fit_parallelepiped): its grains shifted to that voxel's origin and relaxed
/// there with the walls held (damped Newton to 1e-14 unless `relax` says otherwise), so that it
/// is a held-wall voxel packing at force balance that copies of itself can tile. The grains
/// move by about the fit's distance; relaxation.converged() says whether force balance was
/// reached.
template <int D, class T>
reseated_voxel<D, T>
reseat_voxel(const Eigen::Matrix<T, D, Eigen::Dynamic>& x,
             const Eigen::Matrix<T, Eigen::Dynamic, 1>& radius,
             const Eigen::Matrix<T, D, Eigen::Dynamic>& walls,
             const minimize::choice<T>& relax = {.which = minimize::method::newton},
             wall_form form = wall_form::per_triangle) {
    reseated_voxel<D, T> out;
    out.fit = fit_parallelepiped<D, T>(walls);
    const voxel_packing<D, T> shifted{x.colwise() - out.fit.origin, radius, out.fit.h};
    auto [s, y] = tessellate<fixed_scene<D, harmonic, T>>({shifted}, {0}, 1, {}, form);
    out.relaxation = minimize::run(s, y, relax);
    out.packing = voxel_packing_of(s, y);
    return out;
}

/// The moduli of packing p alone, scaled onto a voxel of edge matrix h (scaled_to), in held
/// walls of the given form: what a voxel contributes to a tessellation's reference.
template <int D, class T>
elastic::measurement<D, T> measure_voxel(const voxel_packing<D, T>& p, const mat<D, T>& h,
                                         const elastic::measure_params<T>& prm,
                                         wall_form form = wall_form::per_triangle) {
    auto [s, x] = tessellate<fixed_scene<D, harmonic, T>>({scaled_to(p, h)}, {0}, 1, {}, form);
    return elastic::measure(s, x, prm);
}

/// The reference a tessellation is compared with: the mean over its voxels of C (by prm) of
/// each voxel's packing alone, scaled onto the tessellation's voxel (scale_packing's), in held
/// walls of the given form (measure_voxel). Each library packing used is measured once.
template <int D, class T>
voigt_matrix<D, T> tessellation_reference(const std::vector<voxel_packing<D, T>>& library,
                                          const std::vector<int>& assign,
                                          const elastic::measure_params<T>& prm,
                                          wall_form form = wall_form::per_triangle) {
    if (assign.empty())
        throw std::invalid_argument("an assignment names at least one packing");
    const mat<D, T> h = library[scale_packing(library, assign)].h;
    std::vector<std::optional<voigt_matrix<D, T>>> c(library.size());
    voigt_matrix<D, T> mean = voigt_matrix<D, T>::Zero();
    for (const int k : assign) {
        auto& ck = c.at(std::size_t(k));
        if (!ck)
            ck = measure_voxel(library[std::size_t(k)], h, prm, form).C();
        mean += *ck / T(assign.size());
    }
    return mean;
}

/// An eigenvalue of C counts as vanished at or below this fraction of the largest |eigenvalue|.
inline constexpr double vanished_eigenvalue_tol = 1e-9;

/// Why a measured tessellation (or any packing) is unjammed, or nothing if it is jammed. The test:
/// linear response found zero modes beyond those of the rattlers, or negative ones (a freed
/// vertex lets a voxel collapse: the walls and grains have a floppy motion), or an eigenvalue of
/// C (of the measurement's definition) has vanished: its magnitude at or below
/// vanished_eigenvalue_tol of the largest. (A negative eigenvalue of C alone is not unjamming:
/// held walls can stabilise a packing that would shear away in a periodic cell.)
/// The test from its inputs: the zero and negative pivots of the Hessian beyond the rattlers'
/// and the eigenvalues of C.
template <int D, class T>
std::optional<std::string> unjammed(long zero_pivots, long negative_pivots,
                                    const voigt_vector<D, T>& ev) {
    if (zero_pivots > 0 || negative_pivots > 0)
        return "the Hessian has " + std::to_string(zero_pivots) + " zero and " +
               std::to_string(negative_pivots) +
               " negative modes beyond the rattlers' (a floppy motion of grains and walls)";
    const T top = ev.cwiseAbs().maxCoeff();
    const T low = ev.cwiseAbs().minCoeff();
    if (!(top > T(0)) || !(low > T(vanished_eigenvalue_tol) * top))
        return "C has an eigenvalue of magnitude " + std::to_string(double(low)) + ", at most " +
               std::to_string(vanished_eigenvalue_tol) + " times its largest " +
               std::to_string(double(top));
    return std::nullopt;
}

/// The test of a measurement.
template <int D, class T>
std::optional<std::string> unjammed(const elastic::measurement<D, T>& m) {
    return unjammed<D, T>(m.linear.zero_pivots, m.linear.negative_pivots, m.eigenvalues());
}

/// A relaxation that stalled with its max force within the round-off floor (roundoff_force:
/// what rounding the coordinates to doubles can leave) counts as converged, as jam() counts it:
/// the one criterion of simulate_tessellation and of the condensed route
/// (packing/condensed_tessellation.hpp). Small tessellations stall a little above 1e-14 (3D
/// 2 x 2 x 2 of 8 grains: 1.5e-14, where the floor is ~5e-14).
template <class Scene>
void relaxed_within_floor(Scene& s, const typename Scene::dof_vector& x,
                          minimize::result<typename Scene::scalar>& r) {
    if (r.stat == minimize::status::stalled && r.max_force <= roundoff_force(s, x)) {
        r.stat = minimize::status::converged;
        r.diagnosis.clear();
    }
}

/// Which vertices of a tessellation stay held: the exterior ones (the paper's: the interior
/// vertices relax with the grains, and free_exterior exterior ones drawn at random too), or all
/// of them (every voxel keeps its walls: C^S is then exactly the mean of its voxels',
/// tessellation_reference).
enum class tessellation_hold { exterior, all };

inline constexpr enum_names<tessellation_hold, 2> tessellation_hold_names{
    "held vertices",
    {{{tessellation_hold::exterior, "exterior"}, {tessellation_hold::all, "all"}}}};

/// How a tessellation is simulated (simulate_tessellation): the vertices held, the exterior
/// vertices freed besides the interior ones, the relaxation, the measurement and the walls.
template <class T = double>
struct tessellation_settings {
    tessellation_hold hold = tessellation_hold::exterior;
    int free_exterior = 0;  ///< exterior vertices freed at random (tessellation_free_mask)
    std::uint64_t seed = 0; ///< of the freed exterior vertices
    /// Damped Newton to a max force of 1e-14: FIRE crawls along a tessellation's soft modes.
    minimize::choice<T> relax{.which = minimize::method::newton};
    elastic::measure_params<T> measure; ///< C by linear response, stress definition, by default
    wall_form form = wall_form::per_triangle;
    voxel_plane plane = voxel_plane::xy; ///< 3D: the faces whose diagonals carry no spring
};

/// The vertices set frees in a tessellation of mesh m: none (hold all), or the interior ones and
/// set.free_exterior exterior ones drawn with set.seed (tessellation_free_mask). Throws
/// std::invalid_argument for free exterior vertices with every vertex held.
template <int D, class T>
std::vector<bool> free_mask_of(const wall_mesh<D, T>& m, const tessellation_settings<T>& set) {
    if (set.hold == tessellation_hold::all && set.free_exterior > 0)
        throw std::invalid_argument("free_exterior frees exterior vertices: it goes with hold "
                                    "exterior, not all");
    return set.hold == tessellation_hold::all
               ? std::vector<bool>(std::size_t(m.vertices()), false)
               : tessellation_free_mask(m, set.free_exterior, set.seed);
}

/// A tessellation assembled, relaxed and measured.
template <int D, class T = double>
struct simulated_tessellation {
    flexible_scene<D, harmonic, T> scene;
    typename flexible_scene<D, harmonic, T>::dof_vector x; ///< the relaxed state
    minimize::result<T> relaxation;
    elastic::measurement<D, T> m;
    std::optional<std::string> unjammed; ///< why it is unjammed (unjammed()), if it is
};

/// The n^D tessellation of library packings by assign (tessellate) with FLEX walls: interior
/// vertices and `set.free_exterior` exterior ones (drawn with `set.seed`) free, or every vertex
/// held (set.hold), everything relaxed by set.relax, then C measured over the tessellation's
/// volume and tested for unjamming. Throws std::invalid_argument for free exterior vertices with
/// every vertex held.
template <int D, class T>
simulated_tessellation<D, T> simulate_tessellation(const std::vector<voxel_packing<D, T>>& library,
                                                   const std::vector<int>& assign, int n,
                                                   const tessellation_settings<T>& set = {}) {
    auto [s, x] =
        tessellate<flexible_scene<D, harmonic, T>>(library, assign, n, {}, set.form, set.plane);
    x = s.set_free(x, free_mask_of(s.boundary().mesh(), set));
    auto rel = minimize::run(s, x, set.relax);
    relaxed_within_floor(s, x, rel);
    elastic::measure_params<T> prm = set.measure;
    prm.finite.relax = set.relax;
    auto m = elastic::measure(s, x, prm);
    auto loose = unjammed(m);
    return {std::move(s), std::move(x), std::move(rel), std::move(m), std::move(loose)};
}

} // namespace granvox
