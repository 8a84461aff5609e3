// rosbag2's sqlite3 storage: tables topics(id, name, type, serialization_format,
// offered_qos_profiles[, type_description_hash]) and messages(id, topic_id, timestamp, data),
// read in timestamp order. Writes the Humble-era schema (with the schema and metadata tables
// empty of anything but the version) in transactions of at most 1000 messages, so a recorder that
// dies loses at most the open transaction.
#include <sqlite3.h>

#include <algorithm>
#include <map>

#include "storage.h"

namespace roadwork::bag {

namespace {

class Sqlite3Reader : public Reader {
 public:
  ~Sqlite3Reader() override {
    if (stmt_) sqlite3_finalize(stmt_);
    if (db_) sqlite3_close(db_);
  }

  bool open(const std::string& file, std::string* error) {
    file_ = file;
    if (sqlite3_open_v2(file.c_str(), &db_, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK)
      return fail(error, "cannot open: " + std::string(db_ ? sqlite3_errmsg(db_) : "out of memory"));
    sqlite3_busy_timeout(db_, 2000);
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db_, "SELECT id, name, type, serialization_format, offered_qos_profiles FROM topics ORDER BY id",
                           -1, &st, nullptr) != SQLITE_OK)
      return fail(error, "not a rosbag2 sqlite3 file (no topics table): " + std::string(sqlite3_errmsg(db_)));
    int rc;
    while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
      TopicInfo t;
      const std::int64_t id = sqlite3_column_int64(st, 0);
      t.name = text(st, 1);
      t.type = text(st, 2);
      t.serialization_format = text(st, 3);
      t.offered_qos_profiles = text(st, 4);
      index_[id] = static_cast<int>(summary_.topics.size());
      summary_.topics.push_back(t);
    }
    sqlite3_finalize(st);
    if (rc != SQLITE_DONE) return fail(error, "reading topics: " + std::string(sqlite3_errmsg(db_)));
    // Counts and time range, for summary() (ros2 bag info's figures).
    if (sqlite3_prepare_v2(db_, "SELECT topic_id, COUNT(*), MIN(timestamp), MAX(timestamp) FROM messages GROUP BY topic_id",
                           -1, &st, nullptr) != SQLITE_OK)
      return fail(error, "not a rosbag2 sqlite3 file (no messages table): " + std::string(sqlite3_errmsg(db_)));
    bool any = false;
    while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
      auto it = index_.find(sqlite3_column_int64(st, 0));
      const auto n = static_cast<std::uint64_t>(sqlite3_column_int64(st, 1));
      if (it != index_.end()) summary_.topics[it->second].message_count = n;
      summary_.message_count += n;
      const std::int64_t t0 = sqlite3_column_int64(st, 2), t1 = sqlite3_column_int64(st, 3);
      summary_.start_ns = any ? std::min(summary_.start_ns, t0) : t0;
      summary_.end_ns = any ? std::max(summary_.end_ns, t1) : t1;
      any = true;
    }
    sqlite3_finalize(st);
    if (rc != SQLITE_DONE) return fail(error, "reading messages: " + std::string(sqlite3_errmsg(db_)));
    if (sqlite3_prepare_v2(db_, "SELECT topic_id, timestamp, data, id FROM messages ORDER BY timestamp, id", -1, &stmt_,
                           nullptr) != SQLITE_OK)
      return fail(error, "reading messages: " + std::string(sqlite3_errmsg(db_)));
    summary_.path = file;
    summary_.storage = Storage::kSqlite3;
    return true;
  }

  const std::vector<TopicInfo>& topics() const override { return summary_.topics; }
  const BagSummary& summary() const override { return summary_; }
  const std::string& error() const override { return error_; }

  void only_topics(const std::vector<int>& topics) override {
    // The query again, from where it stands, with a topic_id IN (...) that spares sqlite the
    // blobs of the other topics.
    std::string ids;
    for (const auto& [id, index] : index_)
      if (std::find(topics.begin(), topics.end(), index) != topics.end()) ids += (ids.empty() ? "" : ",") + std::to_string(id);
    if (topics.empty() || !stmt_) return;
    sqlite3_finalize(stmt_);
    stmt_ = nullptr;
    const std::string sql = "SELECT topic_id, timestamp, data, id FROM messages WHERE topic_id IN (" +
                            (ids.empty() ? std::string("-1") : ids) + ") ORDER BY timestamp, id";
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &stmt_, nullptr) != SQLITE_OK)
      error_ = file_ + ": reading messages: " + sqlite3_errmsg(db_);
  }

  bool next(Message* m) override {
    if (!stmt_ || !error_.empty()) return false;
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_DONE) return false;
    if (rc != SQLITE_ROW) {
      error_ = file_ + ": reading a message: " + sqlite3_errmsg(db_);
      return false;
    }
    auto it = index_.find(sqlite3_column_int64(stmt_, 0));
    if (it == index_.end()) {
      error_ = file_ + ": message row " + std::to_string(sqlite3_column_int64(stmt_, 3)) + " names topic id " +
               std::to_string(sqlite3_column_int64(stmt_, 0)) + ", which the topics table lacks";
      return false;
    }
    m->topic = it->second;
    m->time_ns = sqlite3_column_int64(stmt_, 1);
    const auto* p = static_cast<const std::uint8_t*>(sqlite3_column_blob(stmt_, 2));
    const int n = sqlite3_column_bytes(stmt_, 2);
    m->data.assign(p, p + (p ? n : 0));
    return true;
  }

 private:
  static std::string text(sqlite3_stmt* st, int col) {
    const unsigned char* t = sqlite3_column_text(st, col);
    return t ? reinterpret_cast<const char*>(t) : "";
  }
  bool fail(std::string* error, const std::string& what) {
    *error = file_ + ": " + what;
    return false;
  }

  std::string file_;
  sqlite3* db_ = nullptr;
  sqlite3_stmt* stmt_ = nullptr;
  std::map<std::int64_t, int> index_;
  BagSummary summary_;
  std::string error_;
};

