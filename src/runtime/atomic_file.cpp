#include "runtime/atomic_file.hpp"

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "runtime/errors.hpp"

namespace arfluid {

namespace {

// Temporary files in flight, readable from a signal handler: a slot is
// claimed (1), its path written, then published (2); the handler unlinks
// published ones only.
struct TempSlot {
  std::atomic<int> state{0};
  char path[4096];
};
constexpr int kSlots = 64;
TempSlot g_slots[kSlots];
std::atomic<unsigned> g_counter{0};

int publish_temp(const std::string& tmp) {
  if (tmp.size() >= sizeof(TempSlot::path)) return -1;
  for (int i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (g_slots[i].state.compare_exchange_strong(expected, 1, std::memory_order_acquire)) {
      std::memcpy(g_slots[i].path, tmp.c_str(), tmp.size() + 1);
      g_slots[i].state.store(2, std::memory_order_release);
      return i;
    }
  }
  return -1;  // more writers at once than slots: still correct, only not cleaned up by a signal
}

void retire_temp(int slot) {
  if (slot >= 0) g_slots[slot].state.store(0, std::memory_order_release);
}

[[noreturn]] void fail(const std::string& path, const std::string& what, const std::string& fault) {
  throw InputError(path, "cannot write " + what + ": " + fault);
}

const char* kind_of(mode_t mode) {
  if (S_ISLNK(mode)) return "is a symbolic link (arfluid does not write through links; name the file itself)";
  if (S_ISDIR(mode)) return "is a directory";
  if (S_ISCHR(mode)) return "is a character device, not a regular file";
  if (S_ISBLK(mode)) return "is a block device, not a regular file";
  if (S_ISFIFO(mode)) return "is a FIFO, not a regular file";
  if (S_ISSOCK(mode)) return "is a socket, not a regular file";
  return nullptr;
}

// Creates a new temporary file beside `path` (O_EXCL: never an existing file or link).
int create_temp(const std::string& path, const std::string& what, std::string& tmp, const std::string& ext = "") {
  const std::filesystem::path p(path);
  const std::string dir = p.parent_path().empty() ? std::string(".") : p.parent_path().string();
  for (int attempt = 0; attempt < 100; ++attempt) {
    tmp = dir + "/." + p.filename().string() + "." + std::to_string(::getpid()) + "." +
          std::to_string(g_counter.fetch_add(1)) + ".tmp" + ext;
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) return fd;
    if (errno != EEXIST) fail(path, what, std::strerror(errno));
  }
  fail(path, what, "no free temporary name beside it");
}

// Writes all of `bytes`; false (errno set) on a short or failed write.
bool write_all(int fd, std::string_view bytes) {
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd, bytes.data(), bytes.size());
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      if (n == 0) errno = ENOSPC;
      return false;
    }
    bytes.remove_prefix(static_cast<size_t>(n));
  }
  return true;
}

}  // namespace

void check_output_path(const std::string& path, const char* what) {
  if (path.empty()) throw InputError("(empty path)", std::string("cannot write ") + what + ": no file named");
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0) {
    if (const char* kind = kind_of(st.st_mode)) fail(path, what, kind);
    return;
  }
  if (errno != ENOENT) fail(path, what, std::strerror(errno));
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (parent.empty()) return;
  if (::stat(parent.c_str(), &st) != 0) fail(path, what, "its folder " + parent.string() + " does not exist");
  if (!S_ISDIR(st.st_mode)) fail(path, what, parent.string() + " is not a folder");
}

void write_file_atomically(const std::string& path, std::string_view bytes, const char* what) {
  check_output_path(path, what);
  std::string tmp;
  const int fd = create_temp(path, what, tmp);
  const int slot = publish_temp(tmp);
  int err = 0;
  if (!write_all(fd, bytes) || ::fsync(fd) != 0) err = errno;
  if (::close(fd) != 0 && err == 0) err = errno;
  if (err == 0 && ::rename(tmp.c_str(), path.c_str()) != 0) err = errno;
  if (err != 0) ::unlink(tmp.c_str());
  retire_temp(slot);
  if (err != 0) fail(path, what, std::strerror(err));
}

