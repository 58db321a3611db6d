/// @file instances.hpp  Compiled instances, an optional build mode: the heavy function templates
/// (linear response, finite strain, jamming, the minimisers, measure) for the common scenes,
/// compiled once into a library instead of in every translation unit that calls them.
///
/// granvox is header-only, and nothing changes for a program that just includes it. A program
/// built with GRANVOX_COMPILED_INSTANCES defined and linked with the instances (the CMake target
/// granvox::instances, generated and built by src/CMakeLists.txt) sees an explicit instantiation
/// declaration
/// (`extern template`) of each function below for each scene in GRANVOX_INSTANCE_SCENES, so it
/// compiles the calls but not the bodies: the same code, built once. Each heavy header ends by
/// declaring its instances with the X-macro pattern below; src/ defines them.
#pragma once

#include "granvox/scene/periodic_scene.hpp"
#include "granvox/scene/walled_scene.hpp"

// The scenes compiled: the registry's packing scenes that the CLI, the Python module and the
// examples run (model/registry.hpp; tests/io/packing.test.cpp checks that each is one; a spring
// network's scene is compiled where it is used), and the periodic scenes in long double, the
// reference scalar. Which scenes are compiled is a choice of build
// time only: a scene without instances is compiled inline in every unit that uses it.
namespace granvox::instances {

using pbc2 = periodic_scene<2, harmonic, double>;
using pbc3 = periodic_scene<3, harmonic, double>;
using pbc2_hertzian = periodic_scene<2, hertzian, double>;
using pbc3_hertzian = periodic_scene<3, hertzian, double>;
using pbc2_long = periodic_scene<2, harmonic, long double>;
using pbc3_long = periodic_scene<3, harmonic, long double>;
using fix2 = fixed_scene<2, harmonic, double>;
using fix3 = fixed_scene<3, harmonic, double>;
using flex2 = flexible_scene<2, harmonic, double>;
using flex3 = flexible_scene<3, harmonic, double>;

} // namespace granvox::instances

/// X(Scene) for every scene granvox::instances compiles, by boundary and dimension, and by
/// scalar (src/CMakeLists.txt compiles linear response in one unit per scalar: Eigen's
/// factorisations and eigensolvers are instantiated per scalar, so scenes of one scalar share
/// them; the other groups in units by dimension).
#define GRANVOX_INSTANCE_PBC_SCENES_2D(X)                                                          \
    X(::granvox::instances::pbc2)                                                                  \
    X(::granvox::instances::pbc2_hertzian) X(::granvox::instances::pbc2_long)
#define GRANVOX_INSTANCE_PBC_SCENES_3D(X)                                                          \
    X(::granvox::instances::pbc3)                                                                  \
    X(::granvox::instances::pbc3_hertzian) X(::granvox::instances::pbc3_long)
#define GRANVOX_INSTANCE_WALL_SCENES_2D(X)                                                         \
    X(::granvox::instances::fix2) X(::granvox::instances::flex2)
#define GRANVOX_INSTANCE_WALL_SCENES_3D(X)                                                         \
    X(::granvox::instances::fix3) X(::granvox::instances::flex3)
#define GRANVOX_INSTANCE_SCENES_2D(X)                                                              \
    GRANVOX_INSTANCE_PBC_SCENES_2D(X) GRANVOX_INSTANCE_WALL_SCENES_2D(X)
#define GRANVOX_INSTANCE_SCENES_3D(X)                                                              \
    GRANVOX_INSTANCE_PBC_SCENES_3D(X) GRANVOX_INSTANCE_WALL_SCENES_3D(X)
#define GRANVOX_INSTANCE_SCENES(X) GRANVOX_INSTANCE_SCENES_2D(X) GRANVOX_INSTANCE_SCENES_3D(X)
#define GRANVOX_INSTANCE_SCENES_DOUBLE(X)                                                          \
    X(::granvox::instances::pbc2)                                                                  \
    X(::granvox::instances::pbc2_hertzian)                                                         \
    X(::granvox::instances::pbc3)                                                                  \
    X(::granvox::instances::pbc3_hertzian)                                                         \
    GRANVOX_INSTANCE_WALL_SCENES_2D(X) GRANVOX_INSTANCE_WALL_SCENES_3D(X)
#define GRANVOX_INSTANCE_SCENES_LONG_DOUBLE(X)                                                     \
    X(::granvox::instances::pbc2_long) X(::granvox::instances::pbc3_long)

// Each heavy header H defines GRANVOX_<H>_INSTANCES(S): its function templates instantiated
// for scene S, each written `GRANVOX_INSTANTIATE <signature>;`. It then ends with
//
//   #if defined(GRANVOX_COMPILED_INSTANCES) && !defined(GRANVOX_INSTANTIATE)
//   #define GRANVOX_INSTANTIATE extern template
//   GRANVOX_INSTANCE_SCENES(GRANVOX_<H>_INSTANCES)
//   #undef GRANVOX_INSTANTIATE
//   #endif
//
// and src/CMakeLists.txt's generated units define GRANVOX_INSTANTIATE as `template` to compile the
// same list.
