// Strict numbers for command-line options, one rule for every command.
//
// CLI11 alone accepts `nan` and `inf` for a double, wraps `-1` for an
// unsigned and clamps an integer that overflows. These validators run on the
// text as typed, before CLI11 converts it: the whole text must be one decimal
// number (no trailing junk, no NaN or infinity, not beyond the type) inside
// the option's range, or the option is refused with the text as the user
// typed it (cut short when long) and the range, e.g.
//   arfluid: --fps: 'nan' is not a number; wanted 0 < F <= 1000
#pragma once

#include <string>

#include <CLI/CLI.hpp>

namespace arfluid::app {

// A real number in [lo, hi], or (lo, hi] when `lo_open`.
CLI::Validator real_in(double lo, double hi, bool lo_open = false);
// A whole number in [lo, hi].
CLI::Validator integer_in(long long lo, long long hi);
// A file or folder name: not empty.
CLI::Validator non_empty_path();

// `text` quoted, at most 40 characters of it.
std::string as_typed(const std::string& text);

}  // namespace arfluid::app