StreamedFile::StreamedFile(std::string path, const char* what) : path_(std::move(path)), what_(what) {
  check_output_path(path_, what);
  fd_ = create_temp(path_, what_, tmp_);
  slot_ = publish_temp(tmp_);
}

StreamedFile::~StreamedFile() {
  try {
    commit();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "arfluid: %s\n", e.what());
  }
}

void StreamedFile::append(std::string_view record) {
  if (fd_ < 0) fail(path_, what_, "the file is already closed");
  if (write_all(fd_, record)) {
    size_ += static_cast<long long>(record.size());
    ++records_;
    return;
  }
  const std::string why = std::strerror(errno);
  // Cut back to the last whole record; if even that fails, keep nothing.
  const bool cut = ::ftruncate(fd_, static_cast<off_t>(size_)) == 0;
  const bool keep = cut && records_ > 0;
  close_and_rename(keep);
  fail(path_, what_,
       why + (keep ? "; the file keeps the " + std::to_string(records_) + " whole lines written before"
                   : "; nothing written, the old file (if any) is left as it was"));
}

void StreamedFile::commit() {
  if (fd_ < 0) return;
  int err = 0;
  if (::fsync(fd_) != 0) err = errno;
  close_and_rename(err == 0);
  if (err != 0) fail(path_, what_, std::strerror(err));
}

void StreamedFile::close_and_rename(bool keep) {
  int err = ::close(fd_) != 0 ? errno : 0;
  fd_ = -1;
  if (keep && err == 0 && ::rename(tmp_.c_str(), path_.c_str()) != 0) err = errno;
  if (!keep || err != 0) ::unlink(tmp_.c_str());
  retire_temp(slot_);
  slot_ = -1;
  if (keep && err != 0) fail(path_, what_, std::strerror(err));
}

TempFile::TempFile(std::string path, const char* what) : path_(std::move(path)), what_(what) {
  check_output_path(path_, what);
  const int fd = create_temp(path_, what_, tmp_, std::filesystem::path(path_).extension().string());
  ::close(fd);
  slot_ = publish_temp(tmp_);
}

TempFile::~TempFile() {
  if (slot_ == -2) return;
  ::unlink(tmp_.c_str());
  retire_temp(slot_);
}

void TempFile::commit() {
  if (slot_ == -2) return;
  int err = 0;
  const int fd = ::open(tmp_.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0 || ::fsync(fd) != 0) err = errno;
  if (fd >= 0) ::close(fd);
  if (err == 0 && ::rename(tmp_.c_str(), path_.c_str()) != 0) err = errno;
  if (err != 0) ::unlink(tmp_.c_str());
  retire_temp(slot_);
  slot_ = -2;  // done
  if (err != 0) fail(path_, what_, std::strerror(err));
}

std::string stopped_short_cause(const std::string& path) {
  struct statvfs fs {};
  const std::string folder = std::filesystem::path(path).parent_path().string();
  if (::statvfs(folder.empty() ? "." : folder.c_str(), &fs) == 0 && fs.f_bavail == 0) return std::strerror(ENOSPC);
  struct rlimit limit {};
  struct stat st {};
  if (::getrlimit(RLIMIT_FSIZE, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY && ::stat(path.c_str(), &st) == 0 &&
      static_cast<rlim_t>(st.st_size) >= limit.rlim_cur)
    return std::string(std::strerror(EFBIG)) + " (the file-size limit, ulimit -f)";
  return "";
}

void remove_temp_files_in_flight() noexcept {
  for (TempSlot& s : g_slots) {
    if (s.state.load(std::memory_order_acquire) == 2) ::unlink(s.path);
  }
}

}  // namespace arfluid
