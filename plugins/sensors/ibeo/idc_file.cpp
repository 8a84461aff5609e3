// IDC file index / random access reader, and the append-only writer.
#include "idc_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace roadwork::ibeo {

namespace {

constexpr std::uint8_t kMagicBytes[4] = {0xAF, 0xFE, 0xC0, 0xC2};
constexpr std::size_t kScanChunk = 64 * 1024;
constexpr std::uint64_t kNotFound = ~std::uint64_t{0};

std::string errno_text() { return std::strerror(errno); }

// Reads exactly n bytes at `offset`; false with `why` set on an I/O error or a short file.
bool read_at(int fd, std::uint64_t offset, std::uint8_t* out, std::size_t n, std::string& why) {
  while (n > 0) {
    const ssize_t got = ::pread(fd, out, n, off_t(offset));
    if (got < 0) {
      if (errno == EINTR) continue;
      why = "read failed at offset " + std::to_string(offset) + ": " + errno_text();
      return false;
    }
    if (got == 0) {
      why = "file ends at offset " + std::to_string(offset) + " while " + std::to_string(n) + " more bytes were expected";
      return false;
    }
    out += got;
    n -= std::size_t(got);
    offset += std::uint64_t(got);
  }
  return true;
}

bool write_all(int fd, const std::uint8_t* data, std::size_t n, std::string& why) {
  while (n > 0) {
    const ssize_t put = ::write(fd, data, n);
    if (put < 0) {
      if (errno == EINTR) continue;
      why = errno_text();
      return false;
    }
    data += put;
    n -= std::size_t(put);
  }
  return true;
}

// Offset of the first magic word at or after `from`, kNotFound if none; reads in chunks so that
// long stretches of garbage do not need to fit in memory.
std::uint64_t find_magic(int fd, std::uint64_t size, std::uint64_t from, std::string& why) {
  std::vector<std::uint8_t> chunk(kScanChunk);
  while (from + 4 <= size) {
    const std::size_t n = std::size_t(std::min<std::uint64_t>(kScanChunk, size - from));
    if (!read_at(fd, from, chunk.data(), n, why)) return kNotFound;
    for (std::size_t at = 0; at + 4 <= n; ++at) {
      if (chunk[at] == kMagicBytes[0] && std::memcmp(&chunk[at], kMagicBytes, 4) == 0) return from + at;
    }
    if (n < 4) break;
    from += n - 3;  // a magic word may straddle the chunk boundary
  }
  return kNotFound;
}

// True if the bytes could be the beginning of a data header (a prefix of the magic word, or the
// magic word followed by anything).
bool starts_like_header(const std::uint8_t* data, std::size_t n) {
  return std::memcmp(data, kMagicBytes, std::min<std::size_t>(n, 4)) == 0;
}

}  // namespace

// ---- IdcFile ----

