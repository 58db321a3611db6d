/// @file cmd_run.cpp  `granvox run [CONFIG]`: an ensemble described by one JSON configuration
/// (docs/FORMAT.md, "Run configuration"): for each N and seed (a member) a packing jammed at the
/// lowest pressure and compressed through log-spaced pressures, with C and its anisotropy at each;
/// one HDF5 store per run.
///
/// Crash safety. Each finished member is written to its own file in `<store>.parts/`, first as
/// `<name>.partial` and then renamed (rename is atomic on POSIX file systems): a member's file is
/// complete or absent, whenever the run is killed. When every member is done the store is
/// assembled from the parts (again as a `.partial` renamed into place) and the parts are removed.
/// `--resume` keeps the members already written and computes the others; every member depends on
/// the configuration alone (seeded placement, deterministic minimisers), so a resumed run stores
/// the same numbers as an uninterrupted one, bit for bit (timings aside). A store or parts of
/// another configuration are refused (exit 2) and left untouched.
///
/// Threads (`--threads K`) and MPI ranks (`mpirun -np K granvox run`): members are handed out
/// one at a time (dynamic balancing: sizes differ by 100x; member_queue.hpp); each is computed by
/// one thread and written under a lock (the HDF5 library is not thread-safe), each rank writing
/// its own parts, so the results do not depend on the threads or ranks.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

#include "granvox/io/crystal_db.hpp"
#include "member_queue.hpp"
#include "progress.hpp"
#include "run_config.hpp"
#include "sweep_common.hpp"

