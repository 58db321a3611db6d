/// @file report.hpp  Every measure granvox reports for one elastic tensor (anisotropy, Voigt and
/// Reuss averages, smallest eigenvalue), and that report as a field table (core/fields.hpp).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "granvox/core/fields.hpp"
#include "granvox/tensor/anisotropy.hpp"

namespace granvox {

/// The measures of one tensor, of its symmetric part.
template <class T = double>
struct tensor_report {
    anisotropy_measures<T> a;
    voigt_reuss<T> vr;
    T min_eigenvalue = 0; ///< of (C + C^T)/2
};

/// The report of a Voigt matrix of dimension D (symmetrised first).
template <int D, class T = double>
tensor_report<T> analyse(const voigt_matrix<D, T>& input, convention conv) {
    const voigt_matrix<D, T> C = (input + input.transpose()) / T(2);
    const Eigen::SelfAdjointEigenSolver<voigt_matrix<D, T>> eig(C, Eigen::EigenvaluesOnly);
    return {anisotropy<D, T>(C, conv), voigt_reuss_averages<D, T>(C), eig.eigenvalues()[0]};
}

/// The same for a matrix whose size (3 x 3 or 6 x 6) gives the dimension `dim`.
inline tensor_report<double> analyse(int dim, const Eigen::MatrixXd& input, convention conv) {
    return dim == 2 ? analyse<2, double>(input, conv) : analyse<3, double>(input, conv);
}

/// The definition of A^U in dimension `dim`, as outputs name it.
inline const char* universal_index_definition(int dim) {
    return dim == 2 ? "2 G_V/G_R + K_V/K_R - 3 (2D analogue)" : "5 G_V/G_R + K_V/K_R - 6";
}

/// The report's fields, each given to `w` by name, in this order: G_DC, G_AC, B_DC, U_DC, U_AC,
/// A_G, A_G_defined, A_C, A_C_defined, A_U, A_U_defined, G_V, G_R, K_V, K_R, min_eigenvalue. `w` is
/// a field_writer (append_fields) or any writer with its number(name, v) and flag(name, b), such as
/// the Python module's, which fills one column per field for a stack of tensors.
template <class T, class Writer>
void visit_fields(const tensor_report<T>& r, Writer& w) {
    w.number("G_DC", r.a.G_DC);
    w.number("G_AC", r.a.G_AC);
    w.number("B_DC", r.a.B_DC);
    w.number("U_DC", r.a.U_DC);
    w.number("U_AC", r.a.U_AC);
    w.number("A_G", r.a.A_G);
    w.flag("A_G_defined", r.a.A_G_defined);
    w.number("A_C", r.a.A_C);
    w.flag("A_C_defined", r.a.A_C_defined);
    w.number("A_U", r.vr.A_U);
    w.flag("A_U_defined", r.vr.defined);
    w.number("G_V", r.vr.G_V);
    w.number("G_R", r.vr.G_R);
    w.number("K_V", r.vr.K_V);
    w.number("K_R", r.vr.K_R);
    w.number("min_eigenvalue", r.min_eigenvalue);
}

/// The report's fields (visit_fields), appended to `table`.
template <class T>
void append_fields(std::vector<field>& table, const tensor_report<T>& r) {
    field_writer w(table);
    visit_fields(r, w);
}

} // namespace granvox
