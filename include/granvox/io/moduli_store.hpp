/// @file moduli_store.hpp  A measurement stored beside its packing: the group
/// <packing>/moduli/<method> holding the measurement's field table (docs/FORMAT.md), written into
/// a new file or into an existing one without risking it (io/atomic_write.hpp).
#pragma once

#include <string>

#include "granvox/elastic/measurement.hpp"
#include "granvox/io/atomic_write.hpp"
#include "granvox/io/fields.hpp"

namespace granvox::io {

/// Name of the group that holds the moduli of one method, relative to the packing group.
inline std::string moduli_group(elastic::method m) {
    return "moduli/" + std::string(to_string(m));
}

/// Writes the outcome into `packing`/moduli/<method> (replacing an earlier one of that method).
template <int D>
void write_moduli(io::h5_group& packing, const elastic::measurement<D, double>& r) {
    const std::string name = moduli_group(r.params.method);
    if (packing.exists(name))
        packing.remove(name);
    io::h5_group g = packing.create_group(name);
    io::write_fields(g, elastic::fields(r));
}

/// Stores the outcome r of the packing at group `path` of `file` into that file as
/// <path>/moduli/<method> (update_h5_atomically); returns the group written.
template <int D>
std::string store_moduli(const std::string& file, const std::string& path,
                         const elastic::measurement<D, double>& r) {
    update_h5_atomically(file, [&](io::h5_file& f) {
        io::h5_group g = f.open_group(path);
        write_moduli<D>(g, r);
    });
    return path + "/" + moduli_group(r.params.method);
}

} // namespace granvox::io
