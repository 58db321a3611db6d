/// @file ensemble.hpp  The ensemble workflow of `granvox run` and `granvox.run`: for each N and
/// seed of a run configuration (workflow/run_config.hpp) a member, a packing jammed at the lowest
/// pressure and carried through log-spaced pressures with C and its anisotropy at each
/// (measured_sweep); one HDF5 store per run.
///
/// Crash safety. Each finished member is written to its own file in `<store>.parts/`, first as
/// `<name>.partial` and then renamed (rename is atomic on POSIX file systems): a member's file is
/// complete or absent, whenever the run is killed. When every member is done the store is
/// assembled from the parts (again as a `.partial` renamed into place) and the parts are removed.
/// A resumed run keeps the members already written and computes the others; every member depends
/// on the configuration alone (seeded placement, deterministic minimisers), so a resumed run
/// stores the same numbers as an uninterrupted one, bit for bit (timings aside). A store or parts
/// of another configuration are refused and left untouched.
///
/// The steps are separate so that a front end can share them out: plan_run (what is there),
/// run_members (the members still to do, over threads, each taken from a queue), assemble_store.
/// run_ensemble does all three in one process; the CLI shares run_members' queue among MPI ranks
/// too (cli/member_queue.hpp).
#pragma once

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "granvox/core/clock.hpp"
#include "granvox/core/interrupt.hpp"
#include "granvox/core/parameter_error.hpp"
#include "granvox/io/atomic_write.hpp"
#include "granvox/workflow/jam_sweep.hpp"
#include "granvox/workflow/run_config.hpp"

namespace granvox::workflow {

namespace detail {

/// The stop flag of the run a worker thread serves (run_members), and the interrupt hook that
/// ends the worker's member at its next objective evaluation once the flag is set.
inline thread_local const std::atomic<bool>* run_stop = nullptr;

struct run_stopped : std::exception {
    const char* what() const noexcept override {
        return "stopped: the run ended (another member failed, or it was interrupted)";
    }
};

inline void stop_when_the_run_stops() {
    if (run_stop != nullptr && run_stop->load())
        throw run_stopped{};
}

} // namespace detail

/// One member of the ensemble: N grains, one seed.
struct member {
    int n = 0;
    std::uint64_t seed = 0;
    /// "N000016_seed000001": the member's group in the store and its part file's name.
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

/// Member m of configuration c, computed; a jamming or sweep step that fails is recorded in the
/// result (status, failure), not thrown.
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
        if (detail::run_stop != nullptr && detail::run_stop->load())
            throw; // the run is stopping: nothing of this member is kept
        r.failure = e.what();
        r.status = "failed";
    } catch (const std::invalid_argument& e) { // a state the library refuses (a NaN coordinate)
        r.failure = e.what();
        r.status = "failed";
    }
    return r;
}

/// "p000", "p001", ...: the group of pressure k in a member.
inline std::string pressure_group(std::size_t k) {
    char s[32];
    std::snprintf(s, sizeof s, "p%03zu", k);
    return s;
}

