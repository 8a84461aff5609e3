// Durable whole-file replacement for output writers.
#pragma once

#include <string>
#include <string_view>

#include <roadwork/status.h>

namespace roadwork::outputs {

// Replaces `path` with `contents` so that a reader, or the file system after a crash, sees
// either the previous file or the new one, never a partial write: the bytes go to a temporary
// file in the same folder, which is fsync'ed and renamed over `path`; then the folder is
// fsync'ed so the rename itself survives a power loss.
Status write_file_atomically(const std::string& path, std::string_view contents);

// Finishes a file written by other means (a stream, a video writer): fsyncs `from`, renames it
// to `to` and fsyncs the folder of `to`.
Status rename_durably(const std::string& from, const std::string& to);

// Name of the temporary file write_file_atomically uses for `path` (hidden, same folder).
std::string temporary_path_for(const std::string& path);

}  // namespace roadwork::outputs
