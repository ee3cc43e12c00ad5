// Frame sources: image sequences and folders, video files (clean end, missing,
// truncated), a camera that cannot open, the synthetic camera's stamps and truth.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "capture/frame_source.hpp"
#include "capture/synthetic_camera.hpp"
#include "runtime/errors.hpp"

using namespace arfluid;
using namespace arfluid::capture;

namespace {

std::filesystem::path temp_dir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("arfluid_src_" + std::to_string(::getpid())) / name;
  std::filesystem::create_directories(d);
  return d;
}

std::string error_of(const SourceOptions& o, int grabs = 0) {
  try {
    auto s = open_source(o);
    for (int i = 0; i < grabs; ++i) s->grab();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

cv::Mat pattern(int i) {
  cv::Mat m(48, 64, CV_8UC3, cv::Scalar(10 * i, 100, 200));
  return m;
}

}  // namespace

TEST(Sources, ImageSequenceStampsIdsAndMediaTime) {
  const auto d = temp_dir("seq");
  for (int i = 1; i <= 5; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "%04d.png", i);
    cv::imwrite((d / name).string(), pattern(i));
  }
  SourceOptions o;
  o.spec = (d / "%04d.png").string();
  o.fps = 10;
  auto s = open_source(o);
  EXPECT_EQ(s->frame_size(), cv::Size(64, 48));
  std::int64_t last_t = 0;
  for (int i = 0; i < 5; ++i) {
    auto f = s->grab();
    ASSERT_TRUE(f);
    EXPECT_EQ(f->frame_id, i);
    EXPECT_EQ(f->value.media_ns, s_to_ns(i / 10.0));
    EXPECT_GE(f->t_ns, last_t);
    last_t = f->t_ns;
    EXPECT_EQ(f->value.bgr.at<cv::Vec3b>(0, 0)[0], 10 * (i + 1));
  }
  EXPECT_FALSE(s->grab());
  EXPECT_NE(s->end_reason().find("after 5 frames"), std::string::npos);
}

TEST(Sources, ImageFolderAndCorruptImage) {
  const auto d = temp_dir("folder");
  cv::imwrite((d / "a.png").string(), pattern(1));
  cv::imwrite((d / "b.png").string(), pattern(2));
  std::ofstream(d / "c.png") << "not a png";
  SourceOptions o;
  o.spec = d.string();
  auto s = open_source(o);
  EXPECT_TRUE(s->grab());
  EXPECT_TRUE(s->grab());
  try {
    s->grab();
    FAIL() << "corrupt image accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("c.png"), std::string::npos);
  }
}

TEST(Sources, VideoEndsCleanlyAndTruncationIsReported) {
  const auto d = temp_dir("video");
  const std::string path = (d / "clip.avi").string();
  {
    cv::VideoWriter w(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25, cv::Size(64, 48));
    ASSERT_TRUE(w.isOpened());
    for (int i = 0; i < 40; ++i) w.write(pattern(i % 20));
  }
  SourceOptions o;
  o.spec = path;
  auto s = open_source(o);
  EXPECT_DOUBLE_EQ(s->fps(), 25);
  int n = 0;
  while (s->grab()) ++n;
  EXPECT_EQ(n, 40);
  EXPECT_NE(s->end_reason().find("end of video"), std::string::npos);

  // Cut the file in half: the header still promises 40 frames.
  const std::string cut = (d / "cut.avi").string();
  std::filesystem::copy_file(path, cut, std::filesystem::copy_options::overwrite_existing);
  std::filesystem::resize_file(cut, std::filesystem::file_size(path) / 2);
  o.spec = cut;
  std::string err;
  int good = 0;
  try {
    auto c = open_source(o);
    while (c->grab()) ++good;
  } catch (const InputError& e) {
    err = e.what();
  }
  EXPECT_NE(err.find("cut.avi"), std::string::npos) << "a truncated video must be reported, got " << good << " frames";
  EXPECT_GT(good, 5);
}

TEST(Sources, MissingFilesAndCamerasAreNamed) {
  SourceOptions o;
  o.spec = "/nonexistent/clip.mp4";
  EXPECT_NE(error_of(o).find("/nonexistent/clip.mp4: video file not found"), std::string::npos);
  o.spec = "/nonexistent/%04d.png";
  EXPECT_NE(error_of(o).find("/nonexistent/%04d.png"), std::string::npos);
  o.spec = "9";
  EXPECT_NE(error_of(o).find("camera 9: cannot open camera"), std::string::npos);
  o.spec = "synthetic:wobbly";
  EXPECT_NE(error_of(o).find("unknown synthetic preset 'wobbly'"), std::string::npos);
}

TEST(Sources, SyntheticCameraKnowsTheTruthAndEnds) {
  SourceOptions o;
  o.frames = 3;
  auto s = open_source(o);
  EXPECT_EQ(s->frame_size(), cv::Size(1280, 720));
  const SyntheticScript script;
  for (int i = 0; i < 3; ++i) {
    auto f = s->grab();
    ASSERT_TRUE(f && f->value.truth);
    EXPECT_EQ(f->frame_id, i);
    EXPECT_EQ(f->value.media_ns, s_to_ns(i / 30.0));
    EXPECT_TRUE(f->value.truth->T_world_tool.isApprox(script.T_world_tool(i / 30.0)));
    // The camera is about half a metre from the board, looking at it.
    const Pose& T = f->value.truth->T_world_camera;
    EXPECT_NEAR(T.translation().norm(), 0.48, 0.03);
    EXPECT_LT(T.linear().col(2).z(), -0.9);
    EXPECT_EQ(f->value.bgr.type(), CV_8UC3);
  }
  EXPECT_FALSE(s->grab());
}
