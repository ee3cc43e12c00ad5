#include "app/number_options.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <system_error>

namespace arfluid::app {

namespace {

std::string format(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string trimmed(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t");
  const size_t b = s.find_last_not_of(" \t");
  return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

}  // namespace

std::string as_typed(const std::string& text) {
  if (text.size() <= 40) return "'" + text + "'";
  return "'" + text.substr(0, 37) + "...' (" + std::to_string(text.size()) + " characters)";
}

CLI::Validator real_in(double lo, double hi, bool lo_open) {
  const std::string range = format(lo) + (lo_open ? " < " : " <= ") + "value <= " + format(hi);
  return CLI::Validator(
      [lo, hi, lo_open, range](std::string& input) -> std::string {
        const std::string text = trimmed(input);
        double v = 0;
        const char* begin = text.data() + (text.size() > 1 && text[0] == '+' ? 1 : 0);
        const char* end = text.data() + text.size();
        const auto [ptr, ec] = std::from_chars(begin, end, v);
        if (text.empty() || ptr != end || std::isnan(v) || (ec != std::errc() && ec != std::errc::result_out_of_range))
          return as_typed(input) + " is not a number; wanted " + range;
        if (ec == std::errc::result_out_of_range || !std::isfinite(v))
          return as_typed(input) + " is out of range; wanted " + range;
        if (v < lo || (lo_open && v == lo) || v > hi) return as_typed(input) + " is out of range; wanted " + range;
        return {};
      },
      std::string(lo_open ? "(" : "[") + format(lo) + ", " + format(hi) + "]");
}

CLI::Validator integer_in(long long lo, long long hi) {
  const std::string range = std::to_string(lo) + " <= value <= " + std::to_string(hi);
  return CLI::Validator(
      [lo, hi, range](std::string& input) -> std::string {
        const std::string text = trimmed(input);
        long long v = 0;
        const char* begin = text.data() + (text.size() > 1 && text[0] == '+' ? 1 : 0);
        const char* end = text.data() + text.size();
        const auto [ptr, ec] = std::from_chars(begin, end, v);
        if (text.empty() || ptr != end || (ec != std::errc() && ec != std::errc::result_out_of_range))
          return as_typed(input) + " is not a whole number; wanted " + range;
        if (ec == std::errc::result_out_of_range || v < lo || v > hi)
          return as_typed(input) + " is out of range; wanted " + range;
        input = std::to_string(v);  // CLI11 converts what was checked, nothing else
        return {};
      },
      "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

CLI::Validator non_empty_path() {
  return CLI::Validator(
      [](std::string& input) -> std::string { return input.empty() ? "an empty name; give a file or folder" : ""; },
      "NOT EMPTY");
}

}  // namespace arfluid::app
