/// @file pair_term.hpp  The grain-grain energy term U = sum_pairs U(1 - r_ij/sigma_ij): energy,
/// gradient, sparse Hessian, virial and strain derivatives, over a Verlet list in the scene's
/// geometry (periodic images, or open space inside walls).
#pragma once

#include <cstddef>
#include <limits>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Sparse>

#include "granvox/energy/contact.hpp"
#include "granvox/energy/view.hpp"
#include "granvox/neighbour/verlet_list.hpp"
#include "granvox/potential/pair_potential.hpp"

namespace granvox {

/// Grain-grain repulsion (through every periodic image within range, in a periodic cell).
template <int D, real_scalar T, pair_potential<T> Potential, class Geometry = periodic<D, T>>
class pair_term {
  public:
    static constexpr bool material = true;
    static constexpr bool translation_invariant = true;
    /// U depends on the distances between grains only (in a space without images).
    static constexpr bool rotation_invariant = true;
    static constexpr bool contact_term = true;
    using view = grain_view<D, T, Geometry>;

    explicit pair_term(Potential pot = {}, T skin = T(0.3),
                       neighbour_method method = neighbour_method::automatic)
        : pot_(pot), list_(skin, method) {}

    const Potential& potential() const { return pot_; }
    const verlet_list<D, T, Geometry>& list() const { return list_; }

    /// The same interface as every energy term of a scene (energy/term.hpp): over a scene_view,
    /// with the gradient as a state vector (the grains are its first D N entries).
    template <class B, class G>
    T energy_gradient(const scene_view<D, T, B>& v, G& g) {
        Eigen::Map<Eigen::Matrix<T, D, Eigen::Dynamic>> gm(g.data(), D, v.grains.x.cols());
        return energy_gradient(v.grains, gm);
    }
    /// The same, with dU/d ln(lambda) of the uniform dilation from the same pass (below).
    template <class B, class G>
    T energy_gradient(const scene_view<D, T, B>& v, G& g, T& dilation) {
        Eigen::Map<Eigen::Matrix<T, D, Eigen::Dynamic>> gm(g.data(), D, v.grains.x.cols());
        return energy_gradient(v.grains, gm, dilation);
    }
    template <class B>
    T energy(const scene_view<D, T, B>& v) {
        return energy(v.grains);
    }
    template <class B, class Sink>
    void add_hessian(const scene_view<D, T, B>& v, Sink& t) {
        add_hessian(v.grains, t);
    }
    template <class B>
    void add_strain_gradient(const scene_view<D, T, B>& v, mat<D, T>& g) {
        add_strain_gradient(v.grains, g);
    }
    template <class B, class M>
    void add_strain_hessian(const scene_view<D, T, B>& v, M& h) {
        add_strain_hessian(v.grains, h);
    }
    template <class B, class M>
    void add_mixed_hessian(const scene_view<D, T, B>& v, M& xi) {
        add_mixed_hessian(v.grains, xi);
    }
    template <class B>
    void add_contacts(const scene_view<D, T, B>& v, std::vector<contact<D, T>>& out) {
        const auto c = contacts(v.grains);
        out.insert(out.end(), c.begin(), c.end());
    }

    /// Rebuilds the pair list if the configuration left its range of validity.
    void update(const view& s) { list_.update(s.x, s.box, s.radius); }

    /// Calls f(k, i, j, r, sigma, r2) for every listed pair that overlaps (|r| < sigma_ij), in
    /// list order; k indexes the list (list().image[k] is the pair's image).
    template <class F>
    void for_each_overlap(const view& s, F&& f) {
        update(s);
        scan(s, f);
    }

    /// U, and adds dU/dx to g (D x N). NaN when a position is not finite (so that a minimiser
    /// stops with status non_finite instead of dropping the grain).
    template <class Grad>
    T energy_gradient(const view& s, Grad& g) {
        return gradient_pass<false>(s, g, nullptr);
    }

