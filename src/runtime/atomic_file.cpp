#include "runtime/atomic_file.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "runtime/errors.hpp"

namespace arfluid {

void write_file_atomically(const std::string& path, std::string_view bytes, const char* what) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  auto fail = [&](int err) {
    std::remove(tmp.c_str());
    throw InputError(path, std::string("cannot write ") + what + ": " + std::strerror(err));
  };
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) throw InputError(path, std::string("cannot write ") + what + ": " + std::strerror(errno));
  const bool wrote = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size() && std::fflush(f) == 0;
  const int write_err = wrote ? 0 : errno;
  if (std::fclose(f) != 0 || !wrote) fail(write_err != 0 ? write_err : errno);
  if (std::rename(tmp.c_str(), path.c_str()) != 0) fail(errno);
}

}  // namespace arfluid
