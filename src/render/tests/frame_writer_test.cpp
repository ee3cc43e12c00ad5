// Offscreen outputs: PNG sequences named by frame id and written atomically,
// video files that read back with the frames written, and clear errors for
// outputs that cannot be made.
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "render/frame_writer.hpp"
#include "render/tests/render_test_support.hpp"
#include "runtime/errors.hpp"

namespace arfluid::render {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("arfluid_render_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

cv::Mat test_frame(int i) {
  cv::Mat img(120, 160, CV_8UC3, cv::Scalar(20, 40, 60));
  cv::rectangle(img, cv::Rect(10 + 5 * i, 20, 40, 40), cv::Scalar(250, 200, 30), cv::FILLED);
  return img;
}

TEST(FrameWriter, PngSequenceIsNamedByFrameIdAndLosesNothing) {
  const fs::path dir = temp_dir("png");
  PngSequenceWriter writer((dir / "nested").string());
  for (FrameId id : {0, 1, 7, 123456}) writer.write(test_frame(static_cast<int>(id % 10)), id);
  EXPECT_TRUE(fs::exists(dir / "nested/frame_000000.png"));
  EXPECT_TRUE(fs::exists(dir / "nested/frame_123456.png"));
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir / "nested")) {
    ++files;
    EXPECT_EQ(e.path().extension(), ".png") << e.path();  // no temporary left behind
  }
  EXPECT_EQ(files, 4);
  const cv::Mat back = cv::imread((dir / "nested/frame_000007.png").string());
  EXPECT_EQ(testing::mean_abs_error(back, test_frame(7)), 0.0);
  fs::remove_all(dir);
}

TEST(FrameWriter, VideoFileReadsBackFrameForFrame) {
  const fs::path dir = temp_dir("video");
  fs::create_directories(dir);
  const std::string path = (dir / "out.avi").string();
  {
    auto writer = open_frame_writer(path, 30.0, cv::Size(160, 120));
    for (int i = 0; i < 12; ++i) writer->write(test_frame(i), i);
  }
  cv::VideoCapture in(path);
  ASSERT_TRUE(in.isOpened());
  int frames = 0;
  cv::Mat f;
  while (in.read(f)) {
    EXPECT_LT(testing::mean_abs_error(f, test_frame(frames)), 4.0) << "frame " << frames;  // MJPEG is lossy
    ++frames;
  }
  EXPECT_EQ(frames, 12);
  fs::remove_all(dir);
}

TEST(FrameWriter, OutputsThatCannotBeMadeAreNamed) {
  const fs::path dir = temp_dir("bad");
  fs::create_directories(dir);
  std::ofstream(dir / "a_file") << "x";
  EXPECT_THROW(PngSequenceWriter((dir / "a_file/sub").string()), InputError);
  try {
    VideoFileWriter((dir / "missing_dir/out.avi").string(), 30.0, cv::Size(160, 120));
    FAIL() << "video opened in a missing folder";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing_dir/out.avi"), std::string::npos) << e.what();
  }
  EXPECT_THROW(write_image_atomically((dir / "missing_dir/x.png").string(), test_frame(0)), InputError);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace arfluid::render