    /// The same, and sets `dilation` to dU/d ln(lambda) at lambda = 1 for the uniform dilation
    /// x -> lambda x, H -> lambda H: sum_pairs (dU/dr) |r| = tr(dU/dF) = -D V p, in the same pass.
    template <class Grad>
    T energy_gradient(const view& s, Grad& g, T& dilation) {
        dilation = 0;
        return gradient_pass<true>(s, g, &dilation);
    }

    /// U alone.
    T energy(const view& s) {
        using std::sqrt;
        update(s);
        if (!list_.finite())
            return std::numeric_limits<T>::quiet_NaN();
        T u = 0;
        scan(s, [&](std::size_t, int, int, const vec<D, T>&, T sigma, T r2) {
            u += pot_.value(T(1) - sqrt(r2) / sigma);
        });
        return u;
    }

    /// Adds V Sigma = -dU/de = sum_pairs (-dU/dr) r r^T / r (compression positive).
    void add_virial(const view& s, mat<D, T>& w) {
        using std::sqrt;
        for_each_overlap(s, [&](std::size_t, int, int, const vec<D, T>& r, T sigma, T r2) {
            const T d = sqrt(r2);
            w += (pot_.d1(T(1) - d / sigma) / (sigma * d)) * (r * r.transpose());
        });
    }

    /// Adds the Hessian d2U/dx dx into a sink (energy/hessian_sink.hpp; dof index D * grain +
    /// axis). Per pair the block K = U_rr n n^T + (U_r / r)(I - n n^T) enters +K on (i,i), (j,j)
    /// and -K on (i,j), (j,i). A sink that can reserve is given room for every listed pair at
    /// once: no reallocation copies, and the pages past the overlapping pairs' entries are never
    /// touched (a fresh process pays for every page it touches, docs/BENCHMARKS.md).
    template <class Sink>
    void add_hessian(const view& s, Sink& t) {
        update(s);
        if constexpr (requires { t.reserve(std::size_t(1)); })
            t.reserve(t.size() + std::size_t(4 * D * D) * list_.size());
        scan(s, [&](std::size_t, int a, int b, const vec<D, T>& r, T sigma, T r2) {
            const mat<D, T> K = stiffness(r, sigma, r2);
            for (int p = 0; p < D; ++p)
                for (int q = 0; q < D; ++q) {
                    t.emplace_back(D * a + p, D * a + q, K(p, q));
                    t.emplace_back(D * b + p, D * b + q, K(p, q));
                    t.emplace_back(D * a + p, D * b + q, -K(p, q));
                    t.emplace_back(D * b + p, D * a + q, -K(p, q));
                }
        });
    }

    /// The overlapping pairs.
    std::vector<contact<D, T>> contacts(const view& s) {
        using std::sqrt;
        std::vector<contact<D, T>> out;
        for_each_overlap(s, [&](std::size_t k, int a, int b, const vec<D, T>& r, T sigma, T r2) {
            out.push_back({a, b, list_.image[k], r, T(1) - sqrt(r2) / sigma});
        });
        return out;
    }

    /// Adds dU/dF_ab at F = I, the deformation x -> F x, H -> F H applied to every pair
    /// vector r: sum_pairs t_a r_b with t = dU/dr = U_r n (n = r / |r|).
    void add_strain_gradient(const view& s, mat<D, T>& g) {
        using std::sqrt;
        for_each_overlap(s, [&](std::size_t, int, int, const vec<D, T>& r, T sigma, T r2) {
            const T d = sqrt(r2);
            const T ur = -pot_.d1(T(1) - d / sigma) / sigma;
            g += (ur / d) * (r * r.transpose());
        });
    }

    /// Adds d2U/dF_ab dF_cd at F = I (row and column a D + b): sum_pairs K_ac r_b r_d, with
    /// K the pair stiffness block of add_hessian.
    template <class M>
    void add_strain_hessian(const view& s, M& h) {
        for_each_overlap(s, [&](std::size_t, int, int, const vec<D, T>& r, T sigma, T r2) {
            const mat<D, T> K = stiffness(r, sigma, r2);
            for (int a = 0; a < D; ++a)
                for (int b = 0; b < D; ++b)
                    for (int c = 0; c < D; ++c)
                        for (int d = 0; d < D; ++d)
                            h(a * D + b, c * D + d) += K(a, c) * r[b] * r[d];
        });
    }

