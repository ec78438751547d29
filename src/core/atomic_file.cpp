#include "core/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <utility>

namespace mimic::core {
namespace {

std::unexpected<Error> writeError(const std::string& path, int err) {
  return fail(path + ": cannot write (" + std::strerror(err) + ")");
}

// write(2) until every byte is written; 0 or errno.
int writeAll(int fd, std::string_view bytes) {
  const char* p = bytes.data();
  size_t left = bytes.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    if (n == 0) return ENOSPC;  // a regular file that takes nothing is full
    p += n;
    left -= static_cast<size_t>(n);
  }
  return 0;
}

std::string folderOf(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  return parent.empty() ? std::string(".") : parent.string();
}

// Makes the rename durable. 0 or errno.
int syncFolder(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return errno;
  const int err = ::fsync(fd) == 0 ? 0 : errno;
  ::close(fd);
  return err;
}

// Renames an fsync'ed, closed partial over path and syncs the folder.
Result<void> renameIntoPlace(const std::string& partial, const std::string& path) {
  if (::rename(partial.c_str(), path.c_str()) != 0) {
    const int err = errno;
    discardPartialFile(partial);
    return fail(path + ": cannot move into place (" + std::strerror(err) + ")");
  }
  const std::string dir = folderOf(path);
  if (const int err = syncFolder(dir); err != 0)
    return fail(path + ": cannot sync folder " + dir + " (" + std::strerror(err) + ")");
  return {};
}

}  // namespace

std::string partialPathFor(const std::string& path) { return path + ".partial"; }

void discardPartialFile(const std::string& partialPath) { ::unlink(partialPath.c_str()); }

Result<void> writeFileAtomic(const std::string& path, std::string_view bytes) {
  auto file = AtomicFile::open(path);
  if (!file) return std::unexpected(file.error());
  if (auto written = file->write(bytes); !written) return written;
  return file->commit();
}

Result<void> commitPartialFile(const std::string& partialPath, const std::string& path) {
  const int fd = ::open(partialPath.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    discardPartialFile(partialPath);
    return writeError(path, err);
  }
  const int err = ::fsync(fd) == 0 ? 0 : errno;
  ::close(fd);
  if (err != 0) {
    discardPartialFile(partialPath);
    return writeError(path, err);
  }
  return renameIntoPlace(partialPath, path);
}

// --- AtomicFile ---

Result<AtomicFile> AtomicFile::open(const std::string& path, const std::string& partialPath) {
  std::string partial = partialPath.empty() ? partialPathFor(path) : partialPath;
  const int fd = ::open(partial.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return writeError(path, errno);
  return AtomicFile(path, std::move(partial), fd);
}

AtomicFile::AtomicFile(AtomicFile&& other) noexcept
    : path_(std::move(other.path_)),
      partial_(std::move(other.partial_)),
      fd_(std::exchange(other.fd_, -1)),
      written_(other.written_),
      error_(other.error_) {}

AtomicFile& AtomicFile::operator=(AtomicFile&& other) noexcept {
  if (this != &other) {
    abandon();
    path_ = std::move(other.path_);
    partial_ = std::move(other.partial_);
    fd_ = std::exchange(other.fd_, -1);
    written_ = other.written_;
    error_ = other.error_;
  }
  return *this;
}

AtomicFile::~AtomicFile() { abandon(); }

void AtomicFile::abandon() {
  if (fd_ < 0) return;
  ::close(fd_);
  fd_ = -1;
  discardPartialFile(partial_);
}

Result<void> AtomicFile::write(std::string_view bytes) {
  if (fd_ < 0) return fail(path_ + ": cannot write (file already committed or abandoned)");
  if (error_ != 0) return writeError(path_, error_);
  if (const int err = writeAll(fd_, bytes); err != 0) {
    error_ = err;
    return writeError(path_, err);
  }
  written_ += static_cast<int64_t>(bytes.size());
  return {};
}

Result<void> AtomicFile::commit() {
  if (fd_ < 0) return fail(path_ + ": cannot write (file already committed or abandoned)");
  if (error_ != 0) {
    const int err = error_;
    abandon();
    return writeError(path_, err);
  }
  int err = ::fsync(fd_) == 0 ? 0 : errno;
  if (::close(fd_) != 0 && err == 0) err = errno;
  fd_ = -1;
  if (err != 0) {
    discardPartialFile(partial_);
    return writeError(path_, err);
  }
  return renameIntoPlace(partial_, path_);
}

// --- AppendFile ---

Result<AppendFile> AppendFile::open(const std::string& path, Options options) {
  const int flags = O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC | (options.truncate ? O_TRUNC : 0);
  const int fd = ::open(path.c_str(), flags, 0644);
  if (fd < 0) return writeError(path, errno);
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int err = errno;
    ::close(fd);
    return writeError(path, err);
  }
  return AppendFile(path, fd, static_cast<int64_t>(st.st_size), options);
}

AppendFile::AppendFile(AppendFile&& other) noexcept
    : path_(std::move(other.path_)),
      fd_(std::exchange(other.fd_, -1)),
      size_(other.size_),
      records_(other.records_),
      options_(other.options_),
      error_(other.error_) {}

AppendFile& AppendFile::operator=(AppendFile&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    path_ = std::move(other.path_);
    fd_ = std::exchange(other.fd_, -1);
    size_ = other.size_;
    records_ = other.records_;
    options_ = other.options_;
    error_ = other.error_;
  }
  return *this;
}

AppendFile::~AppendFile() {
  if (fd_ >= 0) ::close(fd_);
}

Result<void> AppendFile::append(std::string_view record) {
  if (fd_ < 0) return fail(path_ + ": cannot write (log already closed)");
  if (error_ != 0) return writeError(path_, error_);
  if (const int err = writeAll(fd_, record); err != 0) {
    error_ = err;
    return writeError(path_, err);
  }
  size_ += static_cast<int64_t>(record.size());
  ++records_;
  if (options_.syncEvery > 0 && records_ % options_.syncEvery == 0) return sync();
  return {};
}

Result<void> AppendFile::sync() {
  if (fd_ < 0) return fail(path_ + ": cannot write (log already closed)");
  if (error_ != 0) return writeError(path_, error_);
  if (::fdatasync(fd_) != 0) {
    error_ = errno;
    return writeError(path_, error_);
  }
  return {};
}

Result<void> AppendFile::close() {
  if (fd_ < 0) return {};
  const int err = error_ != 0 ? error_ : (::fdatasync(fd_) == 0 ? 0 : errno);
  const int closeErr = ::close(fd_) == 0 ? 0 : errno;
  fd_ = -1;
  if (err != 0) return writeError(path_, err);
  if (closeErr != 0) return writeError(path_, closeErr);
  return {};
}

// --- reader ---

Result<CompleteLines> readCompleteLines(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return fail(path + ": cannot read (" + std::strerror(errno) + ")");
  std::string data;
  char buf[1 << 16];
  size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) data.append(buf, n);
  const bool failed = std::ferror(f) != 0;
  const int err = errno;
  std::fclose(f);
  if (failed) return fail(path + ": cannot read (" + std::strerror(err) + ")");
  CompleteLines out;
  size_t start = 0;
  for (size_t nl = data.find('\n'); nl != std::string::npos; nl = data.find('\n', start)) {
    out.lines.emplace_back(data, start, nl - start);
    start = nl + 1;
  }
  out.tornBytes = static_cast<int64_t>(data.size() - start);
  return out;
}

}  // namespace mimic::core
