/// @file pair_loop.bench.cpp  Where the time of the pair forces goes, and what other loops over
/// the same pairs cost (docs/BENCHMARKS.md "Where a FIRE step goes"). On the input of
/// bench_forces (random 3D phi = 0.655 and 2D phi = 0.86 starts, N = 1024, the library's Verlet
/// list with skin 0.3), each in one run and checked against the library's energy and gradient:
///
///   library     periodic_scene::energy_gradient (list check, g = 0, the pair term's loop)
///   loop        the library's loop alone (test every listed pair, a branch on contact)
///   cached      the same with sigma and 1/sigma stored per pair (one division and two radius
///               loads fewer a pair)
///   branchless  every listed pair evaluated, the force masked to 0 off contact
///   compacted   a first pass that writes the overlapping pairs to a buffer, then the forces
///   batched     the branch on contact, the contacts' square roots and divisions in batches of
///               16 through Eigen's packets, then their scatter
///   full list   each pair stored for both grains (CSR), forces gathered, nothing scattered
/// and the floors: the loads alone (sum of r^2 over every listed pair), the contacts alone
/// (a list of only the overlapping pairs: no branch), the contacts without the scatter, and the
/// contacts without the square root and divisions.
///
/// usage: bench_pair_loop [N=1024]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "granvox/packing/jamming.hpp"

