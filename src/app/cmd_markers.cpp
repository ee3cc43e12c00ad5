// `arfluid markers`: printable PNG sheets of the world board (--out F.png) and
// the tool marker (F_tool.png beside it) at the sizes the markers file states;
// with --charuco, the ChArUco calibration board of `arfluid calibrate` (same
// options, same defaults) to F.png alone.
#include <cstdio>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "app/commands.hpp"
#include "capture/charuco_board.hpp"
#include "capture/marker_sheet.hpp"
#include "capture/markers.hpp"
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

double mm(int pixels, double dpi) { return pixels / dpi * 25.4; }

int run_charuco(const MarkersOptions& o) {
  const cv::Mat sheet = capture::charuco_sheet(o.board, o.dpi);
  write_png(o.out, sheet);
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
  if (std::filesystem::path(o.out).extension() != ".png") throw InputError(o.out, "--out must name a .png file");
  if (o.charuco) return run_charuco(o);
  const capture::MarkerLayout layout =
      o.markers.empty() ? capture::default_marker_layout() : capture::load_markers(o.markers);
  const capture::MarkerSheets sheets = capture::marker_sheets(layout, o.dpi);
  const std::filesystem::path board(o.out);
  const std::filesystem::path tool = board.parent_path() / (board.stem().string() + "_tool.png");
  write_png(board, sheets.board);
  write_png(tool, sheets.tool);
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
      cmd->add_option("--markers", o->markers, "markers file (default: the layout of calib/markers.yaml)");
  cmd->add_option("--out", o->out, "sheet F.png to write (the tool goes to F_tool.png; with --charuco the board alone)")
      ->required();
  cmd->add_option("--dpi", o->dpi, "print resolution")->capture_default_str()->check(CLI::Range(50.0, 2400.0));
  CLI::Option* charuco =
      cmd->add_flag("--charuco", o->charuco, "print the ChArUco board of `arfluid calibrate` instead of the markers");
  charuco->excludes(markers);
  cmd->add_option("--dictionary", o->board.dictionary, "with --charuco: ArUco dictionary of the board")
      ->capture_default_str()->needs(charuco);
  cmd->add_option("--squares-x", o->board.squares_x, "with --charuco: chessboard squares across")
      ->capture_default_str()->needs(charuco);
  cmd->add_option("--squares-y", o->board.squares_y, "with --charuco: chessboard squares down")
      ->capture_default_str()->needs(charuco);
  cmd->add_option("--square-length", o->board.square_length, "with --charuco: square side, metres")
      ->capture_default_str()->needs(charuco);
  cmd->add_option("--marker-length", o->board.marker_length, "with --charuco: marker side, metres")
      ->capture_default_str()->needs(charuco);
  cmd->callback([o, &run] { run = [o] { return run_markers(*o); }; });
}

}  // namespace arfluid::app
