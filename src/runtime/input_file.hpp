// The check every reader makes before it opens a file, so that a missing
// file, a directory, a device or an empty file is named as such in one line
// rather than as whatever the parser makes of it ("no header line", "buf").
#pragma once

#include <string>

namespace arfluid {

// Throws InputError: "PATH: no such <what>", "PATH: is a directory, not a
// <what>", "PATH: is not a regular file (a device or a FIFO?)", "PATH: the
// <what> is empty".
void check_input_file(const std::string& path, const std::string& what);

}  // namespace arfluid