namespace {

using namespace granvox;

double sink = 0;

/// Best of 5 repeats of `reps` calls, in microseconds a call.
template <class F>
double best_us(F&& f, int reps) {
    double best = 1e30;
    for (int r = 0; r < 5; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        for (int k = 0; k < reps; ++k)
            f();
        best = std::min(
            best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    return 1e6 * best / reps;
}

template <int D>
void run(int n, double phi) {
    using M = Eigen::Matrix<double, D, Eigen::Dynamic>;
    const auto radius = bidisperse_radii<double>(n);
    const auto box = cube_for_fraction<D, double>(radius, phi);
    Eigen::VectorXd x = random_positions<D, double>(box, n, 1), g(D * n);
    periodic_scene<D, harmonic, double> s(box, radius);
    const double u_ref = s.energy_gradient(x, g);
    const Eigen::VectorXd g_ref = g;
    verlet_list<D, double> list(0.3);
    Eigen::Map<const M> xm(x.data(), D, n);
    list.build(xm, s.boundary(), s.radius());
    const std::size_t np = list.size(), n0 = list.direct();
    const int* li = list.i.data();
    const int* lj = list.j.data();
    const double* X = x.data();
    M gm(D, n);
    double* G = gm.data();
    std::vector<double> sig(np), isig(np), shx(D * np);
    for (std::size_t k = 0; k < np; ++k) {
        sig[k] = radius[li[k]] + radius[lj[k]];
        isig[k] = 1 / sig[k];
        for (int c = 0; c < D; ++c)
            shx[D * k + c] = list.shift[k][c];
    }
    // r = x_j - x_i (+ shift) of pair k into r[], returns r^2.
    auto pair_vector = [&](std::size_t k, double* r) {
        const int a = li[k], b = lj[k];
        double r2 = 0;
        for (int c = 0; c < D; ++c) {
            r[c] = X[D * b + c] - X[D * a + c] + shx[D * k + c];
            r2 += r[c] * r[c];
        }
        return r2;
    };
    auto scatter = [&](int a, int b, double cc, const double* r) {
        for (int c = 0; c < D; ++c) {
            G[D * a + c] += cc * r[c];
            G[D * b + c] -= cc * r[c];
        }
    };

    auto loop = [&] {
        gm.setZero();
        double u = 0;
        auto test = [&](int a, int b, const vec<D, double>& r) {
            const double sg = radius[a] + radius[b], r2 = r.squaredNorm();
            if (r2 < sg * sg) {
                const double d = std::sqrt(r2), de = 1 - d / sg;
                u += de * de / 2;
                const vec<D, double> f = (de / (sg * d)) * r;
                gm.col(a) += f;
                gm.col(b) -= f;
            }
        };
        for (std::size_t k = 0; k < n0; ++k)
            test(li[k], lj[k], xm.col(lj[k]) - xm.col(li[k]));
        for (std::size_t k = n0; k < np; ++k)
            test(li[k], lj[k], xm.col(lj[k]) - xm.col(li[k]) + list.shift[k]);
        return u;
    };
    struct cached_pair {
        int i, j;
        double sigma, inv_sigma;
    };
    std::vector<cached_pair> cp(np);
    for (std::size_t k = 0; k < np; ++k)
        cp[k] = {li[k], lj[k], sig[k], isig[k]};
    auto cached = [&] {
        gm.setZero();
        double u = 0;
        auto test = [&](const cached_pair& p, const double* sh) {
            double r[D], r2 = 0;
            for (int c = 0; c < D; ++c) {
                r[c] = X[D * p.j + c] - X[D * p.i + c] + (sh ? sh[c] : 0.0);
                r2 += r[c] * r[c];
            }
            if (r2 < p.sigma * p.sigma) {
                const double d = std::sqrt(r2), de = 1 - d * p.inv_sigma;
                u += de * de / 2;
                scatter(p.i, p.j, de * p.inv_sigma / d, r);
            }
        };
        for (std::size_t k = 0; k < n0; ++k)
            test(cp[k], nullptr);
        for (std::size_t k = n0; k < np; ++k)
            test(cp[k], &shx[D * k]);
        return u;
    };
    auto branchless = [&] {
        gm.setZero();
        double u = 0;
        for (std::size_t k = 0; k < np; ++k) {
            double r[D];
            const double r2 = pair_vector(k, r);
            const bool hit = r2 < sig[k] * sig[k];
            const double d = std::sqrt(r2), de = 1 - d * isig[k];
            u += hit ? de * de / 2 : 0.0;
            scatter(li[k], lj[k], hit ? de * isig[k] / d : 0.0, r);
        }
        return u;
    };
    std::vector<double> buf((D + 1) * np);
    std::vector<int> hits(np);
    auto compacted = [&] {
        gm.setZero();
        double u = 0;
        std::size_t m = 0;
        for (std::size_t k = 0; k < np; ++k) {
            double* r = &buf[(D + 1) * m];
            r[D] = pair_vector(k, r);
            hits[m] = int(k);
            m += r[D] < sig[k] * sig[k];
        }
        for (std::size_t q = 0; q < m; ++q) {
            const std::size_t k = std::size_t(hits[q]);
            const double* r = &buf[(D + 1) * q];
            const double d = std::sqrt(r[D]), de = 1 - d * isig[k];
            u += de * de / 2;
            scatter(li[k], lj[k], de * isig[k] / d, r);
        }
        return u;
    };
    auto batched = [&] {
        gm.setZero();
        constexpr int W = 16;
        using batch = Eigen::Array<double, W, 1>;
        alignas(64) double br[D][W], b2[W], bis[W], bc[W];
        int ba[W], bb[W], m = 0;
        batch uacc = batch::Zero();
        auto flush = [&](int w) {
            for (int q = w; q < W; ++q) { // padding: r^2 = sigma^2 = 1, no force and no energy
                b2[q] = 1;
                bis[q] = 1;
            }
            Eigen::Map<batch, Eigen::Aligned64> R2(b2), IS(bis), CC(bc);
            const batch d = R2.sqrt(), de = 1.0 - d * IS;
            CC = de * IS / d;
            uacc += 0.5 * de * de;
            for (int q = 0; q < w; ++q) {
                double r[D];
                for (int c = 0; c < D; ++c)
                    r[c] = br[c][q];
                scatter(ba[q], bb[q], bc[q], r);
            }
        };
        for (std::size_t k = 0; k < np; ++k) {
            double r[D];
            const double r2 = pair_vector(k, r);
            if (r2 < sig[k] * sig[k]) {
                for (int c = 0; c < D; ++c)
                    br[c][m] = r[c];
                b2[m] = r2;
                bis[m] = isig[k];
                ba[m] = li[k];
                bb[m] = lj[k];
                if (++m == W) {
                    flush(W);
                    m = 0;
                }
            }
        }
        flush(m);
        return uacc.sum();
    };
    // Full list: each pair under both members (CSR by grain), the partner's shift signed.
    std::vector<int> start(std::size_t(n) + 1, 0);
    for (std::size_t k = 0; k < np; ++k) {
        ++start[std::size_t(li[k]) + 1];
        ++start[std::size_t(lj[k]) + 1];
    }
    for (int p = 0; p < n; ++p)
        start[std::size_t(p) + 1] += start[std::size_t(p)];
    std::vector<int> fj(2 * np);
    std::vector<double> fsh(2 * np * D), fsig(2 * np), fis(2 * np);
    {
        std::vector<int> fill(start.begin(), start.end() - 1);
        for (std::size_t k = 0; k < np; ++k)
            for (int side = 0; side < 2; ++side) {
                const int own = side ? lj[k] : li[k], other = side ? li[k] : lj[k];
                const std::size_t slot = std::size_t(fill[std::size_t(own)]++);
                fj[slot] = other;
                for (int c = 0; c < D; ++c)
                    fsh[D * slot + c] = side ? -shx[D * k + c] : shx[D * k + c];
                fsig[slot] = sig[k];
                fis[slot] = isig[k];
            }
    }
    auto full_list = [&] {
        double u = 0;
        for (int a = 0; a < n; ++a) {
            double xa[D], fa[D] = {};
            for (int c = 0; c < D; ++c)
                xa[c] = X[D * a + c];
            for (int q = start[std::size_t(a)]; q < start[std::size_t(a) + 1]; ++q) {
                const std::size_t sq = std::size_t(q);
                double r[D], r2 = 0;
                for (int c = 0; c < D; ++c) {
                    r[c] = X[D * fj[sq] + c] - xa[c] + fsh[D * sq + c];
                    r2 += r[c] * r[c];
                }
                const bool hit = r2 < fsig[sq] * fsig[sq];
                const double d = std::sqrt(r2), de = 1 - d * fis[sq];
                u += hit ? de * de / 4 : 0.0; // each pair twice
                const double cc = hit ? de * fis[sq] / d : 0.0;
                for (int c = 0; c < D; ++c)
                    fa[c] += cc * r[c];
            }
            for (int c = 0; c < D; ++c)
                G[D * a + c] = fa[c];
        }
        return u;
    };
    // The floors.
    auto loads = [&] {
        double acc = 0;
        for (std::size_t k = 0; k < np; ++k) {
            double r[D];
            acc += pair_vector(k, r);
        }
        return acc;
    };
    std::vector<std::size_t> on; // the overlapping pairs
    for (std::size_t k = 0; k < np; ++k) {
        double r[D];
        if (pair_vector(k, r) < sig[k] * sig[k])
            on.push_back(k);
    }
    std::vector<int> oi(on.size()), oj(on.size());
    std::vector<double> osh(D * on.size()), osig(on.size()), ois(on.size());
    for (std::size_t q = 0; q < on.size(); ++q) {
        oi[q] = li[on[q]];
        oj[q] = lj[on[q]];
        for (int c = 0; c < D; ++c)
            osh[D * q + c] = shx[D * on[q] + c];
        osig[q] = sig[on[q]];
        ois[q] = isig[on[q]];
    }
    auto contact_vector = [&](std::size_t q, double* r) {
        double r2 = 0;
        for (int c = 0; c < D; ++c) {
            r[c] = X[D * oj[q] + c] - X[D * oi[q] + c] + osh[D * q + c];
            r2 += r[c] * r[c];
        }
        return r2;
    };
    auto contacts = [&] {
        gm.setZero();
        double u = 0;
        for (std::size_t q = 0; q < on.size(); ++q) {
            double r[D];
            const double d = std::sqrt(contact_vector(q, r)), de = 1 - d / osig[q];
            u += de * de / 2;
            scatter(oi[q], oj[q], de / (osig[q] * d), r);
        }
        return u;
    };
    auto contacts_no_scatter = [&] {
        double u = 0, acc = 0;
        for (std::size_t q = 0; q < on.size(); ++q) {
            double r[D];
            const double d = std::sqrt(contact_vector(q, r)), de = 1 - d / osig[q];
            u += de * de / 2;
            acc += de / (osig[q] * d) * r[0];
        }
        return u + 1e-300 * acc;
    };
    auto contacts_no_math = [&] {
        gm.setZero();
        double u = 0;
        for (std::size_t q = 0; q < on.size(); ++q) {
            double r[D];
            const double r2 = contact_vector(q, r);
            u += r2;
            scatter(oi[q], oj[q], osig[q], r);
        }
        return u;
    };

    std::printf("D=%d N=%d phi=%.3f: %zu listed pairs (%zu with an image), %zu contacts\n", D, n,
                phi, np, np - n0, on.size());
    const int reps = 2000;
    auto report = [&](const char* name, auto&& f, bool checked) {
        const double u = f();
        Eigen::Map<const Eigen::VectorXd> gv(G, D * n);
        const double t = best_us([&] { sink += f(); }, reps);
        if (checked)
            std::printf("  %-24s %7.2f us  %5.2f ns a listed pair  |dU| %.1e  max |dg| %.1e\n",
                        name, t, 1e3 * t / double(np), std::abs(u - u_ref),
                        (gv - g_ref).cwiseAbs().maxCoeff());
        else
            std::printf("  %-24s %7.2f us  %5.2f ns a listed pair  (floor)\n", name, t,
                        1e3 * t / double(np));
        if (checked && !(std::abs(u - u_ref) <= 1e-10 * std::abs(u_ref) &&
                         (gv - g_ref).cwiseAbs().maxCoeff() <= 1e-12)) {
            std::fprintf(stderr, "%s: not the library's energy and gradient\n", name);
            std::exit(1);
        }
    };
    report(
        "library",
        [&] {
            const double u = s.energy_gradient(x, g);
            gm = Eigen::Map<const M>(g.data(), D, n);
            return u;
        },
        true);
    report("loop", loop, true);
    report("cached", cached, true);
    report("branchless", branchless, true);
    report("compacted", compacted, true);
    report("batched", batched, true);
    report("full list", full_list, true);
    report("floor: loads", loads, false);
    report("floor: contacts", contacts, true);
    report("floor: no scatter", contacts_no_scatter, false);
    report("floor: no sqrt, divide", contacts_no_math, false);
}

} // namespace

int main(int argc, char** argv) {
    const int n = argc > 1 ? std::atoi(argv[1]) : 1024;
    if (n < 2 || n % 2) {
        std::fprintf(stderr, "usage: bench_pair_loop [even N >= 2]\n");
        return 2;
    }
    run<3>(n, 0.655);
    run<2>(n, 0.86);
    std::printf("(sink %g)\n", sink);
}
