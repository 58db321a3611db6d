/// @file pair_potential.test.cpp  The contact laws: derivatives against finite differences,
/// values at contact, and the power law against its harmonic and Hertzian special cases.
#include <doctest/doctest.h>

#include <cmath>

#include "granvox/potential/pair_potential.hpp"
#include "support/configs.hpp"

using namespace granvox;

namespace {

/// d1 and d2 against central differences of value and d1 at overlaps from 1e-3 to 0.3.
template <class T, class P>
void check_derivatives(const P& pot) {
    CAPTURE(P::name());
    for (const T d : {T(1e-3), T(0.01), T(0.1), T(0.3)}) {
        CAPTURE(double(d));
        const T h = T(1e-5) * d;
        const T fd1 = (pot.value(d + h) - pot.value(d - h)) / (2 * h);
        const T fd2 = (pot.d1(d + h) - pot.d1(d - h)) / (2 * h);
        // central differences err by O(h^2 U''') and O(eps U / h): 1e-8 relative is ample
        CHECK(test::close(fd1, pot.d1(d), T(1e-8)));
        CHECK(test::close(fd2, pot.d2(d), T(1e-8)));
        CHECK(pot.value(d) > T(0));
        CHECK(pot.d1(d) > T(0)); // repulsive: the energy grows with the overlap
    }
    CHECK(pot.value(T(0)) == T(0));
    CHECK(pot.d1(T(0)) == T(0));
}

} // namespace

TEST_CASE_TEMPLATE("contact laws: derivatives, contact values and exponents", T, double,
                   long double) {
    check_derivatives<T>(harmonic{});
    check_derivatives<T>(harmonic{2.5});
    check_derivatives<T>(hertzian{});
    check_derivatives<T>(power_law{1.0, 2.7});
    CHECK(harmonic{}.value(T(0.1)) == T(0.1) * T(0.1) / T(2));
    CHECK(harmonic::exponent() == 2.0);
    CHECK(hertzian::exponent() == 2.5);
    CHECK(power_law{1.0, 2.7}.exponent() == 2.7);
}

TEST_CASE_TEMPLATE("the power law reduces to the harmonic and Hertzian laws", T, double,
                   long double) {
    const power_law p2{1.5, 2.0}, p52{1.5, 2.5};
    const harmonic h{1.5};
    const hertzian z{1.5};
    for (const T d : {T(1e-4), T(0.05), T(0.2)}) {
        CHECK(test::close(p2.value(d), h.value(d), T(1e-15)));
        CHECK(test::close(p2.d1(d), h.d1(d), T(1e-15)));
        CHECK(test::close(p2.d2(d), h.d2(d), T(1e-15)));
        CHECK(test::close(p52.value(d), z.value(d), T(1e-15)));
        CHECK(test::close(p52.d1(d), z.d1(d), T(1e-15)));
        CHECK(test::close(p52.d2(d), z.d2(d), T(1e-15)));
    }
}
