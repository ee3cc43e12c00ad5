// Tracing: the exported Chrome Trace Event JSON parses, names every thread, and
// holds for every traced frame its complete events and a flow from the first
// stage to the last, each flow point inside a slice of that frame.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <thread>

#include "runtime/bounded_fifo.hpp"
#include "runtime/errors.hpp"
#include "runtime/trace.hpp"

namespace arfluid {
namespace {

using nlohmann::json;

constexpr int kFrames = 300;

// Three threads pass frames along two queues, each tracing its work.
void run_three_stages(Tracer& tracer) {
  BoundedFifo<FrameId> q1(kFrames, OnFull::kDropNewest), q2(kFrames, OnFull::kDropNewest);
  TraceBuffer* b0 = tracer.add_thread("capture");
  TraceBuffer* b1 = tracer.add_thread("pose");
  TraceBuffer* b2 = tracer.add_thread("render \"main\"");  // a name that needs escaping
  std::thread t0([&] {
    for (FrameId f = 0; f < kFrames; ++f) {
      TraceScope s(b0, "capture", f);
      b0->point(TimingPoint::kGrab, f, now_ns());
      q1.try_push(FrameId{f});
    }
  });
  std::thread t1([&] {
    for (int n = 0; n < kFrames;) {
      FrameId f;
      if (!q1.try_pop(f)) {
        std::this_thread::yield();
        continue;
      }
      TraceScope s(b1, "pose", kNoFrame);
      s.set_frame(f);
      q2.try_push(FrameId{f});
      ++n;
    }
  });
  std::thread t2([&] {
    for (int n = 0; n < kFrames;) {
      FrameId f;
      if (!q2.try_pop(f)) {
        std::this_thread::yield();
        continue;
      }
      TraceScope s(b2, "render", f);
      b2->point(TimingPoint::kPresent, f, now_ns());
      ++n;
    }
  });
  t0.join();
  t1.join();
  t2.join();
}

double ts_of(const json& e) { return e.at("ts").get<double>(); }

TEST(Trace, ChromeJsonHasMatchedEventsAndFlowsForEveryFrame) {
  Tracer tracer;
  run_three_stages(tracer);
  const json doc = json::parse(tracer.chrome_json());  // throws if not valid JSON
  ASSERT_TRUE(doc.contains("traceEvents"));

  std::map<int, std::string> thread_names;
  std::map<FrameId, std::vector<json>> slices, flows;
  std::map<FrameId, int> points;
  for (const json& e : doc["traceEvents"]) {
    const std::string ph = e.at("ph");
    if (ph == "M" && e.at("name") == "thread_name") thread_names[e.at("tid")] = e["args"]["name"];
    if (ph == "X") {
      EXPECT_GE(e.at("dur").get<double>(), 0.0);
      slices[e["args"]["frame_id"].get<FrameId>()].push_back(e);
    }
    if (ph == "i") points[e["args"]["frame_id"].get<FrameId>()]++;
    if (ph == "s" || ph == "t" || ph == "f") flows[e.at("id").get<FrameId>()].push_back(e);
  }
  EXPECT_EQ(thread_names.size(), 3u);
  EXPECT_EQ(thread_names.begin()->second, "capture");
  EXPECT_EQ(thread_names.rbegin()->second, "render \"main\"");

  ASSERT_EQ(slices.size(), static_cast<std::size_t>(kFrames));
  for (FrameId f = 0; f < kFrames; ++f) {
    const auto& sl = slices[f];
    ASSERT_EQ(sl.size(), 3u) << "frame " << f;
    std::set<std::string> names;
    for (const json& e : sl) names.insert(e.at("name").get<std::string>());
    EXPECT_EQ(names, (std::set<std::string>{"capture", "pose", "render"})) << "frame " << f;
    EXPECT_EQ(points[f], 2) << "frame " << f;

    const auto& fl = flows[f];
    ASSERT_EQ(fl.size(), 3u) << "frame " << f;
    int s = 0, t = 0, fin = 0;
    for (const json& e : fl) {
      const std::string ph = e.at("ph");
      s += ph == "s";
      t += ph == "t";
      fin += ph == "f";
      // Each flow point lies inside a slice of the same frame on its thread.
      bool enclosed = false;
      for (const json& x : sl) {
        if (x.at("tid") == e.at("tid") && ts_of(x) <= ts_of(e) && ts_of(e) <= ts_of(x) + x.at("dur").get<double>()) {
          enclosed = true;
        }
      }
      EXPECT_TRUE(enclosed) << "frame " << f << " flow " << ph << " binds to no slice";
      if (ph != "s") {
        EXPECT_EQ(e.at("bp"), "e");
      }
    }
    EXPECT_EQ(s, 1);
    EXPECT_EQ(t, 1);
    EXPECT_EQ(fin, 1);
  }
}

TEST(Trace, RingKeepsTheNewestAndCountsOverwrites) {
  Tracer tracer;
  TraceBuffer* b = tracer.add_thread("small", 8);
  for (int i = 0; i < 20; ++i) b->slice("work", i, 1000 * i, 1000 * i + 10);
  std::vector<TraceEvent> ev;
  b->snapshot(ev);
  ASSERT_EQ(ev.size(), 8u);
  EXPECT_EQ(ev.front().frame_id, 12);
  EXPECT_EQ(ev.back().frame_id, 19);
  EXPECT_EQ(b->overwritten(), 12u);
  EXPECT_EQ(tracer.overwritten(), 12u);
}

TEST(Trace, ExportWhileRecordingIsSafeAndValid) {
  Tracer tracer;
  TraceBuffer* b = tracer.add_thread("busy", 256);
  std::atomic<bool> stop{false};
  std::thread writer([&] {
    for (FrameId f = 0; !stop.load(); ++f) {
      TraceScope s(b, "work", f);
    }
  });
  for (int i = 0; i < 50; ++i) {
    const json doc = json::parse(tracer.chrome_json());
    for (const json& e : doc["traceEvents"]) {
      if (e["ph"] == "X") {
        ASSERT_EQ(e["name"], "work");
      }
    }
  }
  stop = true;
  writer.join();
}

TEST(Trace, WritesThroughATemporaryAndReportsBadPaths) {
  const auto dir = std::filesystem::temp_directory_path() / ("arfluid_trace_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "trace.json").string();
  Tracer tracer;
  tracer.add_thread("t")->slice("work", 0, 1000, 2000);
  tracer.write_chrome_json(path);
  tracer.write_chrome_json(path);  // replaces the old file
  std::ifstream in(path);
  json parsed;
  EXPECT_NO_THROW(parsed = json::parse(in));
  EXPECT_TRUE(parsed.contains("traceEvents"));
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) files += entry.is_regular_file();
  EXPECT_EQ(files, 1) << "a temporary file was left behind";

  const std::string bad = (dir / "no_such_dir" / "trace.json").string();
  try {
    tracer.write_chrome_json(bad);
    FAIL() << "writing into a missing folder must fail";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace arfluid