/// Writes member m's file (atomically): group "member" with the configuration, status and one
/// group per pressure (packing record and moduli).
template <int D>
void write_member(const std::filesystem::path& file, const run_config& c, const member& m,
                  const member_result<D>& r, io::writer who) {
    io::write_h5_atomically(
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

/// The configuration a part or store was written with ("" when it has none).
inline std::string stored_config(const std::filesystem::path& file) {
    io::h5_file f(file, io::file_mode::read_only);
    return f.has_attribute("config") ? f.attribute_string("config") : std::string();
}

/// The members of configuration c, in the store's order: by N as listed, then by seed.
inline std::vector<member> members_of(const run_config& c) {
    std::vector<member> out;
    for (const int n : c.n)
        for (int k = 0; k < c.seeds; ++k)
            out.push_back({n, c.first_seed + std::uint64_t(k)});
    return out;
}

/// The members of a run and those still to do (largest N first).
struct run_plan {
    std::vector<member> members;
    std::vector<std::size_t> todo;
    std::size_t left = 0; ///< members not done before this job (todo is shorter with max_members)
};

/// What is already there for store `out`: a finished store (returns no plan: the run is
/// complete; with resume its leftover parts are removed) or the parts of an unfinished run,
/// checked against the configuration. Throws parameter_error when there is something and
/// neither `resume` nor `force` was asked for, io::input_error for a store or part of another
/// configuration. `force` starts afresh: the parts are removed, and an existing store (it must be
/// a run's store) stays until the new one replaces it, atomically, at the end.
/// max_members >= 0 computes at most that many members now (a time-limited job).
inline std::optional<run_plan> plan_run(const run_config& c, const std::string& out, bool resume,
                                        long max_members, bool force = false) {
    namespace fs = std::filesystem;
    const fs::path store(out), parts(out + ".parts");
    std::error_code ec;
    if (force) {
        if (fs::exists(store) && stored_config(store).empty())
            throw io::input_error(out, "is not the store of a run: {force} replaces run stores "
                                       "only (left untouched)");
        fs::remove_all(parts, ec);
        if (fs::exists(parts))
            throw io::output_error(parts.string(), "cannot remove the old parts ({force})");
    }
    if (fs::exists(store) && !force) {
        if (stored_config(store) != c.canonical)
            throw io::input_error(out, "is the store of another configuration (left untouched)");
        if (!resume)
            throw parameter_error(out + " exists (the run is complete); {resume} to accept it, "
                                        "{force} to run it again");
        fs::remove_all(parts, ec); // leftovers of a run killed after its store was written
        return std::nullopt;
    }
    run_plan plan;
    plan.members = members_of(c);
    const auto& members = plan.members;
    std::vector<bool> done(members.size(), false);
    if (fs::exists(parts)) {
        if (!resume)
            throw parameter_error(parts.string() +
                                  " holds an unfinished run; {resume} to continue it, {force} to "
                                  "start again");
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
    if (max_members >= 0 && std::size_t(max_members) < plan.todo.size())
        plan.todo.resize(std::size_t(max_members)); // the rest on resume
    return plan;
}

/// Computes the members plan.todo[j] of the run into `<out>.parts/`, over `threads` threads:
/// each thread calls take(finished) for the next j (empty: none left; finished says whether it
/// wrote a member since its last call) and on_written() after writing one (under the write
/// lock). The first error (an interrupt of the calling thread by its own hook, core/interrupt.hpp,
/// among them) stops every thread: the others end their member at its next objective evaluation
/// and write nothing more; it is rethrown once they have joined. Writes go through a child
/// process only when `who` says so (one thread, no MPI: io::write_h5_atomically).
template <int D, class Potential, class Take>
void run_members(const run_config& c, const run_plan& plan, const std::string& out, int threads,
                 Take&& take, const std::function<void()>& on_written, io::writer who) {
    const std::filesystem::path parts(out + ".parts");
    std::atomic<bool> stop{false};
    std::mutex write_lock;
    std::exception_ptr error;
    auto work = [&] {
        bool finished = false;
        while (!stop) {
            const std::optional<std::size_t> j = take(finished);
            if (!j)
                return;
            finished = false;
            const member& m = plan.members[plan.todo[*j]];
            try {
                const member_result<D> r = compute_member<D, Potential>(c, m);
                const std::lock_guard<std::mutex> lock(write_lock);
                if (stop) // another write failed: this process's HDF5 saw it, write no more
                    return;
                write_member<D>(parts / (m.name() + ".h5"), c, m, r, who);
                if (on_written)
                    on_written();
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
    for (int t = 1; t < threads; ++t)
        pool.emplace_back([&] {
            detail::run_stop = &stop;
            interrupt_hook = &detail::stop_when_the_run_stops;
            work();
        });
    work(); // this thread keeps its own interrupt hook (Python's Ctrl-C)
    for (auto& t : pool)
        t.join();
    if (error)
        std::rethrow_exception(error);
}

/// Writes the store `out` from the parts of every member, in member order, then removes the
/// parts; returns the number of members whose status is not "ok".
template <int D>
long assemble_store(const run_config& c, const std::vector<member>& members, const std::string& out,
                    io::writer who) {
    namespace fs = std::filesystem;
    const fs::path parts(out + ".parts");
    long failed = 0; // counted here: the store may be written by a child process
    for (const member& m : members) {
        const io::h5_file p(parts / (m.name() + ".h5"), io::file_mode::read_only);
        failed += p.open_group("member").attribute_string("status") != "ok";
    }
    io::write_h5_atomically(
        out, "run",
        [&](io::h5_file& f) {
            f.set_attribute("config", c.canonical);
            f.set_attribute("dimension", std::int64_t(D));
            f.set_attribute("n_members", std::int64_t(members.size()));
            io::h5_group g = f.create_group("members");
            for (const member& m : members) {
                const io::h5_file p(parts / (m.name() + ".h5"), io::file_mode::read_only);
                if (H5Ocopy(p.id(), "member", g.id(), m.name().c_str(), H5P_DEFAULT, H5P_DEFAULT) <
                    0)
                    throw io::output_error(g.file_name(), "cannot copy 'member' of " +
                                                              p.file_name() + " into the store");
            }
            f.set_attribute("n_failed", std::int64_t(failed));
        },
        who);
    std::error_code ec;
    fs::remove_all(parts, ec);
    return failed;
}

/// How run_ensemble runs: the store, resume, threads, and at most max_members members now (-1:
/// all).
struct ensemble_options {
    std::string out;
    bool resume = false;
    bool force = false; ///< remove an existing store and its parts, and start afresh
    int threads = 1;
    long max_members = -1;
};

/// Checks the options of a run: threads in 1 .. 1024, max_members >= -1 (-1: all), a store
/// whose directory exists and is writable (io::check_output_path: before any member runs).
inline void check_ensemble_options(const ensemble_options& o) {
    if (o.max_members < -1)
        throw parameter_error("{max_members} must be >= 0 (or -1: every member)");
    if (o.threads < 1 || o.threads > 1024)
        throw parameter_error("{threads} must be in 1 ... 1024, got " + std::to_string(o.threads));
    if (o.out.empty())
        throw parameter_error("no store: give {out} or the configuration's \"out\"");
    if (o.force && o.resume)
        throw parameter_error("{force} starts the run again and {resume} continues it: give one");
    io::check_output_path(o.out);
}

/// The whole run of configuration c in this process (the threads take members from one
/// counter): planned, computed, assembled. Returns the summary `granvox run --json` prints:
/// complete, members, computed, remaining (when max_members stopped it early), failed.
template <int D, class Potential>
nlohmann::json run_ensemble(const run_config& c, const ensemble_options& o,
                            const std::function<void()>& on_written = {}) {
    check_ensemble_options(o);
    const auto t0 = std::chrono::steady_clock::now();
    const auto plan = plan_run(c, o.out, o.resume, o.max_members, o.force);
    if (!plan)
        return {{"command", "run"}, {"out", o.out}, {"complete", true}, {"computed", 0}};
    std::atomic<std::size_t> next{0};
    const std::size_t count = plan->todo.size();
    run_members<D, Potential>(
        c, *plan, o.out, o.threads,
        [&](bool) -> std::optional<std::size_t> {
            const std::size_t j = next++;
            return j < count ? std::optional<std::size_t>(j) : std::nullopt;
        },
        on_written, io::writer::this_one);
    if (count < plan->left)
        return {{"command", "run"},
                {"out", o.out},
                {"complete", false},
                {"members", plan->members.size()},
                {"computed", count},
                {"remaining", plan->left - count},
                {"seconds", seconds_since(t0)}};
    // (the store may not fit in memory twice: written through HDF5 on disk)
    const long failed = assemble_store<D>(c, plan->members, o.out, io::writer::this_one_on_disk);
    return {{"command", "run"},
            {"out", o.out},
            {"complete", true},
            {"members", plan->members.size()},
            {"computed", count},
            {"failed", failed},
            {"threads", o.threads},
            {"ranks", 1},
            {"seconds", seconds_since(t0)}};
}

} // namespace granvox::workflow