namespace granvox::cli {

namespace {

namespace fs = std::filesystem;

/// One member of the ensemble: N grains, one seed.
struct member {
    int n = 0;
    std::uint64_t seed = 0;
    std::string name() const {
        char s[64];
        std::snprintf(s, sizeof s, "N%06d_seed%06llu", n, static_cast<unsigned long long>(seed));
        return s;
    }
};

/// What one member produced: a packing and its moduli at each pressure, or why it failed.
template <int D>
struct member_result {
    std::vector<sweep_entry<D>> entries;
    std::string failure;       ///< empty when every pressure was reached
    std::string status = "ok"; ///< "ok", "stalled" (a minimisation made no progress), "failed"
};

template <int D, class Potential>
member_result<D> compute_member(const run_config& c, const member& m) {
    jam_setup o = c.setup;
    o.n = m.n;
    o.seed = m.seed;
    o.pressure = c.pmin;
    member_result<D> r;
    try {
        measured_sweep<D, Potential>(o, c.pressures, c.pmax, c.mod,
                                     [&](sweep_entry<D> e) { r.entries.push_back(std::move(e)); });
    } catch (const jamming_failure& e) { // a jamming or sweep step failed: recorded as such
        r.failure = e.what();
        r.status = e.status == minimize::status::stalled ? "stalled" : "failed";
    } catch (const std::runtime_error& e) {
        r.failure = e.what();
        r.status = "failed";
    }
    return r;
}

std::string pressure_group(std::size_t k) {
    char s[32];
    std::snprintf(s, sizeof s, "p%03zu", k);
    return s;
}

/// Writes member m's file (atomically): group "member" with the configuration, status and one
/// group per pressure (packing record and moduli).
template <int D>
void write_member(const fs::path& file, const run_config& c, const member& m,
                  const member_result<D>& r, writer who) {
    write_h5_atomically(
        file.string(), "run",
        [&](io::h5_file& f) {
            f.set_attribute("config", c.canonical);
            io::h5_group g = f.create_group("member");
            g.set_attribute("n_grains", std::int64_t(m.n));
            g.set_attribute("seed", std::int64_t(m.seed));
            g.set_attribute("status", r.status);
            g.set_attribute("diagnosis", r.failure);
            g.set_attribute("n_pressures", std::int64_t(r.entries.size()));
            for (std::size_t k = 0; k < r.entries.size(); ++k)
                write_sweep_entry<D>(f, "member/" + pressure_group(k), r.entries[k]);
        },
        who);
}

/// Copies object `name` of `from`, with everything in it, to `as` in `to` (H5Ocopy).
void copy_object(const io::h5_group& from, const std::string& name, io::h5_group& to,
                 const std::string& as) {
    if (H5Ocopy(from.id(), name.c_str(), to.id(), as.c_str(), H5P_DEFAULT, H5P_DEFAULT) < 0)
        throw io::output_error(to.file_name(), "cannot copy '" + name + "' of " + from.file_name() +
                                                   " into the store");
}

/// The configuration a part or store was written with ("" when it has none).
std::string stored_config(const fs::path& file) {
    io::h5_file f(file, io::file_mode::read_only);
    return f.has_attribute("config") ? f.attribute_string("config") : std::string();
}

struct run_options {
    std::string config_file, out;
    bool resume = false, json = false;
    int threads = 1;
    long max_members = -1; ///< compute at most this many members now (-1: all)
};

/// The members of a run and those still to do (largest N first), as rank 0 found them.
struct run_plan {
    std::vector<member> members;
    std::vector<std::size_t> todo;
    std::size_t left = 0; ///< members not done before this job (todo is shorter with --max-members)
};

/// Step 1, on rank 0: what is already there, a finished store (returns no plan: the run is
/// complete) or the parts of an unfinished run, checked against the configuration.
std::optional<run_plan> plan_run(const run_config& c, const run_options& ro,
                                 const std::string& out) {
    const fs::path store(out), parts(out + ".parts");
    std::error_code ec;
    if (fs::exists(store)) {
        if (stored_config(store) != c.canonical)
            throw io::input_error(out, "is the store of another configuration (left untouched)");
        if (!ro.resume)
            throw usage_error(out + " exists (the run is complete); --resume to accept it");
        fs::remove_all(parts, ec); // leftovers of a run killed after its store was written
        if (ro.json)
            print_json({{"command", "run"}, {"out", out}, {"complete", true}, {"computed", 0}});
        else
            std::printf("# granvox run: %s is complete\n", out.c_str());
        return std::nullopt;
    }
    run_plan plan;
    auto& members = plan.members;
    for (const int n : c.n)
        for (int k = 0; k < c.seeds; ++k)
            members.push_back({n, c.first_seed + std::uint64_t(k)});
    std::vector<bool> done(members.size(), false);
    if (fs::exists(parts)) {
        if (!ro.resume)
            throw usage_error(parts.string() + " holds an unfinished run; --resume to continue it");
        for (std::size_t k = 0; k < members.size(); ++k) {
            const fs::path part = parts / (members[k].name() + ".h5");
            if (fs::exists(part)) {
                if (stored_config(part) != c.canonical)
                    throw io::input_error(part.string(), "belongs to a run of another "
                                                         "configuration (left untouched)");
                done[k] = true;
            }
        }
        for (const auto& e : fs::directory_iterator(parts)) // files of killed writes
            if (e.path().extension() == ".partial")
                fs::remove(e.path(), ec);
    } else {
        fs::create_directories(parts, ec);
        if (ec)
            throw io::output_error(parts.string(), "cannot create: " + ec.message());
    }
    for (std::size_t k = 0; k < members.size(); ++k)
        if (!done[k])
            plan.todo.push_back(k);
    // Largest members first (a member's cost grows faster than N): the workers then finish
    // together, with the small ones filling the gaps at the end.
    std::stable_sort(plan.todo.begin(), plan.todo.end(),
                     [&](std::size_t a, std::size_t b) { return members[a].n > members[b].n; });
    plan.left = plan.todo.size();
    if (ro.max_members >= 0 && std::size_t(ro.max_members) < plan.todo.size())
        plan.todo.resize(std::size_t(ro.max_members)); // a time-limited job: the rest on --resume
    return plan;
}

template <int D, class Potential>
int run_ensemble(const run_config& c, const run_options& ro, const std::string& out,
                 const mpi_session& mpi) {
    const auto t0 = std::chrono::steady_clock::now();
    const fs::path parts(out + ".parts");
    std::error_code ec;
    // 1. Rank 0 finds what is there and tells the others: go on (-1) or the exit code.
    std::optional<run_plan> planned;
    if (mpi.rank() == 0) {
        try {
            planned = plan_run(c, ro, out);
        } catch (const io::io_error&) {
            mpi.broadcast(long(exit_bad_input));
            throw;
        } catch (const usage_error&) {
            mpi.broadcast(long(exit_bad_input));
            throw;
        } catch (...) {
            mpi.broadcast(long(exit_failure));
            throw;
        }
        mpi.broadcast(planned ? -1L : long(exit_ok));
        if (!planned)
            return exit_ok;
    } else {
        const long code = mpi.broadcast(-1L);
        if (code >= 0)
            return int(code); // rank 0 reported it
        planned.emplace();
        for (const int n : c.n)
            for (int k = 0; k < c.seeds; ++k)
                planned->members.push_back({n, c.first_seed + std::uint64_t(k)});
    }
    run_plan& plan = *planned;
    {
        std::vector<long> todo(plan.todo.begin(), plan.todo.end());
        todo = mpi.broadcast(std::move(todo));
        plan.todo.assign(todo.begin(), todo.end());
    }
    const auto& members = plan.members;
    const auto& todo = plan.todo;
    if (!ro.json && mpi.rank() == 0)
        std::printf("# granvox run: %dD %s, %zu members (%zu done before), %d pressures each, "
                    "%d thread(s)%s, store %s\n",
                    D, c.setup.b.kind_name.c_str(), members.size(), members.size() - plan.left,
                    c.pressures, ro.threads,
                    mpi.parallel() ? (" x " + std::to_string(mpi.size()) + " ranks").c_str() : "",
                    out.c_str());
    std::fflush(stdout);

    // 2. The members still to do, handed out one at a time to the threads of every rank.
    progress bar("granvox run", "members", members.size(), members.size() - plan.left,
                 ro.json || mpi.rank() != 0);
    // Writes in a child process only where no other thread runs (write_h5_atomically).
    const writer who = ro.threads == 1 && !mpi.parallel() ? writer::child : writer::this_one;
    std::atomic<bool> stop{false};
    std::mutex write_lock;
    std::exception_ptr error;
    {
        member_queue queue(mpi, todo.size(), ro.threads, [&] {
            const std::lock_guard<std::mutex> lock(write_lock);
            bar.step();
        });
        auto work = [&] {
            bool finished = false;
            while (!stop) {
                const auto j = queue.take(finished);
                if (!j)
                    return;
                finished = false;
                const member& m = members[todo[*j]];
                try {
                    const member_result<D> r = compute_member<D, Potential>(c, m);
                    const std::lock_guard<std::mutex> lock(write_lock);
                    if (stop) // another write failed: this process's HDF5 saw it, write no more
                        return;
                    write_member<D>(parts / (m.name() + ".h5"), c, m, r, who);
                    if (mpi.rank() == 0)
                        bar.step();
                    finished = true;
                } catch (...) {
                    const std::lock_guard<std::mutex> lock(write_lock);
                    if (!error)
                        error = std::current_exception();
                    stop = true;
                }
            }
        };
        std::vector<std::thread> pool;
        for (int t = 1; t < ro.threads; ++t)
            pool.emplace_back(work);
        work();
        for (auto& t : pool)
            t.join();
        if (error && mpi.parallel()) { // the other ranks cannot finish the run: end them all
            try {
                std::rethrow_exception(error);
            } catch (const std::exception& e) {
                std::fprintf(stderr, "granvox run (rank %d): %s\n", mpi.rank(), e.what());
            }
            mpi.abort(exit_failure);
        }
    } // rank 0: every other rank has been told "none left", after writing its last member
    if (error)
        std::rethrow_exception(error);
    if (mpi.rank() != 0)
        return exit_ok;
    if (todo.size() < plan.left) {
        const std::size_t remaining = plan.left - todo.size();
        if (ro.json)
            print_json({{"command", "run"},
                        {"out", out},
                        {"complete", false},
                        {"members", members.size()},
                        {"computed", todo.size()},
                        {"remaining", remaining},
                        {"seconds", seconds_since(t0)}});
        else
            std::printf("# %zu members computed, %zu remaining: granvox run ... --resume "
                        "continues\n",
                        todo.size(), remaining);
        return exit_ok;
    }

    // 3. The store, from the parts, in member order; then the parts go.
    long failed_total = 0; // counted here: the store is written by a child process
    for (const member& m : members) {
        const io::h5_file p(parts / (m.name() + ".h5"), io::file_mode::read_only);
        failed_total += p.open_group("member").attribute_string("status") != "ok";
    }
    write_h5_atomically(
        out, "run",
        [&](io::h5_file& f) {
            f.set_attribute("config", c.canonical);
            f.set_attribute("dimension", std::int64_t(D));
            f.set_attribute("n_members", std::int64_t(members.size()));
            io::h5_group g = f.create_group("members");
            for (const member& m : members) {
                const io::h5_file p(parts / (m.name() + ".h5"), io::file_mode::read_only);
                copy_object(p, "member", g, m.name());
            }
            f.set_attribute("n_failed", std::int64_t(failed_total));
        },
        mpi.parallel() ? writer::this_one : writer::child); // Open MPI runs threads of its own
    fs::remove_all(parts, ec);
    const double secs = seconds_since(t0);
    if (ro.json)
        print_json({{"command", "run"},
                    {"out", out},
                    {"complete", true},
                    {"members", members.size()},
                    {"computed", todo.size()},
                    {"failed", failed_total},
                    {"threads", ro.threads},
                    {"ranks", mpi.size()},
                    {"seconds", secs}});
    else
        std::printf("# %zu members (%zu computed now, %ld failed) in %s, %.3f s\n", members.size(),
                    todo.size(), failed_total, out.c_str(), secs);
    return exit_ok;
}

} // namespace

int run_run(std::span<char*> args) {
    return guarded("run", [&] {
        run_options ro;
        po::options_description opts("options");
        opts.add_options()("help,h", "this text")("json", "summary as JSON on stdout, no progress")(
            "config", po::value(&ro.config_file),
            "configuration file (JSON, docs/FORMAT.md); without it the embedded default")(
            "out", po::value(&ro.out), "the store (HDF5); default: the configuration's \"out\"")(
            "resume", "continue an interrupted run (keep its finished members)")(
            "threads", po::value(&ro.threads)->default_value(1), "threads over members")(
            "max-members", po::value(&ro.max_members),
            "compute at most K members now and stop (a time-limited job); --resume continues")(
            "print-default", "print the embedded default configuration and exit");
        po::positional_options_description pos;
        pos.add("config", 1);
        po::variables_map vm;
        if (!parse_options(args, opts, pos, vm,
                           "granvox run [CONFIG.json] [--out STORE.h5] [--resume] [--threads K] "
                           "[--json]"))
            return exit_ok;
        if (vm.count("print-default")) {
            std::printf("%s\n", default_config);
            return exit_ok;
        }
        ro.resume = vm.count("resume") > 0;
        ro.json = vm.count("json") > 0;
        if (vm.count("max-members") && ro.max_members < 0)
            throw usage_error("--max-members must be >= 0");
        if (ro.threads < 1 || ro.threads > 1024)
            throw usage_error("--threads must be in 1 ... 1024, got " + std::to_string(ro.threads));
        std::string text = default_config, source = "the default configuration";
        if (!ro.config_file.empty()) {
            // The reader of the crystal database: missing file, directory and read errors named.
            text = io::detail::read_binary_file(ro.config_file);
            source = ro.config_file;
        }
        const run_config c = parse_config(text, source);
        const std::string out = !ro.out.empty() ? ro.out : c.out;
        if (out.empty())
            throw usage_error("no store: give --out or the configuration's \"out\"");
        const mpi_session mpi; // mpirun -np K: the ranks share the members (member_queue.hpp)
        return with_dimension_and_potential(
            c.setup, [&]<int D, class P>() { return run_ensemble<D, P>(c, ro, out, mpi); });
    });
}

} // namespace granvox::cli
