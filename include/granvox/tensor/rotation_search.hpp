/// @file rotation_search.hpp  Minimising a smooth function of a rotation: sample sets of
/// directions and rotations, and a local Newton search on SO(D) from a start.
///
/// Every orientation the elastic analysis optimises (the directions of extreme moduli and wave
/// speeds, the axes of the closest symmetric tensor) is a minimum of some f(Q) over rotations Q.
/// The search parametrises rotations near Q as Q exp([w]) (w in R^3 in 3D, an angle in 2D), takes
/// the gradient and Hessian of f in w by central differences (step h = 1e-4: truncation error
/// ~h^2 relative, round-off ~eps/h^2 in the Hessian, harmless to a Newton step), and steps by
/// saddle-free Newton (Hessian eigenvalues replaced by their magnitudes; directions along which f
/// does not change, such as the spin about n of a function of n alone, are left out), halving a
/// step that does not lower f. Near a non-degenerate minimum it converges quadratically; the
/// minimiser is found to ~1e-8 rad and f to round-off. Samples from a grid find the basin: the
/// caller starts from the best few.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include "granvox/core/dimension.hpp"

namespace granvox {

/// Number of parameters of a rotation: 3 in 3D, 1 in 2D.
template <int D>
inline constexpr int rotation_parameters = D == 3 ? 3 : 1;

/// exp([w]) for w in the Lie algebra of SO(D): Rodrigues' formula in 3D, the rotation by w[0] in
/// 2D.
template <int D>
mat<D, double> rotation_exp(const Eigen::Matrix<double, rotation_parameters<D>, 1>& w) {
    if constexpr (D == 2) {
        const double c = std::cos(w[0]), s = std::sin(w[0]);
        mat<2, double> Q;
        Q << c, -s, s, c;
        return Q;
    } else {
        const double a = w.norm();
        if (a == 0)
            return mat<3, double>::Identity();
        return Eigen::AngleAxisd(a, w / a).toRotationMatrix();
    }
}

/// `count` unit vectors spread evenly over the unit sphere (3D: Fibonacci spiral) or half circle
/// (2D: angles k pi / count; a direction and its opposite give the same moduli).
template <int D>
std::vector<vec<D, double>> direction_samples(int count) {
    std::vector<vec<D, double>> out;
    out.reserve(std::size_t(count));
    for (int k = 0; k < count; ++k) {
        if constexpr (D == 2) {
            const double t = std::numbers::pi * double(k) / double(count);
            out.push_back(vec<2, double>(std::cos(t), std::sin(t)));
        } else {
            const double z = 1 - (2 * double(k) + 1) / double(count);
            const double r = std::sqrt(std::max(0.0, 1 - z * z));
            const double t = double(k) * std::numbers::pi * (3 - std::sqrt(5.0));
            out.push_back(vec<3, double>(r * std::cos(t), r * std::sin(t), z));
        }
    }
    return out;
}

/// `count` rotations: 3D Haar-random (normalised Gaussian quaternions, fixed seed, so that a
/// result is reproducible), 2D the angles k 2 pi / count.
template <int D>
std::vector<mat<D, double>> rotation_samples(int count, std::uint64_t seed = 1) {
    std::vector<mat<D, double>> out;
    out.reserve(std::size_t(count));
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> gauss;
    for (int k = 0; k < count; ++k) {
        if constexpr (D == 2) {
            Eigen::Matrix<double, 1, 1> w;
            w[0] = 2 * std::numbers::pi * double(k) / double(count);
            out.push_back(rotation_exp<2>(w));
        } else {
            Eigen::Quaterniond q(gauss(rng), gauss(rng), gauss(rng), gauss(rng));
            out.push_back(q.normalized().toRotationMatrix());
        }
    }
    return out;
}

/// The completion of a unit vector n (and, in 3D, a unit m perpendicular to it) to a rotation
/// whose first column is n (and second m).
template <int D>
mat<D, double> frame_of(const vec<D, double>& n, const vec<D, double>& m) {
    mat<D, double> Q;
    if constexpr (D == 2) {
        (void)m;
        Q << n[0], -n[1], n[1], n[0];
    } else {
        Q.col(0) = n;
        Q.col(1) = m;
        Q.col(2) = n.cross(m);
    }
    return Q;
}

/// A unit vector perpendicular to the unit vector n (3D: the cross product with the coordinate
/// axis least aligned with n; 2D: n turned by 90 degrees).
template <int D>
vec<D, double> perpendicular(const vec<D, double>& n) {
    if constexpr (D == 2) {
        return vec<2, double>(-n[1], n[0]);
    } else {
        int k = 0;
        n.cwiseAbs().minCoeff(&k);
        return n.cross(vec<3, double>::Unit(k)).normalized();
    }
}

/// The result of a local search.
template <int D>
struct rotation_minimum {
    mat<D, double> Q;
    double value;
    int evaluations = 0;
};

/// The gradient and Hessian of f(Q exp([w])) in w at w = 0.
template <int P>
struct rotation_derivatives {
    Eigen::Matrix<double, P, 1> g;
    Eigen::Matrix<double, P, P> H;
};

/// Local minimum of f(Q) near Q0 by saddle-free Newton steps from the derivatives derivs(Q, f(Q))
/// (a rotation_derivatives<P>; it may add the evaluations it spends to `evaluations`). Stops when
/// a step is below 1e-11 rad, when no halving of the step lowers f, or after 60 iterations.
/// `Free` parameters vary (see minimise_rotation).
template <int D, int Free, class F, class Derivs>
rotation_minimum<D> minimise_rotation_with(F&& f, Derivs&& derivs, const mat<D, double>& Q0) {
    static_assert(Free >= 1 && Free <= rotation_parameters<D>);
    constexpr int P = Free;
    using pvec = Eigen::Matrix<double, P, 1>;
    using pmat = Eigen::Matrix<double, P, P>;
    using wvec = Eigen::Matrix<double, rotation_parameters<D>, 1>;
    rotation_minimum<D> r{Q0, f(Q0), 1};
    auto exp_of = [](const pvec& p) {
        wvec w = wvec::Zero();
        w.template tail<P>() = p; // the leading body axes held
        return rotation_exp<D>(w);
    };
    for (int iter = 0; iter < 60; ++iter) {
        const rotation_derivatives<P> d = derivs(r.Q, r.value, r.evaluations);
        const Eigen::SelfAdjointEigenSolver<pmat> eig(d.H);
        const double scale = eig.eigenvalues().cwiseAbs().maxCoeff();
        pvec step = pvec::Zero();
        for (int i = 0; i < P; ++i) {
            const double lambda = std::abs(eig.eigenvalues()[i]);
            if (lambda > 1e-6 * scale)
                step -= eig.eigenvectors().col(i) * (eig.eigenvectors().col(i).dot(d.g) / lambda);
        }
        if (scale == 0 || !step.allFinite())
            break;
        if (step.norm() > 0.3)
            step *= 0.3 / step.norm();
        auto at = [&](const pvec& w) {
            ++r.evaluations;
            return f(mat<D, double>(r.Q * exp_of(w)));
        };
        double v = at(step);
        for (int half = 0; !(v < r.value) && half < 12; ++half) {
            step /= 2;
            v = at(step);
        }
        if (!(v < r.value))
            break; // no lower value along the step: converged to round-off
        r.Q = r.Q * exp_of(step);
        r.value = v;
        if (step.norm() < 1e-11)
            break;
    }
    // Re-orthonormalise against the drift of repeated products.
    if constexpr (D == 3) {
        const Eigen::JacobiSVD<mat<3, double>> svd(r.Q, Eigen::ComputeFullU | Eigen::ComputeFullV);
        r.Q = svd.matrixU() * svd.matrixV().transpose();
    }
    return r;
}

/// Local minimum of f(Q) near Q0 (see the file comment), the derivatives by central
/// differences. `Free` parameters vary: all of them, or, for an f of the first column n = Q e_1
/// alone (3D), the two rotations about the body axes e_2 and e_3 that move n (9 evaluations an
/// iteration instead of 19).
template <int D, int Free = rotation_parameters<D>, class F>
rotation_minimum<D> minimise_rotation(F&& f, const mat<D, double>& Q0) {
    constexpr int P = Free;
    using pvec = Eigen::Matrix<double, P, 1>;
    using wvec = Eigen::Matrix<double, rotation_parameters<D>, 1>;
    constexpr double h = 1e-4;
    auto differences = [&](const mat<D, double>& Q, double f0, int& evaluations) {
        auto at = [&](const pvec& p) {
            ++evaluations;
            wvec w = wvec::Zero();
            w.template tail<P>() = p;
            return f(mat<D, double>(Q * rotation_exp<D>(w)));
        };
        rotation_derivatives<P> d;
        for (int i = 0; i < P; ++i) {
            const pvec e = pvec::Unit(i) * h;
            const double fp = at(e), fm = at(-e);
            d.g[i] = (fp - fm) / (2 * h);
            d.H(i, i) = (fp - 2 * f0 + fm) / (h * h);
            for (int j = 0; j < i; ++j) {
                const pvec u = pvec::Unit(j) * h;
                d.H(i, j) = d.H(j, i) =
                    (at(e + u) - at(e - u) - at(u - e) + at(-e - u)) / (4 * h * h);
            }
        }
        return d;
    };
    return minimise_rotation_with<D, Free>(f, differences, Q0);
}

} // namespace granvox
