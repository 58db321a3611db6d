/// @file hessian_sink.hpp  Where a term's add_hessian writes d2U/dx dx: anything with
/// emplace_back(row, column, value) that adds the entry. Sparse assembly passes a
/// std::vector<Eigen::Triplet<T>> (duplicates summed by setFromTriplets); a small scene (one voxel
/// of a condensed tessellation, packing/condensed_tessellation.hpp) adds straight into a dense
/// matrix, dense_hessian_sink, which skips the triplets' sort (3D voxel of 12 grains with free
/// vertices: the assembly is most of the sparse route's time, docs/BENCHMARKS.md).
#pragma once

#include <Eigen/Core>

namespace granvox {

/// Adds each entry into a dense matrix.
template <class T>
struct dense_hessian_sink {
    Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>& m;
    void emplace_back(Eigen::Index row, Eigen::Index col, T value) { m(row, col) += value; }
};

} // namespace granvox
