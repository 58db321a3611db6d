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
/// Threads (`--threads K`): members are handed out one at a time (dynamic balancing: sizes
/// differ by 100x); each is computed by one thread and written under a lock (the HDF5 library
/// is not thread-safe), so the results do not depend on K.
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
#include "progress.hpp"
#include "sweep_common.hpp"

namespace granvox::cli {

namespace {

namespace fs = std::filesystem;

/// The embedded default configuration: `granvox run` without CONFIG (the README's main job).
constexpr const char* default_config = R"({
  "dimension": 2,
  "boundary": "pbc",
  "potential": "harmonic",
  "n": [16, 32, 64],
  "seeds": {"first": 1, "count": 8},
  "pressures": {"min": 1e-6, "max": 1e-2, "count": 9},
  "protocol": "fast",
  "minimizer": {"name": "fire2", "tol": 1e-14, "dt": 0.05},
  "moduli": {"method": "linear", "definition": "stress", "convention": "paper"},
  "out": "run.h5"
})";

/// A configuration, checked: what every member is made from.
struct run_config {
    jam_setup setup;    ///< dim, potential, protocol, minimiser, boundary (n, seed: per member)
    std::vector<int> n; ///< grain numbers
    std::uint64_t first_seed = 1;
    int seeds = 1;
    double pmin = 0, pmax = 0;
    int pressures = 1;
    elastic::measure_params<double> mod;
    std::string out;       ///< store path from the file ("out"), if any
    std::string canonical; ///< the configuration with every default filled in, "out" left out
};

/// Reads the configuration fields of one JSON object, each checked, and refuses unknown ones.
class config_reader {
  public:
    config_reader(const nlohmann::json& j, std::string file, std::string prefix = "")
        : j_(j), file_(std::move(file)), prefix_(std::move(prefix)) {
        if (!j_.is_object())
            fail(prefix_.empty() ? "the configuration" : "field '" + prefix_ + "'",
                 "must be a JSON object");
    }

    [[noreturn]] void fail(const std::string& what, const std::string& why) const {
        throw io::input_error(file_, what + " " + why);
    }
    std::string field(const std::string& key) const { return "field '" + prefix_ + key + "'"; }

    const nlohmann::json* find(const std::string& key) {
        seen_.insert(key);
        const auto it = j_.find(key);
        return it == j_.end() ? nullptr : &*it;
    }
    std::string text(const std::string& key, const std::string& fallback) {
        const auto* v = find(key);
        if (!v)
            return fallback;
        if (!v->is_string())
            fail(field(key), "must be a string, got " + v->dump());
        return v->get<std::string>();
    }
    template <class E, std::size_t K>
    std::string choice(const std::string& key, const enum_names<E, K>& names,
                       const std::string& fallback) {
        const std::string s = text(key, fallback);
        try {
            names.parse(s);
        } catch (const std::invalid_argument&) {
            fail(field(key), "must be " + names.expected() + ", got '" + s + "'");
        }
        return s;
    }
    long integer(const std::string& key, long fallback, long lo, long hi) {
        const auto* v = find(key);
        if (!v)
            return fallback;
        if (!v->is_number_integer())
            fail(field(key), "must be an integer, got " + v->dump());
        const long x = v->get<long>();
        if (x < lo || x > hi)
            fail(field(key), "must be in " + std::to_string(lo) + " ... " + std::to_string(hi) +
                                 ", got " + std::to_string(x));
        return x;
    }
    double positive(const std::string& key, double fallback) {
        const auto* v = find(key);
        if (!v)
            return fallback;
        if (!v->is_number() || !std::isfinite(v->get<double>()) || !(v->get<double>() > 0))
            fail(field(key), "must be a positive finite number, got " + v->dump());
        return v->get<double>();
    }
    config_reader object(const std::string& key) {
        const auto* v = find(key);
        static const nlohmann::json empty = nlohmann::json::object();
        return config_reader(v ? *v : empty, file_, prefix_ + key + ".");
    }
    const nlohmann::json& json() const { return j_; }
    /// Refuses fields that were not asked for (misspelt names would otherwise be ignored).
    void finish() const {
        for (const auto& [key, value] : j_.items())
            if (!seen_.count(key)) {
                std::string known;
                for (const auto& k : seen_)
                    known += (known.empty() ? "" : ", ") + k;
                fail(field(key), "is not a configuration field (known here: " + known + ")");
            }
    }

  private:
    const nlohmann::json& j_;
    std::string file_, prefix_;
    std::set<std::string> seen_;
};

