/// @file term_check.hpp  The generic checker every energy term of a scene passes: its gradient,
/// Hessian and the three strain derivatives against central finite differences of the term's own
/// energy and gradient, for term I of any scene in any state.
///
/// Routes: dU/dx from U; d2U/dx dx from dU/dx; dU/dF_ab from U(F x) (every point moved, held
/// vertices and the cell included); d2U/dF dF from the strain gradient of the deformed scene
/// referred back to F = I (dU/dF at F = G1(F) F^-T); d2U/dx dF from F^T dU/dx(F x). Errors are
/// relative to the norm of the compared quantity, which must be non-zero (a term that does not
/// act fails: nothing is compared against zero).
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Sparse>

namespace granvox::test {

struct term_errors {
    double gradient = 0, hessian = 0, strain_gradient = 0, strain_hessian = 0, mixed = 0;
    /// Norms of the compared quantities (each must be > 0 for the check to mean anything).
    double gradient_norm = 0, hessian_norm = 0, strain_gradient_norm = 0, strain_hessian_norm = 0,
           mixed_norm = 0;

    double worst() const {
        return std::max({gradient, hessian, strain_gradient, strain_hessian, mixed});
    }
    bool all_nonzero() const {
        return gradient_norm > 0 && hessian_norm > 0 && strain_gradient_norm > 0 &&
               strain_hessian_norm > 0 && mixed_norm > 0;
    }
};

template <std::size_t I, class Scene>
term_errors check_term(const Scene& s0, const typename Scene::dof_vector& x, double h = 1e-6) {
    constexpr int D = Scene::dim;
    using T = typename Scene::scalar;
    using vector = typename Scene::dof_vector;
    using dense = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
    const Eigen::Index n = s0.dof();
    auto energy = [&](const Scene& s, const vector& y) {
        Scene c = s;
        return c.template visit_term<I>(y, [](auto& t, const auto& v) { return T(t.energy(v)); });
    };
    auto gradient = [&](const Scene& s, const vector& y) {
        Scene c = s;
        vector g = vector::Zero(y.size());
        c.template visit_term<I>(y, [&](auto& t, const auto& v) { t.energy_gradient(v, g); });
        return g;
    };
    auto strain_gradient = [&](const Scene& s, const vector& y) {
        Scene c = s;
        mat<D, T> g = mat<D, T>::Zero();
        c.template visit_term<I>(y, [&](auto& t, const auto& v) { t.add_strain_gradient(v, g); });
        return g;
    };
    auto deformed = [&](const mat<D, T>& F) {
        Scene c = s0;
        vector y = x;
        c.deform(y, F);
        return std::pair<Scene, vector>(c, y);
    };
    auto unit = [](int a, int b) {
        mat<D, T> e = mat<D, T>::Zero();
        e(a, b) = 1;
        return e;
    };
    const T th = T(h);
    term_errors err;

    // Analytic quantities.
    Scene s = s0;
    const vector g = gradient(s, x);
    std::vector<Eigen::Triplet<T>> trip;
    s.template visit_term<I>(x, [&](auto& t, const auto& v) { t.add_hessian(v, trip); });
    Eigen::SparseMatrix<T> hs(n, n);
    hs.setFromTriplets(trip.begin(), trip.end());
    const dense H(hs);
    const mat<D, T> G1 = strain_gradient(s, x);
    Eigen::Matrix<T, D * D, D* D> G2 = Eigen::Matrix<T, D * D, D * D>::Zero();
    s.template visit_term<I>(x, [&](auto& t, const auto& v) { t.add_strain_hessian(v, G2); });
    Eigen::Matrix<T, Eigen::Dynamic, D* D> Xi =
        Eigen::Matrix<T, Eigen::Dynamic, D * D>::Zero(n, D * D);
    s.template visit_term<I>(x, [&](auto& t, const auto& v) { t.add_mixed_hessian(v, Xi); });

    // Finite differences in the state.
    vector gfd(n);
    dense hfd(n, n);
    for (Eigen::Index k = 0; k < n; ++k) {
        vector xp = x, xm = x;
        xp[k] += th;
        xm[k] -= th;
        gfd[k] = (energy(s0, xp) - energy(s0, xm)) / (2 * th);
        hfd.col(k) = (gradient(s0, xp) - gradient(s0, xm)) / (2 * th);
    }
    err.gradient_norm = double(g.norm());
    err.gradient = double((g - gfd).norm() / g.norm());
    err.hessian_norm = double(H.norm());
    err.hessian = double((H - hfd).norm() / H.norm());

    // Finite differences in F.
    mat<D, T> g1fd;
    Eigen::Matrix<T, D * D, D * D> g2fd;
    Eigen::Matrix<T, Eigen::Dynamic, D * D> xifd(n, D * D);
    for (int a = 0; a < D; ++a)
        for (int b = 0; b < D; ++b) {
            const mat<D, T> Fp = mat<D, T>::Identity() + th * unit(a, b),
                            Fm = mat<D, T>::Identity() - th * unit(a, b);
            auto [sp, yp] = deformed(Fp);
            auto [sm, ym] = deformed(Fm);
            g1fd(a, b) = (energy(sp, yp) - energy(sm, ym)) / (2 * th);
            const mat<D, T> dp = strain_gradient(sp, yp) * Fp.inverse().transpose(),
                            dm = strain_gradient(sm, ym) * Fm.inverse().transpose();
            const mat<D, T> d2 = (dp - dm) / (2 * th);
            for (int c = 0; c < D; ++c)
                for (int d = 0; d < D; ++d)
                    g2fd(c * D + d, a * D + b) = d2(c, d);
            // dU/dx at F: F^T times the gradient of the deformed scene, point by point.
            auto pull = [&](const vector& gy, const mat<D, T>& F) {
                vector out = gy;
                for (Eigen::Index k = 0; k + D <= n; k += D)
                    out.template segment<D>(k) = F.transpose() * gy.template segment<D>(k);
                return out;
            };
            xifd.col(a * D + b) =
                (pull(gradient(sp, yp), Fp) - pull(gradient(sm, ym), Fm)) / (2 * th);
        }
    err.strain_gradient_norm = double(G1.norm());
    err.strain_gradient = double((G1 - g1fd).norm() / G1.norm());
    err.strain_hessian_norm = double(G2.norm());
    err.strain_hessian = double((G2 - g2fd).norm() / G2.norm());
    err.mixed_norm = double(Xi.norm());
    err.mixed = double((Xi - xifd).norm() / Xi.norm());
    return err;
}

} // namespace granvox::test
