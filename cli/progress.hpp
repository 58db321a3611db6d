/// @file progress.hpp  Progress of long commands on stderr: one line rewritten in place on a
/// terminal, plain lines now and then in a log, nothing in --json mode. `granvox run` counts
/// members, `granvox sweep` and `granvox jam --sweep` pressures, and both show the minimisation
/// under way; `granvox design` uses the status line alone.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include <sys/ioctl.h>
#include <unistd.h>

#include "granvox/core/clock.hpp"

namespace granvox::cli {

/// A status line on stderr, rewritten in place ("\r"); finish() ends it with a newline.
class status_line {
  public:
    explicit status_line(bool on) : on_(on) {}
    ~status_line() { finish(); }
    status_line(const status_line&) = delete;
    status_line& operator=(const status_line&) = delete;

    bool on() const { return on_; }
    void show(std::string text) {
        if (!on_)
            return;
        // One row of the terminal (a wrapped line would leave its first rows behind at every
        // redraw), padded over the end of a longer line shown before.
        winsize w{};
        const std::size_t columns =
            ::ioctl(2, TIOCGWINSZ, &w) == 0 && w.ws_col > 1 ? std::size_t(w.ws_col) : 80;
        if (text.size() > columns - 1)
            text.resize(columns - 1);
        std::fprintf(stderr, "\r%s%s", text.c_str(),
                     std::string(text.size() < shown_ ? shown_ - text.size() : 0, ' ').c_str());
        std::fflush(stderr);
        shown_ = text.size();
        open_ = true;
    }
    void finish() {
        if (open_)
            std::fputc('\n', stderr);
        open_ = false;
        shown_ = 0;
    }
    /// Erases the line, so that output on stdout (the same terminal) starts on a clean line.
    void clear() {
        if (open_)
            std::fprintf(stderr, "\r%s\r", std::string(shown_, ' ').c_str());
        std::fflush(stderr);
        open_ = false;
        shown_ = 0;
    }

  private:
    bool on_, open_ = false;
    std::size_t shown_ = 0;
};

/// Progress over `total` items of `unit` ("members", "pressures"), `done` of them before this
/// process: on a terminal a live bar with rate and time left, followed by the latest detail
/// (the minimisation under way); in a log a plain line "who: k/total unit, rate, time left" at
/// every tenth of the items (or after a minute), and the detail at most once a minute; nothing
/// when quiet. With total 0 there is no bar: the detail alone, with the time so far.
///
/// The time left: until the first item is done there is no estimate ("time left after the
/// first"); then the time so far scaled by the cost still to come over the cost done, each
/// item's cost from a model (set_costs: a member of N grains costs N^1.5) whose scale the items
/// done so far measure, or one per item without a model.
class progress {
  public:
    progress(std::string who, std::string unit, std::size_t total, std::size_t done, bool quiet)
        : who_(std::move(who)), unit_(std::move(unit)), total_(total), done_(done), first_(done),
          quiet_(quiet), line_(!quiet && isatty(2) == 1), t0_(std::chrono::steady_clock::now()),
          last_(t0_), shown_(t0_ - std::chrono::seconds(1)) {}

    /// The model cost of each item this process will do, in the order they finish (roughly: the
    /// order they are taken).
    void set_costs(std::vector<double> costs) { costs_ = std::move(costs); }

    /// One item done.
    void step() {
        if (total_ == 0 || done_ == total_) // no bar, or every item counted
            return;
        ++done_;
        if (quiet_)
            return;
        if (line_.on()) {
            show(true);
            if (done_ == total_)
                line_.finish();
        } else if (done_ == total_ || seconds_since(last_) > 60 ||
                   (done_ * 10) / total_ != ((done_ - 1) * 10) / total_) {
            std::fprintf(stderr, "%s: %s\n", who_.c_str(), counts().c_str());
            last_ = std::chrono::steady_clock::now();
        }
    }

    /// The state of the item under way, shown after the bar (at most ten times a second).
    void detail(const std::string& text) {
        if (quiet_)
            return;
        detail_ = text;
        if (line_.on()) {
            if (seconds_since(shown_) > 0.1)
                show(false);
        } else if (seconds_since(last_) > 60) {
            std::fprintf(stderr, "%s: %s%s\n", who_.c_str(),
                         total_ > 0 ? (counts() + " | ").c_str() : "", detail_.c_str());
            last_ = std::chrono::steady_clock::now();
        }
    }

    /// Ends the terminal line (a failure message may follow).
    void finish() { line_.finish(); }
    /// Erases the terminal line before a line on stdout; the next step or detail redraws it.
    void clear() { line_.clear(); }

  private:
    /// "k/total unit, r unit/s, t s left" ("time left after the first" before one is done).
    std::string counts() const {
        const double secs = seconds_since(t0_);
        const std::size_t now = done_ - first_;
        char text[160];
        if (now == 0) {
            std::snprintf(text, sizeof text, "%zu/%zu %s, time left after the first", done_, total_,
                          unit_.c_str());
            return text;
        }
        const double rate = double(now) / std::max(secs, 1e-9);
        double done_cost = double(now), left_cost = double(total_ - done_);
        if (!costs_.empty()) {
            done_cost = left_cost = 0;
            for (std::size_t k = 0; k < costs_.size(); ++k)
                (k < now ? done_cost : left_cost) += costs_[k];
        }
        const double left = secs * left_cost / std::max(done_cost, 1e-300);
        std::snprintf(text, sizeof text, "%zu/%zu %s, %.3g %s/s, %.0f s left", done_, total_,
                      unit_.c_str(), rate, unit_.c_str(), left);
        return text;
    }

    void show(bool item_done) {
        std::string text;
        if (total_ > 0) {
            const int width = 30;
            const int filled = int(double(width) * double(done_) / double(total_));
            text = "[" + std::string(std::size_t(filled), '#') +
                   std::string(std::size_t(width - filled), '.') + "] " + counts();
            if (!item_done && !detail_.empty())
                text += " | " + detail_;
        } else {
            char secs[32];
            std::snprintf(secs, sizeof secs, ", %.0f s", seconds_since(t0_));
            text = who_ + ": " + detail_ + secs;
        }
        line_.show(text);
        shown_ = std::chrono::steady_clock::now();
    }

    std::string who_, unit_;
    std::size_t total_, done_, first_;
    bool quiet_;
    status_line line_;
    std::chrono::steady_clock::time_point t0_, last_, shown_;
    std::string detail_;
    std::vector<double> costs_;
};

} // namespace granvox::cli
