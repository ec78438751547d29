// The one way mimic writes files: whole files atomically, logs append-safely.
//
// Whole files (person models, dynamics, reports, traces, videos, session.json):
//   the bytes go to "<path>.partial" in the same folder, are flushed and fsync'ed, then
//   renamed over <path> and the folder is fsync'ed. A reader therefore sees either the old
//   file (or none) or the complete new one, even if the writer is killed (SIGKILL) or the
//   disk fills up mid-way; on any failure the partial is removed and <path> is untouched.
//   A partial left by a killed writer is overwritten by the next writer of that path.
// Append-only logs (session frames, timestamps, session traces):
//   each record goes to the kernel in whole write(2) calls as soon as it is appended (nothing
//   is buffered in the process), optionally fdatasync'ed every N records. A writer killed
//   mid-record leaves a torn last record; readers ignore it (readCompleteLines()).
//
// Errors name the target path and the system's reason:
//   "<path>: cannot write (<strerror>)"           open, write, flush or fsync failed
//   "<path>: cannot move into place (<strerror>)" the rename failed
//   "<path>: cannot sync folder <dir> (<strerror>)" the rename happened but its folder's
//       fsync failed (the new file is in place; durability across power loss is not known)
//   "<path>: cannot read (<strerror>)"            readCompleteLines
//
// Thread safety: an AtomicFile or AppendFile is used by one thread at a time.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.h"

namespace mimic::core {

// "<path>.partial": where writeFileAtomic and AtomicFile write before the rename.
std::string partialPathFor(const std::string& path);

// Writes `bytes` to <path> atomically (see the top of this file).
Result<void> writeFileAtomic(const std::string& path, std::string_view bytes);

// Completes a partial file written by someone else (e.g. a video encoder that needs its own
// file name): fsyncs `partialPath`, renames it over `path`, fsyncs the folder. On failure the
// partial is removed. Both must be in the same folder (rename does not cross file systems).
Result<void> commitPartialFile(const std::string& partialPath, const std::string& path);

// Removes a partial file, ignoring errors (cleanup after a failure).
void discardPartialFile(const std::string& partialPath);

// A file written in pieces and renamed into place by commit(). Destroyed (or moved-from
// and destroyed) without commit(), it removes its partial: the target keeps its old content.
// After a failed write() every later write() and commit() fail with the first error.
class AtomicFile {
 public:
  // Creates (truncates) the partial; `partialPath` defaults to partialPathFor(path).
  static Result<AtomicFile> open(const std::string& path, const std::string& partialPath = {});

  AtomicFile(AtomicFile&& other) noexcept;
  AtomicFile& operator=(AtomicFile&& other) noexcept;
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile();

  Result<void> write(std::string_view bytes);
  // fsync, close, rename over path(), fsync the folder. Once only.
  Result<void> commit();
  // Removes the partial now (as the destructor would).
  void abandon();

  const std::string& path() const { return path_; }
  const std::string& partialPath() const { return partial_; }
  int64_t bytesWritten() const { return written_; }

 private:
  AtomicFile(std::string path, std::string partial, int fd)
      : path_(std::move(path)), partial_(std::move(partial)), fd_(fd) {}
  std::string path_, partial_;
  int fd_ = -1;
  int64_t written_ = 0;
  int error_ = 0;  // errno of the first failed write
};

// An append-only file of records (lines, JPEG frames...).
class AppendFile {
 public:
  struct Options {
    bool truncate = false;  // start empty instead of appending to an existing file
    int syncEvery = 0;      // fdatasync after every N records (0: never; the kernel's page
                            // cache already survives the process being killed)
  };
  static Result<AppendFile> open(const std::string& path, Options options);
  static Result<AppendFile> open(const std::string& path) { return open(path, Options{}); }

  AppendFile(AppendFile&& other) noexcept;
  AppendFile& operator=(AppendFile&& other) noexcept;
  AppendFile(const AppendFile&) = delete;
  AppendFile& operator=(const AppendFile&) = delete;
  ~AppendFile();  // closes (no sync)

  // Appends one whole record (write(2) until done). Errors as "<path>: cannot write (...)";
  // after an error every later call fails with it.
  Result<void> append(std::string_view record);
  Result<void> sync();   // fdatasync now
  Result<void> close();  // sync and close; idempotent

  const std::string& path() const { return path_; }
  // Size of the file: where the next record starts.
  int64_t size() const { return size_; }
  int64_t records() const { return records_; }

 private:
  AppendFile(std::string path, int fd, int64_t size, Options options)
      : path_(std::move(path)), fd_(fd), size_(size), options_(options) {}
  std::string path_;
  int fd_ = -1;
  int64_t size_ = 0;
  int64_t records_ = 0;
  Options options_;
  int error_ = 0;
};

// The reader's half of the append rule: the '\n'-terminated lines of a file (without their
// '\n'); whatever follows the last '\n' is a torn record, counted in tornBytes, not returned.
struct CompleteLines {
  std::vector<std::string> lines;
  int64_t tornBytes = 0;  // bytes after the last '\n' (0 for a cleanly closed log)
};
Result<CompleteLines> readCompleteLines(const std::string& path);

}  // namespace mimic::core
