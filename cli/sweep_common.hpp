/// @file sweep_common.hpp  What `granvox sweep` and `granvox run` share: a jammed packing carried
/// through its pressures (jam_and_sweep) with its moduli measured at each, and that entry as an
/// HDF5 packing group with its moduli groups.
#pragma once

#include <optional>
#include <string>
#include <utility>

#include "jam_common.hpp"
#include "moduli_common.hpp"

namespace granvox::cli {

/// One packing of a sweep: its record, report and target, and its moduli by linear response
/// (always) and by finite strain (when asked).
template <int D>
struct sweep_entry {
    io::packing_record<D, double> record;
    packing_report report;
    double target = 0;
    moduli_outcome<D> linear;
    std::optional<moduli_outcome<D>> finite;

    /// What a summary shows: finite when asked, else linear.
    const moduli_outcome<D>& shown() const { return finite ? *finite : linear; }
};

/// jam_and_sweep of o through `count` pressures up to p_max, with C measured by mod (linear
/// response always, finite strain too when mod.method is finite) at every packing; calls
/// visit(entry) for each in order. Throws as jam_and_sweep when a step fails.
template <int D, class Potential, class Visit>
void measured_sweep(const jam_setup& o, int count, double p_max,
                    const elastic::measure_params<double>& mod, Visit&& visit) {
    elastic::measure_params<double> lin = mod, fin = mod;
    lin.method = elastic::method::linear;
    fin.method = elastic::method::finite;
    jam_and_sweep<D, Potential>(o, count, p_max,
                                [&](auto& s, const Eigen::VectorXd& x,
                                    io::packing_record<D, double> rec, const packing_report& rep) {
                                    sweep_entry<D> e;
                                    e.target = rec.protocol.at("target_pressure");
                                    e.record = std::move(rec);
                                    e.report = rep;
                                    e.linear = elastic::measure(s, x, lin);
                                    if (mod.method == elastic::method::finite)
                                        e.finite = elastic::measure(s, x, fin);
                                    visit(std::move(e));
                                });
}

/// Writes entry e as the packing group `path` of f, its moduli in `path`/moduli/<method>.
template <int D>
void write_sweep_entry(io::h5_file& f, const std::string& path, const sweep_entry<D>& e) {
    io::write_packing(f, path, e.record);
    io::h5_group g = f.open_group(path);
    write_moduli<D>(g, e.linear);
    if (e.finite)
        write_moduli<D>(g, *e.finite);
}

} // namespace granvox::cli
