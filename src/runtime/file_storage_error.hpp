// One line for a cv::FileStorage error, naming the line and the fault.
//
// OpenCV 4.6 raises its YAML/JSON parse errors with the function name where
// the message belongs and the message ("FILE(LINE): what") where the
// function name belongs, so a plain e.err reads "skipSpaces" or "buf". This
// puts them back and drops the file name (the caller names the file).
// Header-only: only the OpenCV-using libraries include it.
#pragma once

#include <algorithm>
#include <string>

#include <opencv2/core.hpp>

namespace arfluid {

inline std::string file_storage_error(const cv::Exception& e) {
  // An assertion inside the parser ("buf") means text it could not read at all.
  if (e.code == cv::Error::StsAssert) return "not YAML or JSON text that OpenCV can read";
  std::string s = e.code == cv::Error::StsParseError && !e.func.empty() ? e.func : (e.err.empty() ? e.msg : e.err);
  // "path(12): Missing ':'" -> "line 12: Missing ':'"
  const size_t open = s.rfind('(', s.find("): "));
  const size_t close = s.find("): ");
  if (open != std::string::npos && close != std::string::npos && open < close)
    s = "line " + s.substr(open + 1, close - open - 1) + ": " + s.substr(close + 3);
  std::replace(s.begin(), s.end(), '\n', ' ');
  return s;
}

}  // namespace arfluid
