// The storage formats behind bag.h's Reader and Writer (internal to the library).
#pragma once

#include <memory>
#include <string>

#include "bag.h"

namespace roadwork::bag {

std::unique_ptr<Reader> open_sqlite3(const std::string& file, std::string* error);
std::unique_ptr<Reader> open_mcap(const std::string& file, std::string* error);
// A writer's close() writes metadata.yaml from the finished file's summary (write_metadata).
std::unique_ptr<Writer> create_sqlite3(const std::string& folder, const std::string& file, std::string* error);
std::unique_ptr<Writer> create_mcap(const std::string& folder, const std::string& file, Compression c,
                                    std::string* error);

// metadata.yaml of a finished bag (rosbag2 format version 5).
bool write_metadata(const std::string& folder, const BagSummary& s, const std::string& file_name, std::string* error);
// Reads storage_identifier and relative_file_paths; false without a readable metadata.yaml.
bool read_metadata(const std::string& folder, std::string* storage, std::vector<std::string>* files,
                   std::string* error);

}  // namespace roadwork::bag
