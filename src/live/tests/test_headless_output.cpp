// HeadlessOutput writes its files on a thread of its own: every frame handed
// to it is written, in order, with its CSV row after its PNG; a write that
// fails is thrown once (by a later on_frame, or by rethrow_write_error after
// close) and nothing after it is written.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "live/headless_output.hpp"
#include "runtime/errors.hpp"

namespace arfluid::live {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("arfluid_headless_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

cv::Mat test_frame(int i) {
  cv::Mat img(48, 64, CV_8UC3, cv::Scalar(20, 40, 60));
  cv::rectangle(img, cv::Rect(2 + i % 40, 10, 12, 12), cv::Scalar(250, 200, 30), cv::FILLED);
  return img;
}

FrameRecord record(FrameId id) {
  FrameRecord r;
  r.frame_id = id;
  r.media_ns = id * 33'000'000;
  return r;
}

std::vector<std::string> csv_lines(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// Where the output writes frame `id`'s PNG in `dir` (which exists).
fs::path png_path(const fs::path& dir, FrameId id) { return render::PngSequenceWriter(dir.string()).path_for(id); }

// Frames handed over faster than they are written (the queue fills, on_frame
// waits) are all written, in order, once close() returns.
TEST(HeadlessOutput, WritesEveryFrameInOrder) {
  const fs::path dir = temp_dir("order");
  const int frames = 3 * static_cast<int>(HeadlessOutput::kQueuedFrames) + 2;
  {
    HeadlessOutput out(dir.string(), cv::Size(64, 48), 0.0);
    for (int i = 0; i < frames; ++i) {
      cv::Mat image = test_frame(i);
      out.on_frame(record(i), image, &image);
      image.setTo(cv::Scalar(0, 0, 0));  // the caller reuses its image: the output kept a copy
    }
    out.close();
    out.rethrow_write_error();
    EXPECT_EQ(out.frames(), frames);
  }
  const std::vector<std::string> lines = csv_lines(dir / "frames.csv");
  ASSERT_EQ(lines.size(), static_cast<size_t>(frames) + 1);
  EXPECT_EQ(lines[0], kFramesCsvHeader);
  for (int i = 0; i < frames; ++i) {
    EXPECT_EQ(lines[static_cast<size_t>(i) + 1].substr(0, lines[static_cast<size_t>(i) + 1].find(',')),
              std::to_string(i));
    EXPECT_TRUE(fs::exists(png_path(dir, i))) << i;
  }
  // The copies were written, not the caller's cleared images.
  for (int i : {0, frames - 1}) {
    const cv::Mat back = cv::imread(png_path(dir, i).string());
    ASSERT_FALSE(back.empty()) << png_path(dir, i);
    EXPECT_EQ(cv::norm(back, test_frame(i), cv::NORM_INF), 0.0) << png_path(dir, i);
  }
  fs::remove_all(dir);
}

// Frame 5 cannot be written (a folder stands at its name): its error is
// thrown exactly once, and neither its row nor any later frame is written.
TEST(HeadlessOutput, AFailedWriteIsThrownOnceAndNothingAfterItIsWritten) {
  const fs::path dir = temp_dir("fail");
  constexpr int kBad = 5, kFrames = 20;
  int thrown = 0;
  {
    HeadlessOutput out(dir.string(), cv::Size(64, 48), 0.0);
    const fs::path bad = png_path(dir, kBad);
    const std::string name = bad.filename().string();
    fs::create_directories(bad);
    for (int i = 0; i < kFrames && thrown == 0; ++i) {
      const cv::Mat image = test_frame(i);
      try {
        out.on_frame(record(i), image, &image);
      } catch (const InputError& e) {
        ++thrown;
        EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
      }
    }
    out.close();
    try {
      out.rethrow_write_error();
    } catch (const InputError& e) {
      ++thrown;
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
    out.rethrow_write_error();  // told once only
    EXPECT_EQ(out.frames(), kBad);
  }
  EXPECT_EQ(thrown, 1);
  EXPECT_EQ(csv_lines(dir / "frames.csv").size(), static_cast<size_t>(kBad) + 1);
  for (int i = 0; i < kFrames; ++i) EXPECT_EQ(fs::exists(png_path(dir, i)), i <= kBad) << i;  // frame 5's name is the folder
  fs::remove_all(dir);
}

}  // namespace
}  // namespace arfluid::live
