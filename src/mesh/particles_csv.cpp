// Particle CSV reader (see particles_csv.hpp).
#include "mesh/particles_csv.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <string_view>

#include "runtime/errors.hpp"
#include "runtime/input_file.hpp"

namespace arfluid::mesh {

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

// Splits a line at commas into `fields` (views into `line`).
void split(std::string_view line, std::vector<std::string_view>& fields) {
  fields.clear();
  for (;;) {
    const size_t comma = line.find(',');
    fields.push_back(trim(line.substr(0, comma)));
    if (comma == std::string_view::npos) return;
    line.remove_prefix(comma + 1);
  }
}

// v from the whole of s, which must be one number and nothing else.
bool parse_number(std::string_view s, double& v) {
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return !s.empty() && ec == std::errc() && ptr == s.data() + s.size();
}

}  // namespace

std::vector<Eigen::Vector3f> read_particles_csv(const std::string& path) {
  check_input_file(path, "particles CSV");
  std::ifstream f(path);
  if (!f) throw InputError(path, std::string("cannot open file: ") + std::strerror(errno));
  auto fail = [&](size_t line, const std::string& fault) {
    throw InputError(path, "line " + std::to_string(line) + ": " + fault);
  };

  std::string line;
  std::vector<std::string_view> fields;
  if (!std::getline(f, line) || trim(line).empty()) {
    fail(1, "no header line (expected id,x,y,z,vx,vy,vz)");
  }
  split(line, fields);
  const size_t header_fields = fields.size();
  for (size_t c = 0; c < fields.size(); ++c) {
    if (fields[c].empty()) fail(1, "header field " + std::to_string(c + 1) + " has no name");
    for (size_t k = 0; k < c; ++k) {
      if (fields[k] == fields[c]) fail(1, "column '" + std::string(fields[c]) + "' appears twice in the header");
    }
  }
  static constexpr const char* kNeeded[3] = {"x", "y", "z"};
  int column[3] = {-1, -1, -1};
  for (size_t c = 0; c < fields.size(); ++c) {
    for (int a = 0; a < 3; ++a) {
      if (fields[c] == kNeeded[a]) column[a] = static_cast<int>(c);
    }
  }
  std::string missing;
  for (int a = 0; a < 3; ++a) {
    if (column[a] < 0) missing += std::string(missing.empty() ? "" : ", ") + kNeeded[a];
  }
  if (!missing.empty()) {
    fail(1, "the header lacks column " + missing + " (expected id,x,y,z,vx,vy,vz; got '" + std::string(trim(line)) + "')");
  }
  // The other columns arfluid writes, when present, hold what they name: the
  // id a whole number that fits the solver's (32-bit unsigned), velocities finite.
  int id_column = -1;
  std::vector<int> velocity_columns;
  for (size_t c = 0; c < fields.size(); ++c) {
    if (fields[c] == "id") id_column = static_cast<int>(c);
    if (fields[c] == "vx" || fields[c] == "vy" || fields[c] == "vz") velocity_columns.push_back(static_cast<int>(c));
  }
  const std::vector<std::string> names(fields.begin(), fields.end());
  std::vector<Eigen::Vector3f> positions;
  size_t line_no = 1;
  while (std::getline(f, line)) {
    ++line_no;
    if (trim(line).empty()) continue;
    split(line, fields);
    if (fields.size() != header_fields) {
      fail(line_no, std::to_string(fields.size()) + " fields, but the header has " + std::to_string(header_fields));
    }
    Eigen::Vector3f p;
    for (int a = 0; a < 3; ++a) {
      const std::string_view s = fields[static_cast<size_t>(column[a])];
      double v = 0;
      if (!parse_number(s, v)) {
        fail(line_no, std::string("column ") + kNeeded[a] + ": '" + std::string(s.substr(0, 40)) + "' is not a number");
      }
      if (!std::isfinite(v) || !std::isfinite(static_cast<float>(v))) {
        fail(line_no, std::string("column ") + kNeeded[a] + " is " + std::string(s.substr(0, 40)) +
                          " (not a finite number, or beyond a float)");
      }
      p[a] = static_cast<float>(v);
    }
    if (id_column >= 0) {
      const std::string_view s = fields[static_cast<size_t>(id_column)];
      unsigned long long id = 0;
      const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), id);
      if (s.empty() || ec != std::errc() || ptr != s.data() + s.size() || id > 0xffffffffULL) {
        fail(line_no, "column id: '" + std::string(s.substr(0, 40)) + "' is not a whole number from 0 to 4294967295");
      }
    }
    for (const int c : velocity_columns) {
      const std::string_view s = fields[static_cast<size_t>(c)];
      double v = 0;
      if (!parse_number(s, v) || !std::isfinite(v) || !std::isfinite(static_cast<float>(v))) {
        fail(line_no, "column " + names[static_cast<size_t>(c)] + ": '" + std::string(s.substr(0, 40)) +
                          "' is not a finite number");
      }
    }
    positions.push_back(p);
  }
  if (f.bad()) throw InputError(path, std::string("read error: ") + std::strerror(errno));
  if (positions.empty()) fail(line_no, "no particle rows after the header");
  return positions;
}

}  // namespace arfluid::mesh
