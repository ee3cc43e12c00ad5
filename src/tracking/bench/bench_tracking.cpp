// Tracking benchmarks, one core (cv::setNumThreads(1)):
//  - detection + pose of both bodies on 1280x720 synthetic frames, with our
//    tuned DetectorParameters and with OpenCV's defaults, side by side;
//  - one filter update plus one pose history push and query.
// Run: bench_tracking --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>

#include "capture/synthetic_camera.hpp"
#include "tracking/marker_detector.hpp"
#include "tracking/pose_filter.hpp"
#include "tracking/pose_history.hpp"

using namespace arfluid;

namespace {

const std::vector<cv::Mat>& frames() {
  static const std::vector<cv::Mat> f = [] {
    capture::SyntheticOptions o;
    o.frames = 16;
    o.noise_sigma = 1.0;
    capture::SyntheticCamera cam(capture::synthetic_calibration(), capture::default_marker_layout(),
                                 capture::SyntheticScript::preset("default", "bench"), o);
    std::vector<cv::Mat> v;
    // Frames spread over the script's first 8 s.
    for (int i = 0; i < 16; ++i) {
      const double t = i * 0.5;
      const Pose tool = cam.script().T_world_tool(t);
      v.push_back(cam.render(cam.script().T_world_camera(t), &tool, i));
    }
    return v;
  }();
  return f;
}

void detect_and_pose(benchmark::State& state, cv::Ptr<cv::aruco::DetectorParameters> params) {
  cv::setNumThreads(1);
  const tracking::MarkerDetector detector(capture::synthetic_calibration(), capture::default_marker_layout(), params);
  const auto& f = frames();
  size_t i = 0;
  int found = 0, n = 0;
  for (auto _ : state) {
    const tracking::Detections d = detector.detect(f[i++ % f.size()]);
    const auto world = detector.world_board(d);
    const auto tool = detector.tool(d);
    benchmark::DoNotOptimize(world);
    benchmark::DoNotOptimize(tool);
    found += (world.has_value() && tool.has_value());
    ++n;
  }
  state.counters["both_found"] = static_cast<double>(found) / std::max(n, 1);
}

void BM_DetectAndPose_Tuned(benchmark::State& state) { detect_and_pose(state, tracking::tuned_detector_parameters()); }
void BM_DetectAndPose_OpenCVDefault(benchmark::State& state) {
  auto p = cv::aruco::DetectorParameters::create();
  p->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;  // same corner accuracy, default search
  detect_and_pose(state, p);
}
void BM_DetectAndPose_OpenCVDefaultNoRefine(benchmark::State& state) {
  detect_and_pose(state, cv::aruco::DetectorParameters::create());
}

void BM_FilterUpdateAndHistoryQuery(benchmark::State& state) {
  tracking::PoseFilter filter;
  tracking::PoseHistory<64> history;
  tracking::Matrix6d R = tracking::Matrix6d::Identity() * 1e-6;
  std::int64_t t = 0;
  double angle = 0;
  for (auto _ : state) {
    t += 33'333'333;
    angle += 0.05;
    const Pose m = make_pose(Eigen::Vector3d(0.1 * std::sin(angle), 0.05 * std::cos(angle), 0.1),
                             Eigen::Quaterniond(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ())));
    filter.update(t, m, R);
    const tracking::PosePrediction p = filter.predict(t);
    history.push(tracking::PoseSample{t, p.pose, p.velocity, p.angular_velocity});
    const tracking::HistoryResult r = history.at(t - 10'000'000);
    benchmark::DoNotOptimize(r);
  }
}

}  // namespace

BENCHMARK(BM_DetectAndPose_Tuned)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_DetectAndPose_OpenCVDefault)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_DetectAndPose_OpenCVDefaultNoRefine)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_FilterUpdateAndHistoryQuery)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
