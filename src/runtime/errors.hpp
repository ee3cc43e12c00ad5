// Errors that reach the user.
//
// `InputError` is bad input — a file, a device, an option value — and always
// names what is bad and why. The app prints `what()` as one line and exits 2.
#pragma once

#include <stdexcept>
#include <string>

namespace arfluid {

struct InputError : std::runtime_error {
  // `source` names the file, device or option; `fault` says what is wrong with it.
  InputError(const std::string& source, const std::string& fault) : std::runtime_error(source + ": " + fault) {}
};

inline constexpr int kExitInputError = 2;

}  // namespace arfluid
