/// @file local_term.hpp  Assembly of energy terms made of local elements: an element couples a
/// few points (a grain and the vertices of a wall facet, the two ends of an edge spring, the four
/// vertices of a hinge) and gives its energy u, gradient g and Hessian h over their D P
/// coordinates (point k's coordinate a at D k + a). Everything the scene needs follows from
/// (u, g, h) and the point positions p:
///   dU/dx           g on the free points (dof index >= 0; held points are dropped)
///   d2U/dx dx       h on the free points
///   dU/dF_ab        sum_k g_ka p_kb
///   d2U/dF_ab dF_cd sum_kl h_(ka)(lc) p_kb p_ld
///   d2U/dx_kc dF_ab sum_l h_(kc)(la) p_lb + g_ka delta_bc      (free k)
/// for the deformation x -> F x of every point, held or free. The last three need a
/// translation-invariant element (sum_k g_k = 0), which every wall element is, so that they do
/// not depend on the origin.
///
/// The Hessians of wall elements are the forward-mode derivative (Eigen's AutoDiffScalar) of
/// their hand-written gradient: exact to round-off, written once, and only evaluated for
/// Hessians and strain derivatives, never in the minimisers' loop. The tests check both against
/// finite differences and against second derivatives of the energy alone by nested AutoDiff.
#pragma once

#include <type_traits>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <unsupported/Eigen/AutoDiff>

namespace granvox::local {

/// Adds g to the gradient G on the free points (dofs[k] the first dof of point k, -1 if held).
template <int D, class Dofs, class Grad, class Out>
void add_gradient(const Dofs& dofs, const Grad& g, Out& G) {
    for (Eigen::Index k = 0; k < Eigen::Index(dofs.size()); ++k)
        if (dofs[k] >= 0)
            for (int a = 0; a < D; ++a)
                G[dofs[k] + a] += g[D * k + a];
}

/// Adds h on the free points into a Hessian sink (energy/hessian_sink.hpp: triplets, or a dense
/// matrix).
template <int D, class T, class Dofs, class Hess, class Sink>
void add_hessian(const Dofs& dofs, const Hess& h, Sink& t) {
    const auto n = Eigen::Index(dofs.size());
    for (Eigen::Index k = 0; k < n; ++k)
        if (dofs[k] >= 0)
            for (Eigen::Index l = 0; l < n; ++l)
                if (dofs[l] >= 0)
                    for (int a = 0; a < D; ++a)
                        for (int c = 0; c < D; ++c)
                            t.emplace_back(dofs[k] + a, dofs[l] + c, h(D * k + a, D * l + c));
}

/// Adds dU/dF_ab = sum_k g_ka p_kb.
template <int D, class Points, class Grad, class M>
void add_strain_gradient(const Points& p, const Grad& g, M& out) {
    for (Eigen::Index k = 0; k < p.cols(); ++k)
        for (int a = 0; a < D; ++a)
            for (int b = 0; b < D; ++b)
                out(a, b) += g[D * k + a] * p(b, k);
}

/// Adds d2U/dF_ab dF_cd = sum_kl h_(ka)(lc) p_kb p_ld (row a D + b, column c D + d).
template <int D, class Points, class Hess, class M>
void add_strain_hessian(const Points& p, const Hess& h, M& out) {
    for (Eigen::Index k = 0; k < p.cols(); ++k)
        for (Eigen::Index l = 0; l < p.cols(); ++l)
            for (int a = 0; a < D; ++a)
                for (int c = 0; c < D; ++c) {
                    const auto hv = h(D * k + a, D * l + c);
                    for (int b = 0; b < D; ++b)
                        for (int d = 0; d < D; ++d)
                            out(a * D + b, c * D + d) += hv * p(b, k) * p(d, l);
                }
}

/// Adds Xi_(kc)(ab) = sum_l h_(kc)(la) p_lb + g_ka delta_bc on the free points k.
template <int D, class Dofs, class Points, class Grad, class Hess, class M>
void add_mixed_hessian(const Dofs& dofs, const Points& p, const Grad& g, const Hess& h, M& xi) {
    for (Eigen::Index k = 0; k < p.cols(); ++k) {
        if (dofs[k] < 0)
            continue;
        for (int c = 0; c < D; ++c)
            for (int a = 0; a < D; ++a)
                for (int b = 0; b < D; ++b) {
                    std::decay_t<decltype(g[0])> v = b == c ? g[D * k + a] : 0;
                    for (Eigen::Index l = 0; l < p.cols(); ++l)
                        v += h(D * k + c, D * l + a) * p(b, l);
                    xi(dofs[k] + c, a * D + b) += v;
                }
    }
}

/// The Jacobian of a gradient function by forward-mode automatic differentiation: grad(q, g)
/// writes the gradient g (n entries) at the coordinates q (n entries), both in an AutoDiff
/// scalar; N = n at compile time or Eigen::Dynamic. Returns g at q in *g_out when given.
template <int N, class T, class Grad>
Eigen::Matrix<T, N, N> jacobian(const Eigen::Matrix<T, N, 1>& q, Grad&& grad,
                                Eigen::Matrix<T, N, 1>* g_out = nullptr) {
    using deriv = Eigen::Matrix<T, N, 1>;
    using ad = Eigen::AutoDiffScalar<deriv>;
    const Eigen::Index n = q.size();
    Eigen::Matrix<ad, N, 1> qa(n), ga(n);
    for (Eigen::Index k = 0; k < n; ++k)
        qa[k] = ad(q[k], n, k);
    grad(qa, ga);
    Eigen::Matrix<T, N, N> h(n, n);
    for (Eigen::Index k = 0; k < n; ++k) {
        if (ga[k].derivatives().size() == 0)
            h.row(k).setZero(); // a constant entry
        else
            h.row(k) = ga[k].derivatives().transpose();
        if (g_out)
            (*g_out)[k] = ga[k].value();
    }
    return (h + h.transpose()) / T(2);
}

} // namespace granvox::local