    /// Adds Xi = d2U/dx dF_ab at F = I (rows dof D k + c, columns a D + b). Per pair
    /// d(t_a r_b)/dr_c = K_ac r_b + t_a delta_bc enters + on grain j and - on grain i.
    template <class M>
    void add_mixed_hessian(const view& s, M& xi) {
        using std::sqrt;
        for_each_overlap(s, [&](std::size_t, int i, int j, const vec<D, T>& r, T sigma, T r2) {
            const T d = sqrt(r2);
            const vec<D, T> t = (-pot_.d1(T(1) - d / sigma) / (sigma * d)) * r;
            const mat<D, T> K = stiffness(r, sigma, r2);
            for (int c = 0; c < D; ++c)
                for (int a = 0; a < D; ++a)
                    for (int b = 0; b < D; ++b) {
                        const T v = K(a, c) * r[b] + (b == c ? t[a] : T(0));
                        xi(D * j + c, a * D + b) += v;
                        xi(D * i + c, a * D + b) -= v;
                    }
        });
    }

  private:
    /// U and dU/dx added to g; with Dilation, also sum_pairs (dU/dr) |r| into *dilation (a
    /// compile-time choice: the minimisers' loop carries nothing it does not use).
    template <bool Dilation, class Grad>
    T gradient_pass(const view& s, Grad& g, T* dilation) {
        using std::sqrt;
        update(s);
        if (!list_.finite())
            return std::numeric_limits<T>::quiet_NaN();
        T u = 0;
        [[maybe_unused]] T w = 0;
        scan(s, [&](std::size_t, int a, int b, const vec<D, T>& r, T sigma, T r2) {
            const T d = sqrt(r2);
            const T delta = T(1) - d / sigma;
            u += pot_.value(delta);
            const T c = pot_.d1(delta) / (sigma * d);
            const vec<D, T> f = c * r; // -dU/dr_j
            g.col(a) += f;
            g.col(b) -= f;
            if constexpr (Dilation)
                w -= c * r2; // (dU/dr) |r| = -f . r
        });
        if constexpr (Dilation)
            *dilation = w;
        return u;
    }

    /// d2U/dr dr of one pair: U_rr n n^T + (U_r / r)(I - n n^T).
    mat<D, T> stiffness(const vec<D, T>& r, T sigma, T r2) const {
        using std::sqrt;
        const T d = sqrt(r2);
        const T delta = T(1) - d / sigma;
        const T ur = -pot_.d1(delta) / sigma;
        const T urr = pot_.d2(delta) / (sigma * sigma);
        const vec<D, T> nv = r / d;
        return (urr - ur / d) * (nv * nv.transpose()) + (ur / d) * mat<D, T>::Identity();
    }

    /// The loop of for_each_overlap over an up-to-date list: the pairs with image 0 first,
    /// without the shift add, then the others. (Branch-free variants, which compact the
    /// overlapping pairs into a buffer first or evaluate every pair, measured slower.)
    template <class F>
    void scan(const view& s, F&& f) const {
        const std::size_t n = list_.size(), n0 = list_.direct();
        const int* li = list_.i.data();
        const int* lj = list_.j.data();
        const vec<D, T>* sh = list_.shift.data();
        auto test = [&](std::size_t k, int a, int b, const vec<D, T>& r) {
            const T sigma = s.radius[a] + s.radius[b];
            const T r2 = r.squaredNorm();
            if (r2 < sigma * sigma)
                f(k, a, b, r, sigma, r2);
        };
        for (std::size_t k = 0; k < n0; ++k)
            test(k, li[k], lj[k], s.x.col(lj[k]) - s.x.col(li[k]));
        for (std::size_t k = n0; k < n; ++k)
            test(k, li[k], lj[k], s.x.col(lj[k]) - s.x.col(li[k]) + sh[k]);
    }

    Potential pot_;
    verlet_list<D, T, Geometry> list_;
};

} // namespace granvox
