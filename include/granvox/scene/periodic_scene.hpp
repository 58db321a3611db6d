/// @file periodic_scene.hpp  periodic_scene<D, Potential, T> = scene<periodic<D, T>, Potential>.
#pragma once

#include "granvox/scene/scene.hpp"
