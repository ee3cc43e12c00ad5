// `arfluid markers`: printable PNG sheets of the world board (--out F.png) and
// the tool marker (F_tool.png beside it) at the sizes the markers file states;
// with --charuco, the ChArUco calibration board of `arfluid calibrate` (same
// options, same defaults) to F.png alone. At poster sizes (a few hundred
// megapixels take seconds to draw and encode) a terminal shows which step is
// running (app/progress.hpp).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string_view>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "app/commands.hpp"
#include "app/number_options.hpp"
#include "app/progress.hpp"
#include "capture/charuco_board.hpp"
#include "capture/marker_sheet.hpp"
#include "capture/markers.hpp"
#include "runtime/atomic_file.hpp"
#include "runtime/errors.hpp"

namespace arfluid::app {

namespace {

struct MarkersOptions {
  std::string markers, out;
  double dpi = 300;
  bool charuco = false;
  capture::CharucoBoardSpec board;
};

void write_png(const std::filesystem::path& out, const cv::Mat& image) {
  std::vector<unsigned char> bytes;
  if (!cv::imencode(".png", image, bytes)) throw InputError(out.string(), "cannot encode the sheet as PNG");
  write_file_atomically(out.string(), std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()),
                        "the sheet");
}

double mm(int pixels, double dpi) { return pixels / dpi * 25.4; }

// Refuses, before any allocation, a sheet too large to hold: at most 32000
// pixels a side and 600 megapixels (the page adds ~5 cm of margins and labels).
void check_sheet_size(const std::string& source, double width_m, double height_m, double dpi) {
  const double w = (std::max(width_m, 0.2) + 0.05) / 0.0254 * dpi, h = (height_m + 0.1) / 0.0254 * dpi;
  if (std::isfinite(w) && std::isfinite(h) && w <= 32000 && h <= 32000 && w * h <= 600e6) return;
  char buf[200];
  std::snprintf(buf, sizeof buf, "the sheet would be %.3g x %.3g px (%.3g MB) at %g dpi; at most 32000 px a side and "
                "600 MB: use smaller markers or a lower --dpi", w, h, w * h / 1e6, dpi);
  throw InputError(source, buf);
}

std::string pixels(const cv::Mat& m) { return std::to_string(m.cols) + "x" + std::to_string(m.rows) + " px"; }

int run_charuco(const MarkersOptions& o) {
  check_sheet_size("--square-length", o.board.width(), o.board.height(), o.dpi);
  Activity activity("markers", 2);
  activity.step("drawing the ChArUco board");
  const cv::Mat sheet = capture::charuco_sheet(o.board, o.dpi);
  activity.step("encoding and writing " + o.out + " (" + pixels(sheet) + ")");
  write_png(o.out, sheet);
  activity.finish();
  const capture::CharucoBoardSpec& b = o.board;
  std::printf("arfluid markers: wrote %s (%dx%d px, %.0f x %.0f mm), a ChArUco board %s of %dx%d squares; print at "
              "%.0f dpi, 100%% scale, then calibrate with --dictionary %s --squares-x %d --squares-y %d "
              "--square-length %g --marker-length %g\n",
              o.out.c_str(), sheet.cols, sheet.rows, mm(sheet.cols, o.dpi), mm(sheet.rows, o.dpi), b.dictionary.c_str(),
              b.squares_x, b.squares_y, o.dpi, b.dictionary.c_str(), b.squares_x, b.squares_y, b.square_length,
              b.marker_length);
  return 0;
}

int run_markers(const MarkersOptions& o) {
  check_output_path(o.out, "the sheet");
  if (std::filesystem::path(o.out).extension() != ".png") throw InputError(o.out, "--out must name a .png file");
  if (o.charuco) return run_charuco(o);
  const capture::MarkerLayout layout =
      o.markers.empty() ? capture::default_marker_layout() : capture::load_markers(o.markers);
  const std::string source = o.markers.empty() ? std::string("the default markers") : o.markers;
  check_sheet_size(source + " (world_board)", layout.world_board.width(), layout.world_board.height(), o.dpi);
  check_sheet_size(source + " (tool.marker_length)", layout.tool.marker_length + 0.02, layout.tool.marker_length + 0.02,
                   o.dpi);
  const std::filesystem::path board(o.out);
  const std::filesystem::path tool = board.parent_path() / (board.stem().string() + "_tool.png");
  check_output_path(tool.string(), "the tool sheet");
  Activity activity("markers", 3);
  activity.step("drawing the world board and tool sheets");
  const capture::MarkerSheets sheets = capture::marker_sheets(layout, o.dpi);
  activity.step("encoding and writing " + board.string() + " (" + pixels(sheets.board) + ")");
  write_png(board, sheets.board);
  activity.step("encoding and writing " + tool.string() + " (" + pixels(sheets.tool) + ")");
  write_png(tool, sheets.tool);
  activity.finish();
  std::printf("arfluid markers: wrote %s (%dx%d px, %.0f x %.0f mm) and %s (%dx%d px, %.0f x %.0f mm); "
              "print at %.0f dpi, 100%% scale\n",
              board.string().c_str(), sheets.board.cols, sheets.board.rows, mm(sheets.board.cols, o.dpi),
              mm(sheets.board.rows, o.dpi), tool.string().c_str(), sheets.tool.cols, sheets.tool.rows,
              mm(sheets.tool.cols, o.dpi), mm(sheets.tool.rows, o.dpi), o.dpi);
  return 0;
}

}  // namespace

void register_markers(CLI::App& app, CommandFn& run) {
  auto o = std::make_shared<MarkersOptions>();
  CLI::App* cmd = app.add_subcommand(
      "markers", "Write printable PNG sheets of the world board and the tool marker, or (--charuco) the ChArUco "
                 "calibration board");
  CLI::Option* markers =
      cmd->add_option("--markers", o->markers, "markers file (default: the layout of calib/markers.yaml)")
          ->check(non_empty_path());
  cmd->add_option("--out", o->out, "sheet F.png to write (the tool goes to F_tool.png; with --charuco the board alone)")
      ->required()
      ->check(non_empty_path());
  cmd->add_option("--dpi", o->dpi, "print resolution")->capture_default_str()->check(real_in(50, 2400));
  CLI::Option* charuco =
      cmd->add_flag("--charuco", o->charuco, "print the ChArUco board of `arfluid calibrate` instead of the markers");
  charuco->excludes(markers);
  cmd->add_option("--dictionary", o->board.dictionary, "with --charuco: ArUco dictionary of the board")
      ->capture_default_str()->needs(charuco);
  cmd->add_option("--squares-x", o->board.squares_x, "with --charuco: chessboard squares across")
      ->capture_default_str()->check(integer_in(2, 100))->needs(charuco);
  cmd->add_option("--squares-y", o->board.squares_y, "with --charuco: chessboard squares down")
      ->capture_default_str()->check(integer_in(2, 100))->needs(charuco);
  cmd->add_option("--square-length", o->board.square_length, "with --charuco: square side, metres")
      ->capture_default_str()->check(real_in(0, 1, true))->needs(charuco);
  cmd->add_option("--marker-length", o->board.marker_length, "with --charuco: marker side, metres")
      ->capture_default_str()->check(real_in(0, 1, true))->needs(charuco);
  cmd->callback([o, &run] { run = [o] { return run_markers(*o); }; });
}

}  // namespace arfluid::app
