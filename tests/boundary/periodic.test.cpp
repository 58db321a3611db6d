/// @file periodic.test.cpp  The periodic cell: construction, heights, wrapping, deformation and
/// the image enumeration against a brute-force scan, in 2D and 3D.
#include <doctest/doctest.h>

#include <set>
#include <stdexcept>
#include <vector>

#include "granvox/boundary/periodic.hpp"
#include "support/configs.hpp"

using namespace granvox;

TEST_CASE_TEMPLATE("a cell needs a positive determinant; cube and volume", C,
                   GRANVOX_DIMS_SCALARS) {
    constexpr int D = C::D;
    using T = typename C::T;
    mat<D, T> flipped = mat<D, T>::Identity();
    flipped(0, 0) = T(-1);
    using cell = periodic<D, T>;
    CHECK_THROWS_AS(cell{flipped}, std::invalid_argument);
    const mat<D, T> zero = mat<D, T>::Zero();
    CHECK_THROWS_AS(cell{zero}, std::invalid_argument);
    const auto cube = periodic<D, T>::cube(T(2));
    CHECK(cube.volume() == T(D == 2 ? 4 : 8));
    const periodic<D, T> p(mat<D, T>(T(3) * test::skewed_shape<D, T>()));
    CHECK(test::close(p.volume(), mat<D, T>(T(3) * test::skewed_shape<D, T>()).determinant(),
                      T(1e-15)));
    CHECK((p.cell() * p.inverse() - mat<D, T>::Identity()).cwiseAbs().maxCoeff() <= T(1e-15));
}

TEST_CASE_TEMPLATE("heights are the distances between opposite faces", C, GRANVOX_DIMS_SCALARS) {
    constexpr int D = C::D;
    using T = typename C::T;
    const periodic<D, T> p(mat<D, T>(T(3) * test::skewed_shape<D, T>()));
    for (int a = 0; a < D; ++a) {
        // volume = height(a) x the (D-1)-volume of the face spanned by the other lattice vectors
        T face;
        if constexpr (D == 2) {
            face = p.cell().col(1 - a).norm();
        } else {
            const int b = (a + 1) % 3, c = (a + 2) % 3;
            face = vec<3, T>(p.cell().col(b)).cross(vec<3, T>(p.cell().col(c))).norm();
        }
        CHECK(test::close(p.height(a) * face, p.volume(), T(1e-14)));
    }
}

TEST_CASE_TEMPLATE("wrap gives the image inside the cell; deform maps H to F H", C,
                   GRANVOX_DIMS_SCALARS) {
    constexpr int D = C::D;
    using T = typename C::T;
    periodic<D, T> p(mat<D, T>(T(3) * test::skewed_shape<D, T>()));
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-10, 10);
    for (int k = 0; k < 20; ++k) {
        vec<D, T> r;
        for (int a = 0; a < D; ++a)
            r[a] = T(u(rng));
        const vec<D, T> w = p.wrap(r);
        const vec<D, T> s = p.inverse() * w;
        CHECK(s.minCoeff() >= T(0));
        CHECK(s.maxCoeff() < T(1));
        const vec<D, T> n = p.inverse() * (r - w); // an integer lattice shift
        CHECK((n - n.array().round().matrix()).cwiseAbs().maxCoeff() <= T(1e-12));
    }
    mat<D, T> F = mat<D, T>::Identity();
    F(0, D - 1) = T(0.2);
    const mat<D, T> h0 = p.cell();
    p.deform(F);
    CHECK(p.cell() == mat<D, T>(F * h0));
}

TEST_CASE_TEMPLATE("for_each_image lists exactly the images within the cutoff", C,
                   GRANVOX_DIMS_SCALARS) {
    constexpr int D = C::D;
    using T = typename C::T;
    const periodic<D, T> p(mat<D, T>(T(3) * test::skewed_shape<D, T>()));
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-4, 4);
    int found_many = 0; // cases with several images in range
    for (const T cutoff : {T(0.5), T(2.9), T(6.1)})
        for (int k = 0; k < 10; ++k) {
            vec<D, T> dr;
            for (int a = 0; a < D; ++a)
                dr[a] = T(u(rng));
            std::set<std::vector<int>> listed, brute;
            p.for_each_image(dr, cutoff,
                             [&](const Eigen::Matrix<int, D, 1>& n, const vec<D, T>& r) {
                                 CHECK((r - (dr + p.cell() * n.template cast<T>())).norm() <=
                                       T(1e-14) * (1 + r.norm()));
                                 CHECK(r.norm() < cutoff);
                                 listed.insert(std::vector<int>(n.data(), n.data() + D));
                             });
            Eigen::Matrix<int, D, 1> n = Eigen::Matrix<int, D, 1>::Constant(-8);
            while (true) {
                if ((dr + p.cell() * n.template cast<T>()).norm() < cutoff)
                    brute.insert(std::vector<int>(n.data(), n.data() + D));
                int a = 0;
                for (; a < D; ++a) {
                    if (++n[a] <= 8)
                        break;
                    n[a] = -8;
                }
                if (a == D)
                    break;
            }
            CHECK(listed == brute);
            found_many += brute.size() > 1;
        }
    CHECK(found_many >= 10); // the large cutoffs reach several images
}
