#include "bag.h"

#include <filesystem>

#include "storage.h"

namespace roadwork::bag {

namespace fs = std::filesystem;

bool parse_storage(const std::string& s, Storage* out) {
  if (s == "sqlite3") *out = Storage::kSqlite3;
  else if (s == "mcap") *out = Storage::kMcap;
  else return false;
  return true;
}

bool parse_compression(const std::string& s, Compression* out) {
  if (s.empty() || s == "none") *out = Compression::kNone;
  else if (s == "zstd") *out = Compression::kZstd;
  else if (s == "lz4") *out = Compression::kLz4;
  else return false;
  return true;
}

const char* storage_name(Storage s) { return s == Storage::kMcap ? "mcap" : "sqlite3"; }

namespace {

std::unique_ptr<Reader> open_file(const std::string& file, const std::string& storage, std::string* error) {
  const std::string ext = fs::path(file).extension().string();
  const std::string kind = !storage.empty() ? storage : ext == ".mcap" ? "mcap" : ext == ".db3" ? "sqlite3" : "";
  if (kind == "mcap") return open_mcap(file, error);
  if (kind == "sqlite3") return open_sqlite3(file, error);
  *error = file + ": unknown storage '" + (storage.empty() ? ext : storage) + "' (known: sqlite3, mcap)";
  return nullptr;
}

}  // namespace

std::unique_ptr<Reader> Reader::open(const std::string& path, std::string* error) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    *error = path + ": no such bag";
    return nullptr;
  }
  if (!fs::is_directory(path, ec)) return open_file(path, "", error);
  std::string storage;
  std::vector<std::string> files;
  if (read_metadata(path, &storage, &files, error)) {
    if (files.size() != 1) {
      *error = path + "/metadata.yaml: " + std::to_string(files.size()) +
               " storage files; this reader takes bags of exactly one (split bags are not supported yet)";
      return nullptr;
    }
    return open_file(path + "/" + files[0], storage, error);
  }
  if (!error->empty()) return nullptr;
  // No metadata.yaml (a recording that did not finish): the one storage file in the folder.
  std::vector<std::string> found;
  for (const auto& e : fs::directory_iterator(path, ec)) {
    const std::string ext = e.path().extension().string();
    if (ext == ".db3" || ext == ".mcap") found.push_back(e.path().string());
  }
  if (found.size() != 1) {
    *error = path + ": no metadata.yaml and " + std::to_string(found.size()) + " .db3/.mcap files (expected one)";
    return nullptr;
  }
  return open_file(found[0], "", error);
}

std::unique_ptr<Writer> Writer::create(const std::string& path, Storage storage, Compression compression,
                                       std::string* error) {
  std::error_code ec;
  if (fs::exists(path, ec) && !(fs::is_directory(path, ec) && fs::is_empty(path, ec))) {
    *error = path + ": exists and is not an empty folder (a bag is never overwritten)";
    return nullptr;
  }
  fs::create_directories(path, ec);
  if (ec) {
    *error = path + ": " + ec.message();
    return nullptr;
  }
  const std::string stem = fs::path(path).filename().string();
  if (storage == Storage::kSqlite3) {
    if (compression != Compression::kNone) {
      *error = path + ": sqlite3 bags are written uncompressed (chunk compression is MCAP's)";
      return nullptr;
    }
    return create_sqlite3(path, stem + "_0.db3", error);
  }
  return create_mcap(path, stem + "_0.mcap", compression, error);
}

bool summarize(const std::string& path, BagSummary* out, std::string* error) {
  auto r = Reader::open(path, error);
  if (!r) return false;
  *out = r->summary();
  std::error_code ec;
  out->bytes = fs::file_size(out->path, ec);
  return true;
}

}  // namespace roadwork::bag