class Sqlite3Writer : public Writer {
 public:
  ~Sqlite3Writer() override {
    if (db_) close();
  }

  bool open(const std::string& folder, const std::string& file, std::string* error) {
    folder_ = folder;
    file_name_ = file;
    path_ = folder + "/" + file;
    if (sqlite3_open_v2(path_.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) != SQLITE_OK) {
      *error = path_ + ": cannot create: " + (db_ ? sqlite3_errmsg(db_) : "out of memory");
      return false;
    }
    const char* schema =
        "PRAGMA journal_mode=WAL;"
        "CREATE TABLE schema(schema_version INTEGER PRIMARY KEY, ros_distro TEXT NOT NULL);"
        "INSERT INTO schema VALUES (3, 'humble');"
        "CREATE TABLE metadata(id INTEGER PRIMARY KEY, metadata_version INTEGER NOT NULL, metadata TEXT NOT NULL);"
        "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL,"
        " serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);"
        "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp INTEGER NOT NULL,"
        " data BLOB NOT NULL);"
        "CREATE INDEX timestamp_idx ON messages (timestamp ASC);";
    if (!exec(schema) ||
        sqlite3_prepare_v2(db_, "INSERT INTO messages (topic_id, timestamp, data) VALUES (?, ?, ?)", -1, &insert_,
                           nullptr) != SQLITE_OK) {
      *error = error_.empty() ? path_ + ": " + sqlite3_errmsg(db_) : error_;
      return false;
    }
    summary_.storage = Storage::kSqlite3;
    summary_.path = path_;
    return true;
  }

  int add_topic(const TopicInfo& t) override {
    sqlite3_stmt* st = nullptr;
    const int id = static_cast<int>(summary_.topics.size()) + 1;
    if (sqlite3_prepare_v2(db_, "INSERT INTO topics VALUES (?, ?, ?, ?, ?)", -1, &st, nullptr) != SQLITE_OK) {
      error_ = path_ + ": " + sqlite3_errmsg(db_);
      return -1;
    }
    sqlite3_bind_int(st, 1, id);
    sqlite3_bind_text(st, 2, t.name.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(st, 3, t.type.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(st, 4, t.serialization_format.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(st, 5, t.offered_qos_profiles.c_str(), -1, SQLITE_TRANSIENT);
    const int rc = sqlite3_step(st);
    sqlite3_finalize(st);
    if (rc != SQLITE_DONE) {
      error_ = path_ + ": adding topic " + t.name + ": " + sqlite3_errmsg(db_);
      return -1;
    }
    summary_.topics.push_back(t);
    summary_.topics.back().message_count = 0;
    return id - 1;
  }

  bool write(int topic, std::int64_t time_ns, const std::uint8_t* data, size_t size) override {
    if (!db_ || topic < 0 || topic >= static_cast<int>(summary_.topics.size())) {
      error_ = path_ + ": write to an unknown topic index " + std::to_string(topic);
      return false;
    }
    if (in_tx_ == 0 && !exec("BEGIN")) return false;
    sqlite3_reset(insert_);
    sqlite3_bind_int(insert_, 1, topic + 1);
    sqlite3_bind_int64(insert_, 2, time_ns);
    sqlite3_bind_blob(insert_, 3, data, static_cast<int>(size), SQLITE_STATIC);
    if (sqlite3_step(insert_) != SQLITE_DONE) {
      error_ = path_ + ": writing a message on " + summary_.topics[topic].name + ": " + sqlite3_errmsg(db_);
      return false;
    }
    if (++in_tx_ >= 1000) {
      if (!exec("COMMIT")) return false;
      in_tx_ = 0;
    }
    summary_.count(topic, time_ns);
    return true;
  }

  bool close() override {
    if (!db_) return error_.empty();
    bool ok = true;
    if (in_tx_ > 0) ok = exec("COMMIT");
    in_tx_ = 0;
    if (insert_) sqlite3_finalize(insert_);
    insert_ = nullptr;
    ok = exec("PRAGMA wal_checkpoint(TRUNCATE); PRAGMA journal_mode=DELETE;") && ok;
    sqlite3_close(db_);
    db_ = nullptr;
    return ok && write_metadata(folder_, summary_, file_name_, &error_);
  }

  const std::string& error() const override { return error_; }

 private:
  bool exec(const char* sql) {
    char* msg = nullptr;
    if (sqlite3_exec(db_, sql, nullptr, nullptr, &msg) == SQLITE_OK) return true;
    error_ = path_ + ": " + (msg ? msg : "sqlite error");
    sqlite3_free(msg);
    return false;
  }

  std::string folder_, file_name_, path_;
  sqlite3* db_ = nullptr;
  sqlite3_stmt* insert_ = nullptr;
  int in_tx_ = 0;
  BagSummary summary_;
  std::string error_;
};

}  // namespace

std::unique_ptr<Reader> open_sqlite3(const std::string& file, std::string* error) {
  auto r = std::make_unique<Sqlite3Reader>();
  if (!r->open(file, error)) return nullptr;
  return r;
}

std::unique_ptr<Writer> create_sqlite3(const std::string& folder, const std::string& file, std::string* error) {
  auto w = std::make_unique<Sqlite3Writer>();
  if (!w->open(folder, file, error)) return nullptr;
  return w;
}

}  // namespace roadwork::bag
