/// @file packing_scene.hpp  The options of the commands that read a stored model (moduli,
/// rearrangements): --in, --path, --dim. The model they name is read by the library's dispatch
/// over the stored models (io/stored_model.hpp: packings of every boundary, spring networks).
#pragma once

#include <string>

#include "command.hpp"
#include "granvox/io/stored_model.hpp"

namespace granvox::cli {

/// The options naming a stored packing, as the commands that read one take them: --in FILE,
/// --path GROUP, --dim D (0: the file's). io::check_expected_dimension checks --dim.
inline void add_stored_packing_options(po::options_description& opts, std::string& in,
                                       std::string& path, int& dim) {
    opts.add_options()(
        "in", po::value(&in)->required(),
        "packing file written by granvox jam or sweep, or a spring network (docs/FORMAT.md)")(
        "path", po::value(&path),
        "group (default 'packing', or 'network' in a network file; a sweep entry is e.g. "
        "sweep/03)")("dim", po::value(&dim)->default_value(0),
                     "expected dimension, 2 or 3 (0: take the file's)");
}

} // namespace granvox::cli