Result<IdcFile> IdcFile::open(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return failure<IdcFile>({path + ": cannot open: " + errno_text(), 0});
  IdcFile f;
  f.path_ = path;
  f.fd_ = fd;
  struct stat st;
  if (::fstat(fd, &st) != 0) return failure<IdcFile>({path + ": cannot stat: " + errno_text(), 0});
  if (!S_ISREG(st.st_mode)) return failure<IdcFile>({path + ": expected a regular file", 0});
  f.size_ = std::uint64_t(st.st_size);

  std::string why;
  std::uint64_t pos = 0;
  std::uint8_t raw[kHeaderSize];
  while (pos + kHeaderSize <= f.size_) {
    if (!read_at(fd, pos, raw, kHeaderSize, why)) return failure<IdcFile>({path + ": " + why, pos});
    const Result<Header> header = parse_header(raw, kHeaderSize);
    if (header.ok()) {
      const std::uint64_t end = pos + kHeaderSize + header.value->payload_size;
      if (end <= f.size_) {
        f.index_.push_back({pos, *header.value});
        pos = end;
        continue;
      }
    }
    // Garbage, a corrupt header, or a message running past the end of the file: look for the
    // next magic word. If there is none, a header that ran past the end was a cut-off last message.
    const std::uint64_t next = find_magic(fd, f.size_, pos + 1, why);
    if (!why.empty()) return failure<IdcFile>({path + ": " + why, pos});
    if (next == kNotFound) {
      if (header.ok()) {
        f.truncated_ = true;
      } else {
        f.skipped_ += f.size_ - pos;
      }
      pos = f.size_;
      break;
    }
    f.skipped_ += next - pos;
    pos = next;
  }
  if (pos < f.size_) {  // fewer bytes left than a header holds
    const std::size_t n = std::size_t(f.size_ - pos);
    if (!read_at(fd, pos, raw, n, why)) return failure<IdcFile>({path + ": " + why, pos});
    if (starts_like_header(raw, n)) {
      f.truncated_ = true;
    } else {
      f.skipped_ += n;
    }
  }
  if (f.index_.empty()) {
    return failure<IdcFile>({path + ": no Ibeo message found (expected the magic word 0xAFFEC0C2 followed by a "
                                    "complete message somewhere in its " +
                                 std::to_string(f.size_) + " bytes)",
                             0});
  }
  return success(std::move(f));
}

IdcFile::IdcFile(IdcFile&& other) noexcept
    : path_(std::move(other.path_)),
      fd_(other.fd_),
      size_(other.size_),
      index_(std::move(other.index_)),
      skipped_(other.skipped_),
      truncated_(other.truncated_) {
  other.fd_ = -1;
}

IdcFile& IdcFile::operator=(IdcFile&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    path_ = std::move(other.path_);
    fd_ = other.fd_;
    size_ = other.size_;
    index_ = std::move(other.index_);
    skipped_ = other.skipped_;
    truncated_ = other.truncated_;
    other.fd_ = -1;
  }
  return *this;
}

IdcFile::~IdcFile() {
  if (fd_ >= 0) ::close(fd_);
}

const std::vector<IndexEntry>& IdcFile::index() const { return index_; }
std::uint64_t IdcFile::skipped_bytes() const { return skipped_; }
bool IdcFile::truncated_tail() const { return truncated_; }
const std::string& IdcFile::path() const { return path_; }
std::uint64_t IdcFile::file_size() const { return size_; }

Result<Message> IdcFile::read(std::size_t i) const {
  if (i >= index_.size()) {
    return failure<Message>({path_ + ": expected a message index below " + std::to_string(index_.size()) +
                                 ", got " + std::to_string(i),
                             0});
  }
  const IndexEntry& entry = index_[i];
  std::uint8_t raw[kHeaderSize];
  std::string why;
  if (!read_at(fd_, entry.offset, raw, kHeaderSize, why)) return failure<Message>({path_ + ": " + why, entry.offset});
  Result<Header> header = parse_header(raw, kHeaderSize);
  if (!header.ok() || header.value->payload_size != entry.header.payload_size) {
    return failure<Message>({path_ + ": the header at offset " + std::to_string(entry.offset) +
                                 " changed since the file was indexed",
                             entry.offset});
  }
  Message m;
  m.header = *header.value;
  m.payload.resize(m.header.payload_size);
  if (!read_at(fd_, entry.offset + kHeaderSize, m.payload.data(), m.payload.size(), why)) {
    return failure<Message>({path_ + ": " + why, entry.offset + kHeaderSize});
  }
  return success(std::move(m));
}

std::size_t IdcFile::seek(double unix_seconds) const {
  const std::uint64_t t = NtpTime::from_unix(unix_seconds).raw;
  const auto it = std::partition_point(index_.begin(), index_.end(),
                                       [t](const IndexEntry& e) { return e.header.time.raw < t; });
  return std::size_t(it - index_.begin());
}

// ---- IdcWriter ----

