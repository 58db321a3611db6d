/// @file without_cholmod.test.cpp  linear_response compiled as a program that does not link
/// granvox::cholmod sees it: GRANVOX_HAVE_CHOLMOD undefined (this file undefines it, whatever the
/// build), supernodal refused, automatic and simplicial on Eigen, the same C as the build with it.
#undef GRANVOX_HAVE_CHOLMOD

#include <doctest/doctest.h>

#include "granvox/elastic/linear_response.hpp"
#include "support/configs.hpp"
#include "support/jammed.hpp"

using namespace granvox;

TEST_CASE_TEMPLATE("without CHOLMOD: supernodal is refused, automatic is simplicial", C,
                   GRANVOX_DIMS) {
    constexpr int D = C::D;
    static_assert(!linalg::have_supernodal<double>);
    auto j = test::make_jammed<D>(64, 1e-4, 5);
    REQUIRE(j.result.converged);
    elastic::linear_response_params<double> prm;
    prm.supernodal_min_dof = 1; // automatic would take supernodal where it is built
    const auto a = elastic::linear_response(j.scene, j.x, prm);
    REQUIRE(a.ok);
    CHECK(a.factorisation == "simplicial");
    CHECK(a.factorisation_note.empty());
    CHECK(a.hessian_eigenvalues.empty()); // none by default
    prm.hessian_eigenvalues = 4;
    CHECK(elastic::linear_response(j.scene, j.x, prm).hessian_eigenvalues.size() == 4);
    prm.factorisation = linalg::factorisation::supernodal;
    CHECK_THROWS_AS(elastic::linear_response(j.scene, j.x, prm), std::invalid_argument);
}
