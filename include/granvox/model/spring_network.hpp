/// @file spring_network.hpp  The spring-network model: nodes in a periodic cell joined by
/// two-sided harmonic springs (energy/bond_term.hpp), no pair term. Its scene is
/// basic_scene<periodic, bond_term>, so the minimisers, linear response and finite strain take it
/// as they take a packing; the lattices below build the classic networks whose modulus tensors
/// have closed forms (docs/ELASTIC.md, "Spring networks"). The same model in open space that
/// holds nothing (`free_network`, boundary/unbounded.hpp) is a free body: its Hessian has the
/// D (D + 1) / 2 rigid motions as zero modes, and its modulus tensor is zero.
///
///   auto net = granvox::fcc_network<double>(3, 1.0, 1.0);    // 3^3 cubic cells, a = 1, k = 1
///   auto s = net.scene();
///   auto lr = granvox::elastic::linear_response(s, net.state());  // lr.C_energy: 2k/a, k/a, k/a
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Dense>

#include "granvox/boundary/periodic.hpp"
#include "granvox/boundary/unbounded.hpp"
#include "granvox/energy/bond_term.hpp"
#include "granvox/scene/basic_scene.hpp"

namespace granvox {

/// The scene of a spring network in Space (a periodic cell, or unbounded: a free body): D
/// coordinates a node, the bonds its only term.
template <int D, real_scalar T = double, class Space = periodic<D, T>>
requires spatial_dimension<D>
using spring_network_scene = basic_scene<Space, bond_term<D, T>>;

/// A spring network in Space: the cell (or the frame of open space), the node positions
/// (D x nodes) and the bonds.
template <int D, real_scalar T = double, class Space = periodic<D, T>>
requires spatial_dimension<D>
struct spring_network {
    Space cell;
    Eigen::Matrix<T, D, Eigen::Dynamic> nodes;
    std::vector<bond<D, T>> bonds;

    Eigen::Index size() const { return nodes.cols(); }

    /// The network's scene (nodes carry radius 0). Throws std::invalid_argument on no nodes, a
    /// non-finite position, a bond naming a node that does not exist, a bond of length zero (its
    /// direction, and so its force, undefined), an image shift in a space without images and on
    /// the bond errors of bond_term.
    spring_network_scene<D, T, Space> scene() const {
        if (nodes.cols() < 1)
            throw std::invalid_argument("a spring network needs at least one node");
        if (!nodes.allFinite())
            throw std::invalid_argument("a spring network's node positions must be finite");
        bond_term<D, T> term(bonds);
        if (term.max_index() >= nodes.cols())
            throw std::invalid_argument("a bond names node " + std::to_string(term.max_index()) +
                                        " of a network of " + std::to_string(nodes.cols()) +
                                        " nodes");
        for (std::size_t k = 0; k < bonds.size(); ++k) {
            const auto& b = bonds[k];
            vec<D, T> r = nodes.col(b.j) - nodes.col(b.i);
            if constexpr (Space::has_images)
                r += cell.cell() * b.image.template cast<T>();
            else if (!b.image.isZero())
                throw std::invalid_argument("bond " + std::to_string(k) +
                                            " has an image shift, but open space has no images");
            if (!(r.norm() > T(0)))
                throw std::invalid_argument("bond " + std::to_string(k) + " joins node " +
                                            std::to_string(b.i) + " to a point at its own place");
        }
        return spring_network_scene<D, T, Space>(
            cell, Eigen::Matrix<T, Eigen::Dynamic, 1>::Zero(nodes.cols()), std::move(term));
    }

    /// The state vector of the node positions (D per node, node order).
    Eigen::Matrix<T, Eigen::Dynamic, 1> state() const {
        return Eigen::Map<const Eigen::Matrix<T, Eigen::Dynamic, 1>>(nodes.data(), nodes.size());
    }

    /// Joins every pair of nodes, through every periodic image, whose distance lies within
    /// `rel_tol distance` of `distance`, by a spring of stiffness k and rest length its present
    /// length (an unstressed network). Each pair and image once (in a cell shorter than 2 distance
    /// one pair may be joined through several images); a node and its own image (a lattice
    /// vector of length distance) once per pair of opposite images. Returns the bonds added.
    int add_shell(T distance, T k, T rel_tol = T(1e-9)) {
        if (!(distance > T(0)) || !(k > T(0)))
            throw std::invalid_argument("a shell needs a positive distance and stiffness");
        const T lo = distance * (T(1) - rel_tol), hi = distance * (T(1) + rel_tol);
        int added = 0;
        for (Eigen::Index i = 0; i < nodes.cols(); ++i)
            for (Eigen::Index j = i; j < nodes.cols(); ++j)
                cell.geometry().for_each_image(
                    vec<D, T>(nodes.col(j) - nodes.col(i)), hi,
                    [&](const Eigen::Matrix<int, D, 1>& n, const vec<D, T>& r) {
                        if (i == j && !lexicographically_positive(n))
                            return; // n = 0, and one of each pair +n, -n
                        const T l = r.norm();
                        if (l < lo)
                            return;
                        bonds.push_back({int(i), int(j), n, l, k});
                        ++added;
                    });
        return added;
    }