Result<IdcWriter> IdcWriter::create(const std::string& path) {
  struct stat st;
  if (::lstat(path.c_str(), &st) == 0) {
    return failure<IdcWriter>({path + ": refusing to overwrite an existing file", 0});
  }
  const std::string part = path + ".part";
  // O_EXCL: a .part left behind by an unfinished write may be the only copy of that data.
  const int fd = ::open(part.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) {
    const std::string reason = errno == EEXIST ? "it exists (left by an unfinished write); recover or remove it first"
                                               : errno_text();
    return failure<IdcWriter>({part + ": cannot create: " + reason, 0});
  }
  IdcWriter w;
  w.path_ = path;
  w.fd_ = fd;
  return success(std::move(w));
}

IdcWriter::IdcWriter(IdcWriter&& other) noexcept
    : path_(std::move(other.path_)),
      fd_(other.fd_),
      previous_size_(other.previous_size_),
      written_(other.written_),
      closed_(other.closed_) {
  other.fd_ = -1;
  other.closed_ = true;
}

IdcWriter& IdcWriter::operator=(IdcWriter&& other) noexcept {
  if (this != &other) {
    release();
    path_ = std::move(other.path_);
    fd_ = other.fd_;
    previous_size_ = other.previous_size_;
    written_ = other.written_;
    closed_ = other.closed_;
    other.fd_ = -1;
    other.closed_ = true;
  }
  return *this;
}

IdcWriter::~IdcWriter() { release(); }

void IdcWriter::release() {
  if (fd_ >= 0) ::close(fd_);  // the .part file stays for recovery
  fd_ = -1;
}

const std::string& IdcWriter::path() const { return path_; }
std::string IdcWriter::part_path() const { return path_ + ".part"; }
std::uint64_t IdcWriter::bytes_written() const { return written_; }

std::optional<Error> IdcWriter::write(std::uint8_t device_id, std::uint16_t data_type, NtpTime time,
                                      const std::vector<std::uint8_t>& payload) {
  if (closed_ || fd_ < 0) return Error{path_ + ": write after close", written_};
  if (payload.size() > kMaxPayload) {
    return Error{path_ + ": expected a payload of at most " + std::to_string(kMaxPayload) + " bytes, got " +
                     std::to_string(payload.size()),
                 written_};
  }
  const std::vector<std::uint8_t> framed = frame_message(device_id, data_type, time, previous_size_, payload);
  std::string why;
  if (!write_all(fd_, framed.data(), framed.size(), why)) {
    // Cut the torn message off, so that the file keeps whole messages only (disk full).
    if (::ftruncate(fd_, static_cast<off_t>(written_)) == 0) ::lseek(fd_, static_cast<off_t>(written_), SEEK_SET);
    return Error{part_path() + ": write failed at offset " + std::to_string(written_) + ": " + why, written_};
  }
  written_ += framed.size();
  previous_size_ = std::uint32_t(payload.size());
  return std::nullopt;
}

std::optional<Error> IdcWriter::close() {
  if (closed_ || fd_ < 0) return Error{path_ + ": already closed", written_};
  closed_ = true;
  const std::string part = part_path();
  if (::fsync(fd_) != 0) {
    const Error e{part + ": fsync failed: " + errno_text(), written_};
    release();
    return e;
  }
  if (::close(fd_) != 0) {
    fd_ = -1;
    return Error{part + ": close failed: " + errno_text(), written_};
  }
  fd_ = -1;
  // link() fails instead of replacing a file that appeared under the final name meanwhile.
  if (::link(part.c_str(), path_.c_str()) == 0) {
    ::unlink(part.c_str());
  } else if (errno == EEXIST) {
    return Error{path_ + ": appeared while writing; the data stays in " + part, written_};
  } else if (::rename(part.c_str(), path_.c_str()) != 0) {  // file systems without hard links
    return Error{part + ": rename to " + path_ + " failed: " + errno_text(), written_};
  }
  // Make the new directory entry durable too.
  const std::size_t slash = path_.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : path_.substr(0, slash));
  const int dir_fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd >= 0) {
    ::fsync(dir_fd);
    ::close(dir_fd);
  }
  return std::nullopt;
}

}  // namespace roadwork::ibeo
