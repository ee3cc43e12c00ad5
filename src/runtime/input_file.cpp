#include "runtime/input_file.hpp"

#include <sys/stat.h>

#include "runtime/errors.hpp"

namespace arfluid {

void check_input_file(const std::string& path, const std::string& what) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw InputError(path, "no such " + what);
  if (S_ISDIR(st.st_mode)) throw InputError(path, "is a directory, not a " + what);
  if (!S_ISREG(st.st_mode)) throw InputError(path, "is not a regular file (a device or a FIFO?)");
  if (st.st_size == 0) throw InputError(path, "the " + what + " is empty");
}

}  // namespace arfluid
