// IDC files: a plain sequence of Ibeo messages (data header + payload), as recorded by the Ibeo
// tools. IdcFile indexes one for random access; IdcWriter appends messages to a new one.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "ibeo_protocol.h"

namespace roadwork::ibeo {

struct IndexEntry {
  std::uint64_t offset;  // offset of the header in the file
  Header header;
};

class IdcFile {
 public:
  // Opens and indexes; error (file name + reason) if unreadable or if it holds no message at all.
  // Indexing is one pass that reads headers only; garbage between messages is skipped by scanning
  // for the next magic word.
  static Result<IdcFile> open(const std::string& path);

  IdcFile(IdcFile&& other) noexcept;
  IdcFile& operator=(IdcFile&& other) noexcept;
  IdcFile(const IdcFile&) = delete;
  IdcFile& operator=(const IdcFile&) = delete;
  ~IdcFile();

  const std::vector<IndexEntry>& index() const;
  std::uint64_t skipped_bytes() const;         // garbage between messages found while indexing
  bool truncated_tail() const;                 // the last message was cut off (ignored, reported)
  Result<Message> read(std::size_t i) const;   // reads message i (header + payload)
  std::size_t seek(double unix_seconds) const; // first index whose header time >= t (index.size() if none);
                                               // assumes header times do not decrease, as recorders write them
  const std::string& path() const;
  std::uint64_t file_size() const;

 private:
  IdcFile() = default;
  std::string path_;
  int fd_ = -1;
  std::uint64_t size_ = 0;
  std::vector<IndexEntry> index_;
  std::uint64_t skipped_ = 0;
  bool truncated_ = false;
};

class IdcWriter {
 public:
  // Writes to `<path>.part` and renames it to `path` on close(), so that a crash never leaves a
  // half-written file under the final name. Refuses to overwrite an existing file, and refuses
  // to reuse a `.part` left by an unfinished write (it may hold the only copy of that data).
  static Result<IdcWriter> create(const std::string& path);

  IdcWriter(IdcWriter&& other) noexcept;
  IdcWriter& operator=(IdcWriter&& other) noexcept;
  IdcWriter(const IdcWriter&) = delete;
  IdcWriter& operator=(const IdcWriter&) = delete;

  // Appends one framed message; keeps "size of previous message" in the headers consistent.
  std::optional<Error> write(std::uint8_t device_id, std::uint16_t data_type, NtpTime time,
                             const std::vector<std::uint8_t>& payload);
  std::optional<Error> close();  // flush, fsync, rename .part -> path
  ~IdcWriter();                  // without close(): the .part file stays (nothing lost, nothing half-named)

  const std::string& path() const;
  std::string part_path() const;
  std::uint64_t bytes_written() const;

 private:
  IdcWriter() = default;
  void release();
  std::string path_;
  int fd_ = -1;
  std::uint32_t previous_size_ = 0;
  std::uint64_t written_ = 0;
  bool closed_ = false;
};

}  // namespace roadwork::ibeo
