/// @file error.hpp  The exceptions granvox's readers and writers throw: input_error for bad input
/// or a failed read, output_error for a failed write, both an io_error naming the file. A message
/// that names a parameter writes it in braces, as parameter_error does ("but {dim} 3 was asked
/// for"): what() spells it as Python does, spelled(cli_option) as the command line does.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

#include "granvox/core/parameter_error.hpp"

namespace granvox::io {

/// A failed read or write of a file: what() names the file and the place in it.
///
/// Invariant: what() is "<source>:<line>: <message>" when a line is known, "<source>: <where>:
/// <message>" when a record or field is known, else "<source>: <message>". source() and line()
/// repeat the parts (line() is 0 when no line applies). The CLI maps this type to exit code 2.
/// Parameters named in the message (in braces) are spelled as Python's keyword arguments in
/// what(); spelled() spells them otherwise (the source and place are never spelled).
class io_error : public std::runtime_error {
  public:
    /// An error about the whole of `source` ("<source>: <message>").
    io_error(std::string_view source, std::string_view message)
        : std::runtime_error(compose(source, {}, 0, message, python_name)), source_(source),
          message_(message) {}

    /// An error on 1-based line `line` of `source` ("<source>:<line>: <message>").
    io_error(std::string_view source, std::size_t line, std::string_view message)
        : std::runtime_error(compose(source, {}, line, message, python_name)), source_(source),
          line_(line), message_(message) {}

    /// An error at a named place of `source`, e.g. a record or a field ("<source>: <where>:
    /// <message>").
    io_error(std::string_view source, std::string_view where, std::string_view message)
        : std::runtime_error(compose(source, where, 0, message, python_name)), source_(source),
          where_(where), message_(message) {}

    /// what() with the parameters of the message spelled by spell(name).
    template <class Spell>
    [[nodiscard]] std::string spelled(Spell&& spell) const {
        return compose(source_, where_, line_, message_, spell);
    }

    /// The file (or stream name) the error is about.
    [[nodiscard]] const std::string& source() const noexcept { return source_; }

    /// The 1-based line the error is on, or 0 when the error is not about one line.
    [[nodiscard]] std::size_t line() const noexcept { return line_; }

  private:
    template <class Spell>
    static std::string compose(std::string_view source, std::string_view where, std::size_t line,
                               std::string_view message, Spell&& spell) {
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
        text += detail::spell_parameters(message, spell);
        return text;
    }

    std::string source_, where_;
    std::size_t line_ = 0;
    std::string message_;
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
