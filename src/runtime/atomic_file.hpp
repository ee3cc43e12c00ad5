// The one way arfluid writes a file: never half a file under the final name,
// never anything but a regular file replaced.
//
// The target is checked first: a directory, a device, a FIFO or a socket is
// refused, and so is a symbolic link (arfluid does not write through links:
// name the file itself). The bytes go to a new hidden temporary file beside
// the target (`.NAME.PID.N.tmp`, same folder so the rename is atomic), are
// written, fsync'ed and closed with every result checked, and the temporary
// file is renamed over the target. On any failure the temporary file is
// removed, whatever was at the target is left as it was, and InputError names
// the path and the fault ("cannot write <what>: <reason>").
//
// Temporary files in flight are listed where a signal handler can remove them
// (remove_temp_files_in_flight), so a process killed by SIGINT or SIGTERM
// leaves none behind either.
#pragma once

#include <string>
#include <string_view>

namespace arfluid {

// Throws InputError when `path` cannot be a target: empty, its folder missing,
// or it exists and is not a regular file (a link, a directory, a device, a FIFO).
void check_output_path(const std::string& path, const char* what);

void write_file_atomically(const std::string& path, std::string_view bytes, const char* what);

// A file written a record (a CSV row) at a time into its temporary file and
// renamed into place by commit() or the destructor, so a reader never sees a
// growing file. A failed append is cut back to the last whole record; the
// file then holds the records before it (or, when not even the first record
// was whole, nothing is renamed and the old file stays).
class StreamedFile {
 public:
  StreamedFile(std::string path, const char* what);  // checks the target, creates the temporary file
  ~StreamedFile();                                    // commits; never throws
  StreamedFile(const StreamedFile&) = delete;
  StreamedFile& operator=(const StreamedFile&) = delete;

  // Writes one whole record or, on failure, nothing (then commits what came
  // before and throws InputError saying how many records the file keeps).
  void append(std::string_view record);
  // Syncs, closes and renames into place; later calls do nothing.
  void commit();
  long long records() const { return records_; }
  const std::string& path() const { return path_; }

 private:
  void close_and_rename(bool keep);
  std::string path_, tmp_, what_;
  int fd_ = -1;
  int slot_ = -1;
  long long size_ = 0, records_ = 0;
};

// A temporary file beside `path` for a writer that opens a file by name
// itself (OpenCV's VideoWriter): created empty and listed like the others,
// named `.NAME.PID.N.tmp.EXT` (such writers go by the extension), renamed
// over `path` by commit() and removed by the destructor when not committed.
class TempFile {
 public:
  TempFile(std::string path, const char* what);  // checks the target
  ~TempFile();
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  const std::string& name() const { return tmp_; }
  // Syncs it (a write the disk refused late shows here) and renames it into
  // place; throws InputError when either fails (the file is then removed).
  void commit();

 private:
  std::string path_, tmp_, what_;
  int slot_ = -1;
};

// For a writer that does not report failed writes (OpenCV's VideoWriter): why
// the file at `path` may have stopped short, read off the machine now:
// "No space left on device" when its filesystem has no block left for us,
// "File too large (the file-size limit, ulimit -f)" when it has reached that
// limit, else "".
std::string stopped_short_cause(const std::string& path);

// Unlinks every temporary file being written now. Async-signal-safe: for a
// SIGINT/SIGTERM handler that then lets the signal end the process.
void remove_temp_files_in_flight() noexcept;

}  // namespace arfluid