/// Parses and checks a configuration; io::input_error (exit 2) names the file and the field.
run_config parse_config(const std::string& text, const std::string& file) {
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
        throw io::input_error(file, std::string("invalid JSON: ") + e.what());
    }
    config_reader r(j, file);
    run_config c;
    jam_setup& o = c.setup;
    o.dim = int(r.integer("dimension", 2, 2, 3));
    o.b.kind_name = r.choice("boundary", boundary_kind_names, "pbc");
    o.b.shape_name = r.choice("shape", voxel_shape_names, "cubic");
    o.potential = r.text("potential", "harmonic");
    if (o.potential != "harmonic" && o.potential != "hertzian")
        r.fail(r.field("potential"), "must be harmonic or hertzian, got '" + o.potential + "'");
    if (o.b.kind_name != "pbc" && o.potential != "harmonic")
        r.fail(r.field("potential"),
               "must be harmonic with walls (boundary " + o.b.kind_name + ")");
    if (o.b.kind_name == "pbc" && o.b.shape_name != "cubic")
        r.fail(r.field("shape"), "describes voxels (boundary fix or flex)");
    if (o.dim == 2 && o.b.shape_name != "cubic")
        r.fail(r.field("shape"), "must be cubic in 2D");
    o.protocol = r.choice("protocol", jamming_protocol_names, "fast");
    {
        const auto* v = r.find("n");
        if (!v || !v->is_array() || v->empty())
            r.fail(r.field("n"), "must be a non-empty list of grain numbers, e.g. [16, 32]");
        for (const auto& e : *v) {
            if (!e.is_number_integer() || e.get<long>() < 2 || e.get<long>() % 2 ||
                e.get<long>() > 1'000'000)
                r.fail(r.field("n"), "must hold even integers from 2 to 10^6, got " + e.dump());
            if (std::find(c.n.begin(), c.n.end(), e.get<int>()) != c.n.end())
                r.fail(r.field("n"), "lists " + e.dump() + " twice");
            c.n.push_back(e.get<int>());
        }
    }
    {
        config_reader s = r.object("seeds");
        c.first_seed = std::uint64_t(s.integer("first", 1, 0, 1L << 62));
        c.seeds = int(s.integer("count", 1, 1, 1'000'000));
        s.finish();
    }
    {
        config_reader p = r.object("pressures");
        c.pmin = p.positive("min", 1e-7);
        c.pmax = p.positive("max", 1e-2);
        c.pressures = int(p.integer("count", 30, 1, 10'000));
        if (c.pressures > 1 && !(c.pmax > c.pmin))
            p.fail(p.field("max"), "must be above pressures.min when pressures.count > 1");
        p.finish();
    }
    {
        config_reader m = r.object("minimizer");
        o.m.name = m.choice("name", minimize::method_names, "fire2");
        o.m.choice.force_tol = m.positive("tol", 1e-14);
        o.m.choice.dt0 = m.positive("dt", 0.05);
        m.finish();
    }
    moduli_names names;
    {
        config_reader m = r.object("moduli");
        names.method = m.choice("method", elastic::method_names, "linear");
        names.definition = m.choice("definition", elastic::definition_names, "stress");
        names.convention = m.choice("convention", convention_names, "paper");
        names.scheme = m.choice("scheme", elastic::difference_names, "forward");
        c.mod.finite.gamma = m.positive("step", 1e-9);
        m.finish();
    }
    c.out = r.text("out", "");
    r.finish();
    // The shared checks of jam and sweep (they pass after the checks above; they also parse).
    o.n = c.n.front();
    check_jam_setup(o);
    finish_moduli_options(names, c.mod);
    c.mod.finite.relax = o.m.choice;
    nlohmann::json canon = {
        {"dimension", o.dim},
        {"boundary", o.b.kind_name},
        {"shape", o.b.shape_name},
        {"potential", o.potential},
        {"protocol", o.protocol},
        {"n", c.n},
        {"seeds", {{"first", c.first_seed}, {"count", c.seeds}}},
        {"pressures", {{"min", c.pmin}, {"max", c.pmax}, {"count", c.pressures}}},
        {"minimizer", {{"name", o.m.name}, {"tol", o.m.choice.force_tol}, {"dt", o.m.choice.dt0}}},
        {"moduli",
         {{"method", names.method},
          {"definition", names.definition},
          {"convention", names.convention},
          {"scheme", names.scheme},
          {"step", c.mod.finite.gamma}}}};
    c.canonical = canon.dump();
    return c;
}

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
    std::string failure; ///< empty when every pressure was reached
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
    } catch (const std::runtime_error& e) { // a jamming or sweep step failed: recorded as such
        r.failure = e.what();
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
                  const member_result<D>& r) {
    write_h5_atomically(file.string(), "run", [&](io::h5_file& f) {
        f.set_attribute("config", c.canonical);
        io::h5_group g = f.create_group("member");
        g.set_attribute("n_grains", std::int64_t(m.n));
        g.set_attribute("seed", std::int64_t(m.seed));
        g.set_attribute("status", r.failure.empty() ? "ok" : "failed");
        g.set_attribute("diagnosis", r.failure);
        g.set_attribute("n_pressures", std::int64_t(r.entries.size()));
        for (std::size_t k = 0; k < r.entries.size(); ++k)
            write_sweep_entry<D>(f, "member/" + pressure_group(k), r.entries[k]);
    });
}

