/// @file packing_boundaries.hpp  The boundaries a packing of grains can have, as entries of the
/// model registry (model/registry.hpp): a periodic cell ("pbc"), fixed walls ("fix") and flexible
/// walls ("flex"), voxels or tessellations of them. Each gives its name (the records' `boundary`,
/// the CLI's --boundary, Python's boundary=), the record a file holds it as (a packing), the
/// potentials it is built for, its scene for a dimension and a potential, what it holds besides
/// the grains (walls; the cell's scale that the enthalpy protocol relaxes) and how a jamming starts
/// in it.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>

#include <Eigen/Dense>

#include "granvox/packing/jamming.hpp"
#include "granvox/packing/voxel_start.hpp"
#include "granvox/potential/names.hpp"
#include "granvox/scene/periodic_scene.hpp"
#include "granvox/scene/walled_scene.hpp"

namespace granvox::model {

/// The record of every packing boundary in a file: the attribute `model` of its group (a group
/// without one is a packing too), and the group a reader looks for.
inline constexpr std::string_view packing_record_name = "packing";

/// The voxel a walled jamming starts in: its unit-edge shape (scaled to the starting fraction),
/// the grain-wall energy's form and the FLEX plane (faces without diagonal springs).
template <int D>
struct voxel_spec {
    mat<D, double> shape = mat<D, double>::Identity();
    wall_form form = wall_form::per_triangle;
    voxel_plane plane = voxel_plane::xy;
};

/// Grains in a periodic cell, any named potential; the cell's scale is what the enthalpy
/// protocol relaxes.
struct periodic_boundary {
    static constexpr std::string_view name = "pbc";
    static constexpr std::string_view record = packing_record_name;
    static constexpr std::string_view default_group = packing_record_name;
    using potentials = named_potentials;
    static constexpr bool walled = false;
    static constexpr bool has_cell_scale = true;
    template <int D, class P>
    using scene = periodic_scene<D, P, double>;

    /// A cube of packing fraction phi with the grains placed at random (seeded).
    template <int D, class P>
    static std::pair<scene<D, P>, Eigen::VectorXd> start(const Eigen::VectorXd& radius, double phi,
                                                         const voxel_spec<D>&, std::uint64_t seed) {
        const auto box = cube_for_fraction<D, double>(radius, phi);
        Eigen::VectorXd x = random_positions<D, double>(box, int(radius.size()), seed);
        return {scene<D, P>(box, radius), std::move(x)};
    }
};

/// Grains in held walls (the paper's FIX voxels and their tessellations), harmonic.
struct fixed_boundary {
    static constexpr std::string_view name = "fix";
    static constexpr std::string_view record = packing_record_name;
    static constexpr std::string_view default_group = packing_record_name;
    using potentials = wall_potentials;
    static constexpr bool walled = true;
    static constexpr bool has_cell_scale = false;
    template <int D, class P>
    using scene = fixed_scene<D, P, double>;

    /// The voxel of v's shape at fraction phi with the grains placed at random (voxel_start).
    template <int D, class P>
    static std::pair<scene<D, P>, Eigen::VectorXd>
    start(const Eigen::VectorXd& radius, double phi, const voxel_spec<D>& v, std::uint64_t seed) {
        return voxel_start<scene<D, P>>(radius, phi, v.shape, seed, v.form);
    }
};

/// Grains in flexible walls (the paper's FLEX voxels: edge springs, bending hinges, no diagonal
/// springs on the faces of the FLEX plane), harmonic; a jamming starts with every vertex free.
struct flexible_boundary {
    static constexpr std::string_view name = "flex";
    static constexpr std::string_view record = packing_record_name;
    static constexpr std::string_view default_group = packing_record_name;
    using potentials = wall_potentials;
    static constexpr bool walled = true;
    static constexpr bool has_cell_scale = false;
    template <int D, class P>
    using scene = flexible_scene<D, P, double>;

    template <int D, class P>
    static std::pair<scene<D, P>, Eigen::VectorXd>
    start(const Eigen::VectorXd& radius, double phi, const voxel_spec<D>& v, std::uint64_t seed) {
        return voxel_start<scene<D, P>>(radius, phi, v.shape, seed, v.form, v.plane);
    }
};

} // namespace granvox::model
