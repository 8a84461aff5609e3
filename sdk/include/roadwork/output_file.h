// Writing output files that survive a crash, for output nodes and tools.
//
//   write_file_atomically(ctx.output_path("x.json"), text)   whole file: old or new, never half
//   LineFile log;  log.open(ctx.output_path("x.jsonl"));      records: every line written whole
//   log.write_line(json.dump());                              and kept when the process dies
//
// Header-only and POSIX: a plugin links nothing of the runtime.
#pragma once

#include <cerrno>
#include <cstring>
#include <string>
#include <string_view>

#include <fcntl.h>
#include <unistd.h>

#include "roadwork/status.h"

namespace roadwork {

namespace detail {

inline std::string folder_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

inline std::string errno_text() { return std::strerror(errno); }

inline Status fsync_folder(const std::string& folder) {
  const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return Status::internal("cannot open folder " + folder + ": " + errno_text());
  const int rc = ::fsync(fd);
  const std::string err = rc != 0 ? errno_text() : std::string();
  ::close(fd);
  // Some file systems refuse fsync on folders; the rename is still atomic there.
  if (rc != 0 && err != std::strerror(EINVAL)) return Status::internal("cannot fsync folder " + folder + ": " + err);
  return Status::ok();
}

// Writes all of `bytes` to `fd`, retrying after signals and short writes.
inline bool write_all(int fd, std::string_view bytes) {
  const char* p = bytes.data();
  size_t left = bytes.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    p += n;
    left -= static_cast<size_t>(n);
  }
  return true;
}

}  // namespace detail

// Name of the temporary file write_file_atomically uses for `path` (hidden, same folder).
inline std::string temporary_path_for(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const std::string folder = slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
  const std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  return folder + "." + base + ".tmp";
}

// Replaces `path` with `contents` so that a reader, or the file system after a crash, sees
// either the previous file or the new one, never a partial write: the bytes go to a temporary
// file in the same folder, which is fsync'ed and renamed over `path`; then the folder is
// fsync'ed so the rename itself survives a power loss.
inline Status write_file_atomically(const std::string& path, std::string_view contents) {
  const std::string tmp = temporary_path_for(path);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return Status::not_found("cannot create " + tmp + ": " + detail::errno_text());
  if (!detail::write_all(fd, contents)) {
    const std::string err = detail::errno_text();
    ::close(fd);
    ::unlink(tmp.c_str());
    return Status::internal("cannot write " + tmp + ": " + err);
  }
  if (::fsync(fd) != 0) {
    const std::string err = detail::errno_text();
    ::close(fd);
    ::unlink(tmp.c_str());
    return Status::internal("cannot fsync " + tmp + ": " + err);
  }
  if (::close(fd) != 0) {
    const std::string err = detail::errno_text();
    ::unlink(tmp.c_str());
    return Status::internal("cannot close " + tmp + ": " + err);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string err = detail::errno_text();
    ::unlink(tmp.c_str());
    return Status::internal("cannot rename " + tmp + " to " + path + ": " + err);
  }
  return detail::fsync_folder(detail::folder_of(path));
}

// Finishes a file written by other means (a stream, a video writer): fsyncs `from`, renames it
// to `to` and fsyncs the folder of `to`.
inline Status rename_durably(const std::string& from, const std::string& to) {
  const int fd = ::open(from.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return Status::not_found("cannot open " + from + ": " + detail::errno_text());
  const int rc = ::fsync(fd);
  const std::string err = rc != 0 ? detail::errno_text() : std::string();
  ::close(fd);
  if (rc != 0) return Status::internal("cannot fsync " + from + ": " + err);
  if (::rename(from.c_str(), to.c_str()) != 0)
    return Status::internal("cannot rename " + from + " to " + to + ": " + detail::errno_text());
  return detail::fsync_folder(detail::folder_of(to));
}

// An append-only file of records, one per line (JSON lines, CSV). Each line goes to the kernel
// in one write() as soon as it is written, so a crash or a kill loses no line already written and
// leaves no half line behind; close() also fsyncs, so a power loss after it loses nothing.
class LineFile {
 public:
  LineFile() = default;
  LineFile(const LineFile&) = delete;
  LineFile& operator=(const LineFile&) = delete;
  ~LineFile() { close(); }

  // `append`: keep what the file holds (a resumed run); otherwise start it empty.
  Status open(const std::string& path, bool append = false) {
    close();
    fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC | O_APPEND | (append ? 0 : O_TRUNC), 0644);
    if (fd_ < 0) return Status::not_found("cannot open " + path + " for writing: " + detail::errno_text());
    path_ = path;
    lines_ = 0;
    return Status::ok();
  }
  bool is_open() const { return fd_ >= 0; }
  const std::string& path() const { return path_; }

  // `line` without its newline; the newline is added.
  Status write_line(std::string_view line) {
    if (fd_ < 0) return Status::precondition("LineFile::write_line before open");
    buffer_.assign(line.data(), line.size());
    buffer_ += '\n';
    if (!detail::write_all(fd_, buffer_)) return Status::internal("cannot write " + path_ + ": " + detail::errno_text());
    ++lines_;
    return Status::ok();
  }
  std::size_t lines() const { return lines_; }  // written since open()

  Status close() {
    if (fd_ < 0) return Status::ok();
    const bool synced = ::fsync(fd_) == 0;
    const std::string err = synced ? std::string() : detail::errno_text();
    ::close(fd_);
    fd_ = -1;
    return synced ? Status::ok() : Status::internal("cannot fsync " + path_ + ": " + err);
  }

 private:
  int fd_ = -1;
  std::string path_;
  std::string buffer_;
  std::size_t lines_ = 0;
};

}  // namespace roadwork
