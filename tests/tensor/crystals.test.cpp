/// @file crystals.test.cpp  Regression on the crystal database in data/: the closed forms against
/// quadrature, and the Voigt/Reuss averages and A^U against the database authors' own columns.
#include <cstdlib>
#include <filesystem>

#include <doctest/doctest.h>

#include "granvox/io/crystal_db.hpp"
#include "granvox/tensor/anisotropy.hpp"
#include "granvox/tensor/quadrature.hpp"
#include "support/configs.hpp"

using namespace granvox;
using granvox::test::close;

namespace {

std::filesystem::path source_dir() {
    const char* s = std::getenv("GRANVOX_SOURCE_DIR");
    return s && *s ? std::filesystem::path(s) : std::filesystem::path(".");
}

} // namespace

TEST_CASE("crystal database: closed forms, quadrature and the authors' Voigt/Reuss values agree") {
    const auto records = io::read_crystal_db(source_dir() / "data/crystals_2015.json.gz");
    REQUIRE(records.size() == 1181);
    const auto rule = haar_rule<3, double>();
    for (const auto& r : records) {
        CAPTURE(r.material_id);
        const voigt_matrix<3, double> C = (r.elastic_tensor + r.elastic_tensor.transpose()) / 2;
        const auto a = anisotropy<3, double>(C, convention::paper);
        const auto q = anisotropy_by_quadrature<3, double>(C, convention::paper, rule);
        CHECK(close(a.A_G, q.A_G, 1e-11));
        CHECK(close(a.A_C, q.A_C, 1e-11));
        CHECK(a.A_G > 0);
        CHECK(a.A_G < 1); // crystals are only mildly anisotropic (paper Fig. 2a)
        const auto vr = voigt_reuss_averages<3, double>(C);
        REQUIRE(vr.defined);
        // The database rounds these moduli to 1e-3 GPa, and its tensors too: over the 1181
        // records the Voigt averages differ by at most 7.3e-4 GPa, the Reuss averages (through
        // the inverse, which amplifies the tensors' rounding) by at most 6.6e-4 relative.
        CHECK(std::abs(vr.G_V - r.g_voigt) <= 1e-3);
        CHECK(std::abs(vr.K_V - r.k_voigt) <= 1e-3);
        CHECK(std::abs(vr.G_R - r.g_reuss) <= 1e-3 * std::abs(r.g_reuss));
        CHECK(std::abs(vr.K_R - r.k_reuss) <= 1e-3 * std::abs(r.k_reuss));
        CHECK(std::abs(vr.A_U - r.elastic_anisotropy) < 1e-2);
        // Our compliance is the database's compliance tensor.
        voigt_matrix<3, double> S;
        REQUIRE(compliance<3, double>(C, S));
        CHECK((S - r.compliance_tensor).norm() <= 1e-4 * r.compliance_tensor.norm());
    }
}
