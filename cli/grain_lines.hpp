/// @file grain_lines.hpp  Grains given as text, one a line `x y [z] radius` (# comments), in a
/// square or cubic periodic box of side L: the input of `granvox minimize`. A header of its own
/// so that the fuzz harness (fuzz/harnesses.cpp) reads exactly what the command reads.
#pragma once

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "granvox/io/error.hpp"
#include "granvox/io/matrix_lines.hpp"

namespace granvox::cli {

/// The dimension of the lines: dim if given (2 or 3), else from the columns (3: x y r, 4:
/// x y z r); every line must have D + 1 numbers, and there must be at least 2 grains. Throws
/// io::input_error naming the line.
inline int grain_lines_dimension(const std::vector<io::number_line>& lines, const std::string& name,
                                 int dim) {
    if (lines.size() < 2)
        throw io::input_error(name,
                              "need at least 2 grains, found " + std::to_string(lines.size()));
    const std::size_t cols = lines.front().values.size();
    if (dim == 0)
        dim = cols == 3 ? 2 : cols == 4 ? 3 : 0;
    for (const auto& l : lines)
        if (l.values.size() != std::size_t(dim + 1) || dim == 0)
            throw io::input_error(
                name, l.line,
                "expected " +
                    (dim ? std::to_string(dim + 1) : std::string("3 (x y r) or 4 (x y z r)")) +
                    " numbers, found " + std::to_string(l.values.size()));
    return dim;
}

/// Positions (D N, each grain's periodic image in [-L/2, L/2)) and radii of the lines (each with
/// D + 1 numbers, as grain_lines_dimension checked). Throws io::input_error naming the line of a
/// radius that is not positive or a grain that does not fit in the box.
template <int D>
std::pair<Eigen::VectorXd, Eigen::VectorXd>
grains_from_lines(const std::vector<io::number_line>& lines, const std::string& name, double L) {
    const int n = int(lines.size());
    Eigen::VectorXd x(D * n), r(n);
    for (int k = 0; k < n; ++k) {
        const auto& v = lines[std::size_t(k)].values;
        // The periodic image in [-L/2, L/2): the same configuration, but with |x| <= L/2 the
        // spacing of doubles near the largest coordinate is half that near L, so forces resolve
        // to 1e-14 also in large boxes (2D N = 4096 has L = 74, where the spacing near 74 is
        // 1.4e-14). For a start in [0, L) the shift x - L is exact (Sterbenz).
        for (int a = 0; a < D; ++a) {
            const double c = v[std::size_t(a)];
            x[D * k + a] = c - L * std::floor(c / L + 0.5);
        }
        r[k] = v[D];
        if (!(r[k] > 0))
            throw io::input_error(name, lines[std::size_t(k)].line, "radius must be positive");
        if (2 * r[k] >= L)
            throw io::input_error(name, lines[std::size_t(k)].line,
                                  "grain diameter " + std::to_string(2 * r[k]) +
                                      " does not fit in the box of side " + std::to_string(L));
    }
    return {x, r};
}

} // namespace granvox::cli
