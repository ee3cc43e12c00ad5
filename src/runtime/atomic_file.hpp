// Whole-file writes that never leave half a file under the final name.
//
// The bytes go to a temporary file beside `path` (same folder, so the rename
// is atomic) which is then renamed over it; on any failure the temporary file
// is removed, whatever was at `path` before is left as it was, and InputError
// names the path and the fault ("cannot write <what>: <reason>").
#pragma once

#include <string>
#include <string_view>

namespace arfluid {

void write_file_atomically(const std::string& path, std::string_view bytes, const char* what);

}  // namespace arfluid
