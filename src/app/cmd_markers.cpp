// `arfluid markers`: a printable PNG sheet of the world board and the tool
// marker at the sizes the markers file states.
#include <cstdio>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "app/commands.hpp"
#include "capture/marker_sheet.hpp"
#include "capture/markers.hpp"
#include "runtime/errors.hpp"

namespace arfluid::app {

namespace {

struct MarkersOptions {
  std::string markers, out;
  double dpi = 300;
};

int run_markers(const MarkersOptions& o) {
  const capture::MarkerLayout layout =
      o.markers.empty() ? capture::default_marker_layout() : capture::load_markers(o.markers);
  const cv::Mat sheet = capture::marker_sheet(layout, o.dpi);
  const std::filesystem::path out(o.out);
  const std::filesystem::path tmp = out.parent_path() / (".tmp." + out.filename().string());
  bool ok = false;
  try {
    ok = cv::imwrite(tmp.string(), sheet);
  } catch (const cv::Exception& e) {
    throw InputError(o.out, "cannot write PNG (" + std::string(e.err) + ")");
  }
  std::error_code ec;
  if (!ok) {
    std::filesystem::remove(tmp, ec);
    throw InputError(o.out, "cannot write PNG (bad folder or extension?)");
  }
  std::filesystem::rename(tmp, out, ec);
  if (ec) throw InputError(o.out, "cannot write PNG (" + ec.message() + ")");
  std::printf("arfluid markers: wrote %s, %dx%d px; print at %.0f dpi, 100%% scale: %.1f x %.1f mm sheet\n",
              o.out.c_str(), sheet.cols, sheet.rows, o.dpi, sheet.cols / o.dpi * 25.4, sheet.rows / o.dpi * 25.4);
  return 0;
}

}  // namespace

void register_markers(CLI::App& app, CommandFn& run) {
  auto o = std::make_shared<MarkersOptions>();
  CLI::App* cmd = app.add_subcommand("markers", "Write a printable PNG sheet of the world board and the tool marker");
  cmd->add_option("--markers", o->markers, "markers file (default: the layout of calib/markers.yaml)");
  cmd->add_option("--out", o->out, "PNG to write")->required();
  cmd->add_option("--dpi", o->dpi, "print resolution")->capture_default_str()->check(CLI::Range(50.0, 2400.0));
  cmd->callback([o, &run] { run = [o] { return run_markers(*o); }; });
}

}  // namespace arfluid::app