/// Progress on stderr: a live bar with rate and time left on a terminal (status_line), a plain
/// line at every tenth of the members (or minute) in a log, nothing in --json mode.
class progress {
  public:
    progress(std::size_t total, std::size_t done, bool quiet)
        : total_(total), done_(done), first_(done), quiet_(quiet), line_(!quiet && isatty(2) == 1),
          t0_(std::chrono::steady_clock::now()), last_(t0_) {}
    void step() {
        ++done_;
        if (quiet_)
            return;
        const double secs = seconds_since(t0_);
        const double rate = double(done_ - first_) / std::max(secs, 1e-9);
        const double left = rate > 0 ? double(total_ - done_) / rate : 0;
        char text[160];
        if (line_.on()) {
            const int width = 30, filled = int(width * double(done_) / double(total_));
            std::snprintf(text, sizeof text, "[%s%s] %zu/%zu members  %.2f/s  %.0f s left ",
                          std::string(std::size_t(filled), '#').c_str(),
                          std::string(std::size_t(width - filled), '.').c_str(), done_, total_,
                          rate, left);
            line_.show(text);
            if (done_ == total_)
                line_.finish();
        } else if (done_ == total_ || seconds_since(last_) > 60 ||
                   (done_ * 10) / total_ != ((done_ - 1) * 10) / total_) {
            std::fprintf(stderr, "granvox run: %zu/%zu members, %.3g members/s, %.0f s left\n",
                         done_, total_, rate, left);
            last_ = std::chrono::steady_clock::now();
        }
    }

  private:
    std::size_t total_, done_, first_;
    bool quiet_;
    status_line line_;
    std::chrono::steady_clock::time_point t0_, last_;
};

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

template <int D, class Potential>
int run_ensemble(const run_config& c, const run_options& ro, const std::string& out) {
    const auto t0 = std::chrono::steady_clock::now();
    const fs::path store(out), parts(out + ".parts");
    std::error_code ec;
    // 1. What is already there: a finished store, or the parts of an unfinished run.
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
        return exit_ok;
    }
    std::vector<member> members;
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
    std::vector<std::size_t> todo;
    for (std::size_t k = 0; k < members.size(); ++k)
        if (!done[k])
            todo.push_back(k);
    // Largest members first (a member's cost grows faster than N): the threads then finish
    // together, with the small ones filling the gaps at the end.
    std::stable_sort(todo.begin(), todo.end(),
                     [&](std::size_t a, std::size_t b) { return members[a].n > members[b].n; });
    const std::size_t left = todo.size();
    if (ro.max_members >= 0 && std::size_t(ro.max_members) < todo.size())
        todo.resize(std::size_t(ro.max_members)); // a time-limited job: the rest on --resume
    if (!ro.json)
        std::printf("# granvox run: %dD %s, %zu members (%zu done before), %d pressures each, "
                    "%d thread(s), store %s\n",
                    D, c.setup.b.kind_name.c_str(), members.size(), members.size() - todo.size(),
                    c.pressures, ro.threads, out.c_str());
    std::fflush(stdout);

    // 2. The members still to do, handed out one at a time to the threads.
    progress bar(members.size(), members.size() - todo.size(), ro.json);
    std::atomic<std::size_t> next{0};
    std::atomic<bool> stop{false};
    std::mutex write_lock;
    std::exception_ptr error;
    auto work = [&] {
        while (!stop) {
            const std::size_t j = next++;
            if (j >= todo.size())
                return;
            const member& m = members[todo[j]];
            try {
                const member_result<D> r = compute_member<D, Potential>(c, m);
                const std::lock_guard<std::mutex> lock(write_lock);
                write_member<D>(parts / (m.name() + ".h5"), c, m, r);
                bar.step();
            } catch (...) {
                const std::lock_guard<std::mutex> lock(write_lock);
                if (!error)
                    error = std::current_exception();
                stop = true;
            }
        }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < std::min<int>(ro.threads, int(todo.size())); ++t)
        pool.emplace_back(work);
    work();
    for (auto& t : pool)
        t.join();
    if (error)
        std::rethrow_exception(error);
    if (todo.size() < left) {
        const std::size_t remaining = left - todo.size();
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
    long failed_total = 0;
    write_h5_atomically(out, "run", [&](io::h5_file& f) {
        f.set_attribute("config", c.canonical);
        f.set_attribute("dimension", std::int64_t(D));
        f.set_attribute("n_members", std::int64_t(members.size()));
        io::h5_group g = f.create_group("members");
        for (const member& m : members) {
            const fs::path part = parts / (m.name() + ".h5");
            io::h5_file p(part, io::file_mode::read_only);
            failed_total += p.open_group("member").attribute_string("status") != "ok";
            copy_object(p, "member", g, m.name());
        }
        f.set_attribute("n_failed", std::int64_t(failed_total));
    });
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
        return with_dimension_and_potential(
            c.setup, [&]<int D, class P>() { return run_ensemble<D, P>(c, ro, out); });
    });
}

} // namespace granvox::cli
