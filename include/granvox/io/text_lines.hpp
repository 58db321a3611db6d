/// @file text_lines.hpp  A text file read line by line into whitespace-separated words, with the
/// numbers parsed exactly (std::from_chars) and every error naming the file and the line: what
/// the readers of other codes' text formats (io/lammps.hpp, io/extxyz.hpp) share, and the text
/// output their writers share.
#pragma once

#include <charconv>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <istream>
#include <limits>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "granvox/io/error.hpp"

namespace granvox::io {

/// The words of one line, split at spaces, tabs and carriage returns (copies: a line read by
/// text_lines does not outlive the next one).
inline std::vector<std::string> words_of(std::string_view line) {
    std::vector<std::string> out;
    std::size_t k = 0;
    while (k < line.size()) {
        while (k < line.size() && (line[k] == ' ' || line[k] == '\t' || line[k] == '\r'))
            ++k;
        const std::size_t start = k;
        while (k < line.size() && line[k] != ' ' && line[k] != '\t' && line[k] != '\r')
            ++k;
        if (k > start)
            out.emplace_back(line.substr(start, k - start));
    }
    return out;
}

/// Lines of a text stream with their 1-based numbers, and exact parsing of their numbers.
class text_lines {
  public:
    text_lines(std::istream& in, std::string name) : in_(in), name_(std::move(name)) {}

    /// The next line into `line` (false at the end of the stream), a final carriage return (a
    /// file from Windows) taken off.
    bool next(std::string& line) {
        if (!std::getline(in_, line))
            return false;
        if (!line.empty() && line.back() == '\r')
            line.pop_back();
        ++number_;
        return true;
    }
    /// The next line; throws input_error ("ends before <what>") at the end.
    std::string expect(std::string_view what) {
        std::string line;
        if (!next(line))
            throw input_error(name_, "the file ends before " + std::string(what));
        return line;
    }

    /// The number in `word` (finite: "nan" and "inf" refused), or input_error naming `what`.
    [[nodiscard]] double real(std::string_view word, std::string_view what) const {
        if (!word.empty() && word.front() == '+')
            word.remove_prefix(1);
        double v = 0;
        const auto r = std::from_chars(word.data(), word.data() + word.size(), v);
        if (r.ec != std::errc() || r.ptr != word.data() + word.size() || !(v - v == 0))
            fail(std::string(what) + " is not a finite number ('" + std::string(word) + "')");
        return v;
    }
    /// The integer in `word`, or input_error naming `what`.
    [[nodiscard]] std::int64_t integer(std::string_view word, std::string_view what) const {
        if (!word.empty() && word.front() == '+')
            word.remove_prefix(1);
        std::int64_t v = 0;
        const auto r = std::from_chars(word.data(), word.data() + word.size(), v);
        if (r.ec != std::errc() || r.ptr != word.data() + word.size())
            fail(std::string(what) + " is not an integer ('" + std::string(word) + "')");
        return v;
    }

    /// Throws input_error about the current line.
    [[noreturn]] void fail(const std::string& message) const {
        throw input_error(name_, number_, message);
    }

    [[nodiscard]] const std::string& name() const noexcept { return name_; }
    [[nodiscard]] std::size_t line_number() const noexcept { return number_; }

  private:
    std::istream& in_;
    std::string name_;
    std::size_t number_ = 0;
};

/// Frame `frame` (0-based; -1 the last) of a text file of frames: read_one(in, line) reads the
/// frame whose first line (not blank) is `line`. The frames up to the chosen one are read and
/// checked; throws input_error for a file of no frame or of fewer than asked for.
template <class ReadOne>
auto chosen_frame(text_lines& in, long frame, ReadOne&& read_one) {
    decltype(read_one(in, std::string())) kept{};
    long count = 0;
    std::string line;
    while (in.next(line)) {
        if (words_of(line).empty())
            continue; // blank lines between or after frames
        auto f = read_one(in, line);
        if (frame < 0 || count == frame)
            kept = std::move(f);
        ++count;
        if (frame >= 0 && count > frame)
            break;
    }
    if (count == 0)
        throw input_error(in.name(), "no frame");
    if (frame >= count)
        throw input_error(in.name(), "has " + std::to_string(count) + " frames, {frame} " +
                                         std::to_string(frame) + " was asked for");
    return kept;
}

/// A text file being written: 17 significant digits (doubles read back bit for bit), and a write
/// that fails (a full disk, a file size limit) an output_error. A file not closed by close() (an
/// exception on the way) is removed: nothing half written is left behind.
class text_output {
  public:
    explicit text_output(std::string path) : path_(std::move(path)), out_(path_) {
        if (!out_)
            throw output_error(path_, "cannot open for writing");
        out_ << std::setprecision(std::numeric_limits<double>::max_digits10);
    }
    text_output(const text_output&) = delete;
    text_output& operator=(const text_output&) = delete;
    ~text_output() {
        if (!closed_) {
            out_.close();
            std::remove(path_.c_str());
        }
    }
    std::ofstream& operator*() { return out_; }
    void close() {
        out_.close();
        closed_ = true;
        if (!out_) {
            std::remove(path_.c_str());
            throw output_error(path_, "write failed (a full disk or a file size limit?)");
        }
    }

  private:
    std::string path_;
    std::ofstream out_;
    bool closed_ = false;
};

} // namespace granvox::io
