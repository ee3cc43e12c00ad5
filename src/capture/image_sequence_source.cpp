#include "capture/image_sequence_source.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "runtime/errors.hpp"
#include "runtime/time.hpp"

namespace arfluid::capture {

namespace {

class ImageListSource final : public FrameSource {
 public:
  ImageListSource(std::string name, std::vector<std::string> files, bool open_ended, std::string pattern,
                  int first_number, double fps)
      : name_(std::move(name)), files_(std::move(files)), open_ended_(open_ended), pattern_(std::move(pattern)),
        first_number_(first_number), fps_(fps > 0 ? fps : 30) {
    first_ = read(0);
    size_ = first_.size();
  }

  std::optional<StampedFrame> grab() override {
    cv::Mat m;
    if (next_id_ == 0) {
      m = first_;
      first_.release();
    } else {
      const std::string path = path_of(next_id_);
      if (path.empty() || !std::filesystem::exists(path)) {
        end_reason_ = name_ + ": end of image sequence after " + std::to_string(next_id_) + " frames";
        return std::nullopt;
      }
      m = read(next_id_);
      if (m.size() != size_)
        throw InputError(path, "image is " + std::to_string(m.cols) + "x" + std::to_string(m.rows) +
                                   " but the sequence began at " + std::to_string(size_.width) + "x" +
                                   std::to_string(size_.height));
    }
    return stamp_recorded_frame(next_id_++, m, fps_);
  }

  std::string name() const override { return name_; }
  cv::Size frame_size() const override { return size_; }
  double fps() const override { return fps_; }

 private:
  std::string path_of(FrameId id) const {
    if (!open_ended_) return id < static_cast<FrameId>(files_.size()) ? files_[id] : std::string();
    char buf[4096];
    std::snprintf(buf, sizeof buf, pattern_.c_str(), static_cast<int>(first_number_ + id));
    return buf;
  }

  cv::Mat read(FrameId id) const {
    const std::string path = path_of(id);
    cv::Mat m;
    try {
      m = cv::imread(path, cv::IMREAD_COLOR);
    } catch (const cv::Exception& e) {
      throw InputError(path, "cannot decode image (" + std::string(e.err) + ")");
    }
    if (m.empty()) throw InputError(path, "cannot decode image (corrupt or not an image)");
    return m;
  }

  std::string name_;
  std::vector<std::string> files_;
  bool open_ended_;
  std::string pattern_;
  int first_number_;
  double fps_;
  cv::Mat first_;
  cv::Size size_;
  FrameId next_id_ = 0;
};

}  // namespace

bool is_image_pattern(const std::string& spec) {
  static const std::regex conversion("%0?[0-9]*d");
  return std::regex_search(spec, conversion);
}

std::unique_ptr<FrameSource> open_image_sequence(const std::string& pattern, double fps) {
  static const std::regex one_conversion("^[^%]*%0?[0-9]*d[^%]*$");
  if (!std::regex_match(pattern, one_conversion))
    throw InputError(pattern, "image pattern must hold exactly one %d-style number and no other '%'");
  char buf[4096];
  for (int first : {0, 1}) {
    std::snprintf(buf, sizeof buf, pattern.c_str(), first);
    if (std::filesystem::exists(buf))
      return std::make_unique<ImageListSource>(pattern, std::vector<std::string>{}, true, pattern, first, fps);
  }
  throw InputError(pattern, std::string("no image sequence: neither number 0 nor 1 exists (looked for ") + buf + ")");
}

std::unique_ptr<FrameSource> open_image_folder(const std::string& folder, double fps) {
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(folder, ec)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (e.is_regular_file() && (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" ||
                                ext == ".tif" || ext == ".tiff"))
      files.push_back(e.path().string());
  }
  if (ec) throw InputError(folder, "cannot list folder (" + ec.message() + ")");
  if (files.empty()) throw InputError(folder, "folder holds no images (.png, .jpg, .bmp, .tif)");
  std::sort(files.begin(), files.end());
  return std::make_unique<ImageListSource>(folder, std::move(files), false, "", 0, fps);
}

}  // namespace arfluid::capture
