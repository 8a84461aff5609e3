#include "atomic_file.h"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <unistd.h>

namespace roadwork::outputs {
namespace {

std::string folder_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

std::string errno_text() { return std::strerror(errno); }

Status fsync_folder(const std::string& folder) {
  const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return Status::internal("cannot open folder " + folder + ": " + errno_text());
  const int rc = ::fsync(fd);
  const std::string err = rc != 0 ? errno_text() : std::string();
  ::close(fd);
  // Some file systems refuse fsync on folders; the rename is still atomic there.
  if (rc != 0 && err != std::strerror(EINVAL)) return Status::internal("cannot fsync folder " + folder + ": " + err);
  return Status::ok();
}

}  // namespace

std::string temporary_path_for(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const std::string folder = slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
  const std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  return folder + "." + base + ".tmp";
}

Status write_file_atomically(const std::string& path, std::string_view contents) {
  const std::string tmp = temporary_path_for(path);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return Status::not_found("cannot create " + tmp + ": " + errno_text());
  const char* p = contents.data();
  size_t left = contents.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string err = errno_text();
      ::close(fd);
      ::unlink(tmp.c_str());
      return Status::internal("cannot write " + tmp + ": " + err);
    }
    p += n;
    left -= static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0) {
    const std::string err = errno_text();
    ::close(fd);
    ::unlink(tmp.c_str());
    return Status::internal("cannot fsync " + tmp + ": " + err);
  }
  if (::close(fd) != 0) {
    const std::string err = errno_text();
    ::unlink(tmp.c_str());
    return Status::internal("cannot close " + tmp + ": " + err);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string err = errno_text();
    ::unlink(tmp.c_str());
    return Status::internal("cannot rename " + tmp + " to " + path + ": " + err);
  }
  return fsync_folder(folder_of(path));
}

Status rename_durably(const std::string& from, const std::string& to) {
  const int fd = ::open(from.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return Status::not_found("cannot open " + from + ": " + errno_text());
  const int rc = ::fsync(fd);
  const std::string err = rc != 0 ? errno_text() : std::string();
  ::close(fd);
  if (rc != 0) return Status::internal("cannot fsync " + from + ": " + err);
  if (::rename(from.c_str(), to.c_str()) != 0)
    return Status::internal("cannot rename " + from + " to " + to + ": " + errno_text());
  return fsync_folder(folder_of(to));
}

}  // namespace roadwork::outputs
