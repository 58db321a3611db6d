/// @file cmd_run.cpp  `granvox run [CONFIG]`: an ensemble described by one JSON configuration
/// (docs/FORMAT.md, "Run configuration"): for each N and seed (a member) a packing jammed at the
/// lowest pressure and compressed through log-spaced pressures, with C and its anisotropy at each;
/// one HDF5 store per run.
///
/// The workflow (members, crash-safe parts, resume, the store) is library code,
/// workflow/ensemble.hpp, which granvox.run calls too; here are its options, its printing and the
/// sharing of its members among MPI ranks.
///
/// Threads (`--threads K`) and MPI ranks (`mpirun -np K granvox run`): members are handed out
/// one at a time (dynamic balancing: sizes differ by 100x; member_queue.hpp); each is computed by
/// one thread and written under a lock (the HDF5 library is not thread-safe), each rank writing
/// its own parts, so the results do not depend on the threads or ranks.
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <exception>
#include <iostream>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <unistd.h>

#include "granvox/io/crystal_db.hpp"
#include "granvox/workflow/ensemble.hpp"
#include "jam_common.hpp"
#include "member_queue.hpp"
#include "progress.hpp"

namespace granvox::cli {

namespace {

using workflow::run_config;
using workflow::run_plan;

struct run_options : workflow::ensemble_options {
    std::string config_file;
    bool json = false;
};

/// What Ctrl-C (or a job's SIGTERM) prints before the run ends, written before the handler is
/// installed, and the process that prints it (not a forked writer child, which inherits it).
char resume_hint[1024];
std::size_t resume_hint_size = 0;
pid_t resume_hint_pid = 0;
/// SIGINT, SIGTERM: the hint (write(2) is async-signal-safe), then the default action.
void on_interrupt(int sig) {
    if (::getpid() == resume_hint_pid) [[maybe_unused]]
        const auto n = ::write(2, resume_hint, resume_hint_size);
    std::signal(sig, SIG_DFL);
    std::raise(sig);
}
/// Installs on_interrupt for SIGINT and SIGTERM with the hint for a run of store `out`.
void say_how_to_resume(const std::string& out, bool forced) {
    const std::string text = "\ngranvox run: interrupted; the finished members are kept in " + out +
                             ".parts: the same command with --resume" +
                             (forced ? " instead of --force" : "") + " continues\n";
    resume_hint_size = std::min(text.size(), sizeof resume_hint);
    std::copy_n(text.data(), resume_hint_size, resume_hint);
    resume_hint_pid = ::getpid();
    std::signal(SIGINT, on_interrupt);
    std::signal(SIGTERM, on_interrupt);
}

/// Rank 0's refusal of a run: the message on stderr (as guarded() words it), then the exit code
/// for every rank.
int refuse(const std::string& message, const mpi_session& mpi) {
    std::cerr << "granvox run: " << message << std::endl;
    mpi.broadcast(long(exit_bad_input));
    return exit_bad_input;
}

template <int D, class Potential>
int run_ensemble(const run_config& c, const run_options& ro, const std::string& out,
                 const mpi_session& mpi) {
    const auto t0 = std::chrono::steady_clock::now();
    // 1. Rank 0 finds what is there and tells the others: go on (-1) or the exit code.
    std::optional<run_plan> planned;
    if (mpi.rank() == 0) {
        try {
            planned = workflow::plan_run(c, out, ro.resume, ro.max_members, ro.force);
            if (!planned) {
                if (ro.json)
                    print_json(
                        {{"command", "run"}, {"out", out}, {"complete", true}, {"computed", 0}});
                else
                    std::printf("# granvox run: %s is complete\n", out.c_str());
            }
        } catch (const io::io_error& e) {
            // Said before the other ranks hear of it: once one exits non-zero, mpirun may end
            // this one before guarded() prints (tests/cli/run.test.sh, another configuration).
            return refuse(e.spelled(cli_option), mpi);
        } catch (const parameter_error& e) {
            return refuse(e.spelled(cli_option), mpi);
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
        planned->members = workflow::members_of(c);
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
    {
        // The cost model of the time left: a member of N grains costs N^1.5 (its jamming and
        // sweep; docs/BENCHMARKS.md, "Ensemble runs"), its scale learnt from the members done.
        std::vector<double> costs;
        for (const std::size_t k : todo)
            costs.push_back(std::pow(double(members[k].n), 1.5));
        bar.set_costs(std::move(costs));
    }
    // Ctrl-C: the members written so far stay; say how to continue.
    if (mpi.rank() == 0)
        say_how_to_resume(out, ro.force);
    // Writes in a child process only where no other thread runs (write_h5_atomically).
    const writer who = ro.threads == 1 && !mpi.parallel() ? writer::child : writer::this_one;
    std::mutex bar_lock;
    {
        member_queue queue(mpi, todo.size(), ro.threads, [&] {
            const std::lock_guard<std::mutex> lock(bar_lock);
            bar.step();
        });
        try {
            workflow::run_members<D, Potential>(
                c, plan, out, ro.threads, [&](bool finished) { return queue.take(finished); },
                [&] {
                    if (mpi.rank() == 0) {
                        const std::lock_guard<std::mutex> lock(bar_lock);
                        bar.step();
                    }
                },
                who);
        } catch (const std::exception& e) {
            if (mpi.parallel()) { // the other ranks cannot finish the run: end them all
                std::fprintf(stderr, "granvox run (rank %d): %s\n", mpi.rank(), e.what());
                mpi.abort(exit_failure);
            }
            throw;
        }
    } // rank 0: every other rank has been told "none left", after writing its last member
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

    // 3. The store, from the parts, in member order; then the parts go (and the hint with them).
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    const long failed_total = workflow::assemble_store<D>(
        c, members, out,
        mpi.parallel() ? writer::this_one_on_disk // Open MPI runs threads of its own; a store
                       : writer::child);          // may not fit in memory twice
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
            "config", po::value(&ro.config_file)->value_name("CONFIG.json"),
            "configuration file (JSON, docs/FORMAT.md); without it the embedded default")(
            "out", po::value(&ro.out), "the store (HDF5); default: the configuration's \"out\"")(
            "resume", "continue an interrupted run (keep its finished members)")(
            "force", "remove an existing store (and its parts) and run again")(
            "threads", po::value(&ro.threads)->default_value(1), "threads over members")(
            "max-members", po::value(&ro.max_members),
            "compute at most K members now and stop (a time-limited job); --resume continues")(
            "print-default", "print the embedded default configuration and exit");
        po::positional_options_description pos;
        pos.add("config", 1);
        po::variables_map vm;
        if (!parse_options(args, opts, pos, vm, "run"))
            return exit_ok;
        if (vm.count("print-default")) {
            std::printf("%s\n", workflow::default_config);
            return exit_ok;
        }
        ro.resume = vm.count("resume") > 0;
        ro.force = vm.count("force") > 0;
        ro.json = vm.count("json") > 0;
        if (vm.count("max-members") && ro.max_members < 0)
            throw usage_error("--max-members must be >= 0");
        std::string text = workflow::default_config, source = "the default configuration";
        if (!ro.config_file.empty()) {
            // The reader of the crystal database: missing file, directory and read errors named.
            text = io::detail::read_binary_file(ro.config_file);
            source = ro.config_file;
        }
        const run_config c = workflow::parse_config(text, source);
        if (ro.out.empty())
            ro.out = c.out;
        workflow::check_ensemble_options(ro);
        const std::string out = ro.out;
        const mpi_session mpi; // mpirun -np K: the ranks share the members (member_queue.hpp)
        return with_dimension_and_potential(
            c.setup, [&]<int D, class P>() { return run_ensemble<D, P>(c, ro, out, mpi); });
    });
}

} // namespace granvox::cli
