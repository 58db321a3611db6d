/// @file error.hpp  The exceptions granvox's readers and writers throw: input_error for bad input
/// or a failed read, output_error for a failed write, both an io_error naming the file.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

namespace granvox::io {

/// A failed read or write of a file: what() names the file and the place in it.
///
/// Invariant: what() is "<source>:<line>: <message>" when a line is known, "<source>: <where>:
/// <message>" when a record or field is known, else "<source>: <message>". source() and line()
/// repeat the parts (line() is 0 when no line applies). The CLI maps this type to exit code 2.
class io_error : public std::runtime_error {
  public:
    /// An error about the whole of `source` ("<source>: <message>").
    io_error(std::string_view source, std::string_view message)
        : std::runtime_error(compose(source, {}, 0, message)), source_(source) {}

    /// An error on 1-based line `line` of `source` ("<source>:<line>: <message>").
    io_error(std::string_view source, std::size_t line, std::string_view message)
        : std::runtime_error(compose(source, {}, line, message)), source_(source), line_(line) {}

    /// An error at a named place of `source`, e.g. a record or a field ("<source>: <where>:
    /// <message>").
    io_error(std::string_view source, std::string_view where, std::string_view message)
        : std::runtime_error(compose(source, where, 0, message)), source_(source) {}

    /// The file (or stream name) the error is about.
    [[nodiscard]] const std::string& source() const noexcept { return source_; }

    /// The 1-based line the error is on, or 0 when the error is not about one line.
    [[nodiscard]] std::size_t line() const noexcept { return line_; }

  private:
    static std::string compose(std::string_view source, std::string_view where, std::size_t line,
                               std::string_view message) {
        std::string text(source);
        if (line != 0) {
            text += ':';
            text += std::to_string(line);
        }
        text += ": ";
        if (!where.empty()) {
            text += where;
            text += ": ";
        }
        text += message;
        return text;
    }

    std::string source_;
    std::size_t line_ = 0;
};

/// Bad input, or a file that cannot be read.
class input_error : public io_error {
  public:
    using io_error::io_error;
};

/// A file that cannot be written (created, extended, flushed, closed or moved into place).
class output_error : public io_error {
  public:
    using io_error::io_error;
};

} // namespace granvox::io
