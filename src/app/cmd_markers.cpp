// `arfluid markers`: printable PNG sheets of the world board (--out F.png) and
// the tool marker (F_tool.png beside it) at the sizes the markers file states.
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

void write_png(const std::filesystem::path& out, const cv::Mat& image) {
  const std::filesystem::path tmp = out.parent_path() / (".tmp." + out.filename().string());
  bool ok = false;
  try {
    ok = cv::imwrite(tmp.string(), image);
  } catch (const cv::Exception& e) {
    throw InputError(out.string(), "cannot write PNG (" + std::string(e.err) + ")");
  }
  std::error_code ec;
  if (!ok) {
    std::filesystem::remove(tmp, ec);
    throw InputError(out.string(), "cannot write PNG (bad folder or extension?)");
  }
  std::filesystem::rename(tmp, out, ec);
  if (ec) throw InputError(out.string(), "cannot write PNG (" + ec.message() + ")");
}

int run_markers(const MarkersOptions& o) {
  const capture::MarkerLayout layout =
      o.markers.empty() ? capture::default_marker_layout() : capture::load_markers(o.markers);
  const capture::MarkerSheets sheets = capture::marker_sheets(layout, o.dpi);
  const std::filesystem::path board(o.out);
  if (board.extension() != ".png") throw InputError(o.out, "--out must name a .png file");
  const std::filesystem::path tool = board.parent_path() / (board.stem().string() + "_tool.png");
  write_png(board, sheets.board);
  write_png(tool, sheets.tool);
  auto mm = [&](int pixels) { return pixels / o.dpi * 25.4; };
  std::printf("arfluid markers: wrote %s (%dx%d px, %.0f x %.0f mm) and %s (%dx%d px, %.0f x %.0f mm); "
              "print at %.0f dpi, 100%% scale\n",
              board.string().c_str(), sheets.board.cols, sheets.board.rows, mm(sheets.board.cols),
              mm(sheets.board.rows), tool.string().c_str(), sheets.tool.cols, sheets.tool.rows, mm(sheets.tool.cols),
              mm(sheets.tool.rows), o.dpi);
  return 0;
}

}  // namespace

void register_markers(CLI::App& app, CommandFn& run) {
  auto o = std::make_shared<MarkersOptions>();
  CLI::App* cmd = app.add_subcommand("markers", "Write printable PNG sheets of the world board and the tool marker");
  cmd->add_option("--markers", o->markers, "markers file (default: the layout of calib/markers.yaml)");
  cmd->add_option("--out", o->out, "board sheet F.png to write (the tool goes to F_tool.png)")->required();
  cmd->add_option("--dpi", o->dpi, "print resolution")->capture_default_str()->check(CLI::Range(50.0, 2400.0));
  cmd->callback([o, &run] { run = [o] { return run_markers(*o); }; });
}

}  // namespace arfluid::app
