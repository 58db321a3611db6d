/// @file progress.hpp  Progress of long commands on stderr: one line rewritten in place on a
/// terminal (`granvox design`, `granvox run`), or plain lines now and then in a log (`run`).
#pragma once

#include <cstdio>
#include <string>

namespace granvox::cli {

/// A status line on stderr, rewritten in place ("\r"); finish() ends it with a newline.
class status_line {
  public:
    explicit status_line(bool on) : on_(on) {}
    ~status_line() { finish(); }
    status_line(const status_line&) = delete;
    status_line& operator=(const status_line&) = delete;

    bool on() const { return on_; }
    void show(const std::string& text) {
        if (!on_)
            return;
        std::fprintf(stderr, "\r%s", text.c_str());
        std::fflush(stderr);
        open_ = true;
    }
    void finish() {
        if (open_)
            std::fputc('\n', stderr);
        open_ = false;
    }

  private:
    bool on_, open_ = false;
};

} // namespace granvox::cli
