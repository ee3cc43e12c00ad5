// write_file_atomically, StreamedFile and TempFile: only regular files are replaced, a
// failed write (a file-size limit standing in for a full disk) leaves the old
// file and no temporary file, a streamed file keeps whole records only, and a
// signal handler can remove the temporary files in flight.
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <algorithm>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>
#include <string>

#include "runtime/atomic_file.hpp"
#include "runtime/errors.hpp"

namespace arfluid {
namespace {

namespace fs = std::filesystem;

class AtomicFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("atomic_file_test." + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const char* name) const { return (dir_ / name).string(); }
  static std::string read(const std::string& p) {
    std::ifstream f(p, std::ios::binary);
    std::ostringstream s;
    s << f.rdbuf();
    return s.str();
  }
  // Every entry of the folder, hidden ones too, as "a b c".
  std::string listing() const {
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.insert(e.path().filename().string());
    std::string out;
    for (const std::string& n : names) out += (out.empty() ? "" : " ") + n;
    return out;
  }
  static std::string fault_of(const std::function<void()>& f) {
    try {
      f();
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no error)";
  }
  fs::path dir_;
};

// RLIMIT_FSIZE for the scope: writes past `bytes` fail with EFBIG, as on a full disk.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    old_handler_ = std::signal(SIGXFSZ, SIG_IGN);
    getrlimit(RLIMIT_FSIZE, &old_);
    rlimit l = old_;
    l.rlim_cur = bytes;
    setrlimit(RLIMIT_FSIZE, &l);
  }
  ~FileSizeLimit() {
    setrlimit(RLIMIT_FSIZE, &old_);
    std::signal(SIGXFSZ, old_handler_);
  }

 private:
  rlimit old_{};
  void (*old_handler_)(int) = nullptr;
};

TEST_F(AtomicFile, ReplacesARegularFileWhole) {
  write_file_atomically(path("a.txt"), "old", "the test file");
  write_file_atomically(path("a.txt"), "new contents", "the test file");
  EXPECT_EQ(read(path("a.txt")), "new contents");
  EXPECT_EQ(listing(), "a.txt");
}

TEST_F(AtomicFile, RefusesWhatIsNotARegularFileAndSaysWhat) {
  ASSERT_EQ(mkfifo(path("fifo").c_str(), 0644), 0);
  fs::create_directory(path("dir"));
  write_file_atomically(path("real"), "precious", "the test file");
  fs::create_symlink("real", path("link"));
  EXPECT_NE(fault_of([&] { write_file_atomically(path("fifo"), "x", "the test file"); }).find("is a FIFO"), std::string::npos);
  EXPECT_NE(fault_of([&] { write_file_atomically(path("dir"), "x", "the test file"); }).find("is a directory"), std::string::npos);
  EXPECT_NE(fault_of([&] { write_file_atomically(path("link"), "x", "the test file"); }).find("is a symbolic link"),
            std::string::npos);
  EXPECT_NE(fault_of([&] { write_file_atomically("/dev/full", "x", "the test file"); }).find("is a character device"),
            std::string::npos);
  EXPECT_NE(fault_of([&] { write_file_atomically(path("no/such/f"), "x", "the test file"); }).find("does not exist"),
            std::string::npos);
  EXPECT_NE(fault_of([&] { StreamedFile f(path("fifo"), "the test file"); }).find("is a FIFO"), std::string::npos);
  struct stat st {};
  ASSERT_EQ(stat("/dev/full", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
  EXPECT_TRUE(fs::is_symlink(path("link")));
  EXPECT_EQ(read(path("real")), "precious");
  EXPECT_EQ(listing(), "dir fifo link real");
}

TEST_F(AtomicFile, AFailedWriteKeepsTheOldFileAndLeavesNoTemporary) {
  write_file_atomically(path("a.bin"), "old", "the test file");
  {
    const FileSizeLimit limit(4096);
    const std::string fault = fault_of([&] { write_file_atomically(path("a.bin"), std::string(10000, 'x'), "the test file"); });
    EXPECT_NE(fault.find("a.bin: cannot write the test file: File too large"), std::string::npos) << fault;
  }
  EXPECT_EQ(read(path("a.bin")), "old");
  EXPECT_EQ(listing(), "a.bin");
}

TEST_F(AtomicFile, AStreamedFileKeepsWholeRecordsOnly) {
  {
    StreamedFile f(path("rows.csv"), "the rows");
    const FileSizeLimit limit(100);
    f.append("header\n");
    std::string fault;
    for (int i = 0; i < 100 && fault.empty(); ++i) {
      fault = fault_of([&] { f.append("row " + std::to_string(i) + " of some length\n"); });
      if (fault == "(no error)") fault.clear();
    }
    EXPECT_NE(fault.find("File too large; the file keeps the 5 whole lines written before"), std::string::npos) << fault;
  }
  const std::string text = read(path("rows.csv"));
  EXPECT_EQ(text.substr(0, 7), "header\n");
  EXPECT_EQ(text.back(), '\n');
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 5);
  EXPECT_EQ(listing(), "rows.csv");
}

TEST_F(AtomicFile, AStreamedFileAppearsWhenClosedAndNotBefore) {
  write_file_atomically(path("rows.csv"), "old\n", "the rows");
  StreamedFile f(path("rows.csv"), "the rows");
  f.append("a\n");
  EXPECT_EQ(read(path("rows.csv")), "old\n");
  f.commit();
  EXPECT_EQ(read(path("rows.csv")), "a\n");
  EXPECT_EQ(f.records(), 1);
}

TEST_F(AtomicFile, TemporaryFilesInFlightCanBeRemovedBySignalHandler) {
  StreamedFile f(path("rows.csv"), "the rows");
  f.append("a\n");
  ASSERT_EQ(listing().find(".rows.csv."), 0u) << listing();
  remove_temp_files_in_flight();
  EXPECT_EQ(listing(), "");
}

TEST_F(AtomicFile, ATempFileKeepsTheExtensionAndIsRenamedOrRemoved) {
  {
    TempFile t(path("run.mp4"), "the video");
    EXPECT_EQ(fs::path(t.name()).extension(), ".mp4");
    std::ofstream(t.name()) << "frames";
    t.commit();
  }
  EXPECT_EQ(read(path("run.mp4")), "frames");
  { TempFile t(path("other.mp4"), "the video"); }
  EXPECT_EQ(listing(), "run.mp4");
  EXPECT_NE(fault_of([&] { TempFile t("/dev/full", "the video"); }).find("is a character device"), std::string::npos);
}

TEST_F(AtomicFile, AFileStoppedShortAtTheSizeLimitIsNamedAsSuch) {
  write_file_atomically(path("v.mp4"), std::string(8192, 'x'), "the video");
  EXPECT_EQ(stopped_short_cause(path("v.mp4")), "");  // the test's folder has room and no limit
  const FileSizeLimit limit(8192);
  EXPECT_EQ(stopped_short_cause(path("v.mp4")), "File too large (the file-size limit, ulimit -f)");
}

}  // namespace
}  // namespace arfluid