  private:
    static bool lexicographically_positive(const Eigen::Matrix<int, D, 1>& n) {
        for (int a = 0; a < D; ++a)
            if (n[a] != 0)
                return n[a] > 0;
        return false;
    }
};

/// A spring network that nothing holds: a free body in open space.
template <int D, real_scalar T = double>
requires spatial_dimension<D>
using free_network = spring_network<D, T, unbounded<D, T>>;

/// The nodes of `copies`^D cells of the lattice with lattice vectors the columns of `a` and the
/// sites `basis` (fractional coordinates of one cell, D x sites), in the periodic cell
/// copies * a; no bonds yet.
template <int D, real_scalar T = double>
spring_network<D, T> lattice_network(const mat<D, T>& a,
                                     const Eigen::Matrix<T, D, Eigen::Dynamic>& basis, int copies) {
    if (copies < 1)
        throw std::invalid_argument("a lattice network needs at least one copy of its cell");
    spring_network<D, T> net{periodic<D, T>(mat<D, T>(T(copies) * a)), {}, {}};
    Eigen::Index cells = 1;
    for (int d = 0; d < D; ++d)
        cells *= copies;
    net.nodes.resize(D, cells * basis.cols());
    Eigen::Index k = 0;
    for (Eigen::Index c = 0; c < cells; ++c) {
        vec<D, T> origin;
        Eigen::Index rest = c;
        for (int d = 0; d < D; ++d, rest /= copies)
            origin[d] = T(rest % copies);
        for (Eigen::Index s = 0; s < basis.cols(); ++s)
            net.nodes.col(k++) = a * (origin + basis.col(s));
    }
    return net;
}

/// Simple cubic (3D) or square (2D) network of lattice constant a: springs k1 to the nearest
/// neighbours (distance a) and, if k2 > 0, k2 to the next-nearest (the face diagonals, a sqrt 2).
/// With k2 = 0 it is floppy: every line of nodes can slide along the others.
template <int D, real_scalar T = double>
spring_network<D, T> cubic_network(int copies, T a, T k1, T k2 = T(0)) {
    auto net = lattice_network<D, T>(mat<D, T>(a * mat<D, T>::Identity()),
                                     Eigen::Matrix<T, D, Eigen::Dynamic>::Zero(D, 1), copies);
    net.add_shell(a, k1);
    if (k2 > T(0))
        net.add_shell(a * std::sqrt(T(2)), k2);
    return net;
}

/// A free block of n^D nodes of the square (2D) or simple cubic (3D) grid of spacing a, springs
/// k1 to the nearest neighbours and k2 to the next-nearest (the face diagonals; k2 > 0 makes it
/// rigid), in open space with the frame n a I.
template <int D, real_scalar T = double>
free_network<D, T> free_cubic_network(int n, T a, T k1, T k2) {
    if (n < 2)
        throw std::invalid_argument("a free cubic network needs at least 2 nodes a side");
    free_network<D, T> net{unbounded<D, T>(mat<D, T>(T(n) * a * mat<D, T>::Identity())), {}, {}};
    Eigen::Index nodes = 1;
    for (int d = 0; d < D; ++d)
        nodes *= n;
    net.nodes.resize(D, nodes);
    for (Eigen::Index c = 0; c < nodes; ++c) {
        Eigen::Index rest = c;
        for (int d = 0; d < D; ++d, rest /= n)
            net.nodes(d, c) = a * T(rest % n);
    }
    net.add_shell(a, k1);
    if (k2 > T(0))
        net.add_shell(a * std::sqrt(T(2)), k2);
    return net;
}

/// Face-centred cubic network of cubic lattice constant a, springs k to the 12 nearest
/// neighbours (distance a / sqrt 2); copies^3 cubic cells of 4 nodes.
template <real_scalar T = double>
spring_network<3, T> fcc_network(int copies, T a, T k) {
    Eigen::Matrix<T, 3, Eigen::Dynamic> basis(3, 4);
    basis << 0, 0.5, 0.5, 0, 0, 0.5, 0, 0.5, 0, 0, 0.5, 0.5;
    auto net = lattice_network<3, T>(mat<3, T>(a * mat<3, T>::Identity()), basis, copies);
    net.add_shell(a / std::sqrt(T(2)), k);
    return net;
}

/// Triangular network (2D) of spacing a, springs k to the 6 nearest neighbours; copies^2
/// rhombic cells of lattice vectors a (1, 0) and a (1/2, sqrt 3 / 2).
template <real_scalar T = double>
spring_network<2, T> triangular_network(int copies, T a, T k) {
    mat<2, T> cell;
    cell << a, a / T(2), T(0), a * std::sqrt(T(3)) / T(2);
    auto net = lattice_network<2, T>(cell, Eigen::Matrix<T, 2, Eigen::Dynamic>::Zero(2, 1), copies);
    net.add_shell(a, k);
    return net;
}

namespace model {

/// The periodic spring network's entry in the model registry (model/registry.hpp): stored as a
/// record of its own (io/network.hpp), read from the group "network" by default.
struct spring_network_model {
    static constexpr std::string_view name = "spring_network";
    static constexpr std::string_view record = name;
    static constexpr std::string_view default_group = "network";
    template <int D>
    using scene = spring_network_scene<D>;
};

} // namespace model

} // namespace granvox
