#include "app/out_dir.hpp"

#include <unistd.h>

#include <cctype>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "runtime/errors.hpp"

namespace arfluid::app {

namespace fs = std::filesystem;

namespace {

bool ends_with(const std::string& s, const std::string& end) {
  return s.size() >= end.size() && s.compare(s.size() - end.size(), end.size(), end) == 0;
}

// A temporary file of runtime/atomic_file.cpp: ".NAME.PID.N.tmp" or ".NAME.PID.N.tmp.EXT".
bool temp_name(const std::string& name) {
  return name.size() > 5 && name[0] == '.' && (ends_with(name, ".tmp") || name.find(".tmp.") != std::string::npos);
}

}  // namespace

bool numbered_name(const std::string& name, const char* prefix, const char* suffix) {
  const size_t p = std::strlen(prefix), s = std::strlen(suffix);
  if (name.size() < p + s + 6 || name.compare(0, p, prefix) != 0 || !ends_with(name, suffix)) return false;
  for (size_t i = p; i < name.size() - s; ++i) {
    if (!std::isdigit(static_cast<unsigned char>(name[i]))) return false;
  }
  return true;
}

int prepare_out_dir(const std::string& dir, bool overwrite, const std::function<bool(const std::string&)>& owns,
                    const std::string& option) {
  if (dir.empty()) throw InputError(option, "an empty name; give a folder");
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(dir, ec);
  if (fs::exists(st) && !fs::is_directory(fs::status(dir, ec)))
    throw InputError(dir, option + " exists and is not a directory");
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir, "cannot create the " + option + " directory (" + ec.message() + ")");
  if (::access(dir.c_str(), W_OK) != 0) throw InputError(dir, "the " + option + " directory is not writable");

  int entries = 0, removed = 0;
  std::string example;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    const bool ours = fs::is_regular_file(e.symlink_status(ec)) && (owns(name) || temp_name(name));  // never a link
    if (overwrite && ours) {
      if (!fs::remove(e.path(), ec)) throw InputError(e.path().string(), "cannot remove it (" + ec.message() + ")");
      ++removed;
      continue;
    }
    if (overwrite) continue;
    ++entries;
    if (example.empty()) example = name;
  }
  if (ec) throw InputError(dir, "cannot list the " + option + " directory (" + ec.message() + ")");
  if (entries > 0) {
    throw InputError(dir, option + " is not empty (" + std::to_string(entries) + " entries, e.g. " + example +
                              "); pass --overwrite to replace an earlier run's files, or name an empty folder");
  }
  return removed;
}

}  // namespace arfluid::app
