// MCAP (https://mcap.dev/spec, version 0), written from the specification: no MCAP library is
// packaged for Debian 12. The writer emits Header, then per chunk (at most 1 MiB of records,
// compressed with zstd or lz4 frames or stored) the Schema, Channel and Message records, then
// Data End, a summary section (Schemas, Channels, Statistics, Chunk Indexes), Summary Offsets and
// the Footer. The reader reads the data section front to back, chunked or not, and checks every
// length against what is left, every chunk's CRC and decompressed size before it allocates.
#include <fcntl.h>
#include <lz4frame.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>
#include <zstd.h>

#include <array>
#include <cstdio>
#include <cstring>
#include <map>

#include "storage.h"

namespace roadwork::bag {

namespace {

constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
enum Op : std::uint8_t {
  kHeader = 0x01, kFooter = 0x02, kSchema = 0x03, kChannel = 0x04, kMessage = 0x05, kChunk = 0x06,
  kMessageIndex = 0x07, kChunkIndex = 0x08, kStatistics = 0x0B, kSummaryOffset = 0x0E, kDataEnd = 0x0F
};
constexpr std::uint64_t kMaxChunk = 1ull << 30;  // refuse to inflate a chunk beyond 1 GiB

// ---------------------------------------------------------------------------------- writing

struct Buf {
  std::vector<std::uint8_t> b;
  void u8(std::uint8_t v) { b.push_back(v); }
  void u16(std::uint16_t v) { raw(&v, 2); }
  void u32(std::uint32_t v) { raw(&v, 4); }
  void u64(std::uint64_t v) { raw(&v, 8); }  // the format is little endian, as this machine
  void raw(const void* p, size_t n) {
    const auto* c = static_cast<const std::uint8_t*>(p);
    b.insert(b.end(), c, c + n);
  }
  void str(const std::string& s) {
    u32(static_cast<std::uint32_t>(s.size()));
    raw(s.data(), s.size());
  }
  void bytes32(const std::string& s) { str(s); }
  void record(std::uint8_t op, const Buf& content) {
    u8(op);
    u64(content.b.size());
    raw(content.b.data(), content.b.size());
  }
};

class McapWriter : public Writer {
 public:
  ~McapWriter() override {
    if (f_) close();
  }

  bool open(const std::string& folder, const std::string& file, Compression c, std::string* error) {
    folder_ = folder;
    file_name_ = file;
    path_ = folder + "/" + file;
    compression_ = c;
    f_ = std::fopen(path_.c_str(), "wb");
    if (!f_) {
      *error = path_ + ": cannot create";
      return false;
    }
    Buf out, h;
    out.raw(kMagic, 8);
    h.str("ros2");
    h.str("roadwork");
    out.record(kHeader, h);
    if (!put(out)) {
      *error = error_;
      return false;
    }
    summary_.storage = Storage::kMcap;
    summary_.path = path_;
    summary_.compression = c == Compression::kZstd ? "zstd" : c == Compression::kLz4 ? "lz4" : "";
    return true;
  }

  int add_topic(const TopicInfo& t) override {
    const auto id = static_cast<std::uint16_t>(summary_.topics.size() + 1);
    Buf s, ch;
    s.u16(id);  // one schema per channel, same id
    s.str(t.type);
    s.str(t.schema_encoding);
    s.bytes32(t.schema);
    ch.u16(id);
    ch.u16(id);
    ch.str(t.name);
    ch.str(t.serialization_format);
    Buf meta;  // metadata map: offered_qos_profiles, as rosbag2 writes it
    meta.str("offered_qos_profiles");
    meta.str(t.offered_qos_profiles);
    ch.u32(static_cast<std::uint32_t>(meta.b.size()));
    ch.raw(meta.b.data(), meta.b.size());
    schemas_.record(kSchema, s);
    channels_.record(kChannel, ch);
    // Into the current chunk too, so that a reader of the data section alone knows them.
    chunk_.record(kSchema, s);
    chunk_.record(kChannel, ch);
    summary_.topics.push_back(t);
    summary_.topics.back().message_count = 0;
    return id - 1;
  }

  bool write(int topic, std::int64_t time_ns, const std::uint8_t* data, size_t size) override {
    if (!f_ || topic < 0 || topic >= static_cast<int>(summary_.topics.size())) {
      error_ = path_ + ": write to an unknown topic index " + std::to_string(topic);
      return false;
    }
    Buf m;
    m.u16(static_cast<std::uint16_t>(topic + 1));
    m.u32(static_cast<std::uint32_t>(summary_.topics[topic].message_count));
    m.u64(static_cast<std::uint64_t>(time_ns));
    m.u64(static_cast<std::uint64_t>(time_ns));
    m.raw(data, size);
    chunk_.record(kMessage, m);
    const auto t = static_cast<std::uint64_t>(time_ns);
    chunk_start_ = chunk_messages_ == 0 ? t : std::min(chunk_start_, t);
    chunk_end_ = chunk_messages_ == 0 ? t : std::max(chunk_end_, t);
    ++chunk_messages_;
    summary_.count(topic, time_ns);
    if (chunk_.b.size() >= (1u << 20)) return flush_chunk();
    return true;
  }

  bool close() override {
    if (!f_) return error_.empty();
    bool ok = flush_chunk();
    Buf out, de;
    de.u32(0);  // data section CRC not computed (0: "not available", allowed by the spec)
    out.record(kDataEnd, de);
    const std::uint64_t summary_start = offset_ + out.b.size();
    Buf summary;
    summary.raw(schemas_.b.data(), schemas_.b.size());
    const std::uint64_t channels_at = summary_start + summary.b.size();
    summary.raw(channels_.b.data(), channels_.b.size());
    const std::uint64_t stats_at = summary_start + summary.b.size();
    Buf st;
    st.u64(summary_.message_count);
    st.u16(static_cast<std::uint16_t>(summary_.topics.size()));
    st.u32(static_cast<std::uint32_t>(summary_.topics.size()));
    st.u32(0);  // attachments
    st.u32(0);  // metadata
    st.u32(chunks_);
    st.u64(static_cast<std::uint64_t>(summary_.start_ns));
    st.u64(static_cast<std::uint64_t>(summary_.end_ns));
    Buf counts;
    for (size_t i = 0; i < summary_.topics.size(); ++i) {
      counts.u16(static_cast<std::uint16_t>(i + 1));
      counts.u64(summary_.topics[i].message_count);
    }
    st.u32(static_cast<std::uint32_t>(counts.b.size()));
    st.raw(counts.b.data(), counts.b.size());
    summary.record(kStatistics, st);
    const std::uint64_t index_at = summary_start + summary.b.size();
    summary.raw(chunk_index_.b.data(), chunk_index_.b.size());
    const std::uint64_t offsets_at = summary_start + summary.b.size();
    Buf offsets;
    auto group = [&](std::uint8_t op, std::uint64_t at, std::uint64_t len) {
      if (len == 0) return;
      Buf so;
      so.u8(op);
      so.u64(at);
      so.u64(len);
      offsets.record(kSummaryOffset, so);
    };
    group(kSchema, summary_start, channels_at - summary_start);
    group(kChannel, channels_at, stats_at - channels_at);
    group(kStatistics, stats_at, index_at - stats_at);
    group(kChunkIndex, index_at, offsets_at - index_at);
    out.raw(summary.b.data(), summary.b.size());
    out.raw(offsets.b.data(), offsets.b.size());
    Buf footer;
    footer.u64(summary_start);
    footer.u64(offsets_at);
    footer.u32(0);  // summary CRC: not computed
    out.record(kFooter, footer);
    out.raw(kMagic, 8);
    ok = put(out) && ok;
    ok = std::fclose(f_) == 0 && ok;
    f_ = nullptr;
    if (!ok && error_.empty()) error_ = path_ + ": write failed";
    return ok && write_metadata(folder_, summary_, file_name_, &error_);
  }

  const std::string& error() const override { return error_; }

 private:
  bool put(const Buf& b) {
    if (std::fwrite(b.b.data(), 1, b.b.size(), f_) != b.b.size()) {
      error_ = path_ + ": write failed (disk full?)";
      return false;
    }
    offset_ += b.b.size();
    return true;
  }

  bool flush_chunk() {
    if (chunk_.b.empty()) return true;
    std::vector<std::uint8_t> packed;
    const std::vector<std::uint8_t>& raw = chunk_.b;
    std::string name;
    if (compression_ == Compression::kZstd) {
      packed.resize(ZSTD_compressBound(raw.size()));
      const size_t n = ZSTD_compress(packed.data(), packed.size(), raw.data(), raw.size(), 3);
      if (ZSTD_isError(n)) return fail("zstd: " + std::string(ZSTD_getErrorName(n)));
      packed.resize(n);
      name = "zstd";
    } else if (compression_ == Compression::kLz4) {
      packed.resize(LZ4F_compressFrameBound(raw.size(), nullptr));
      const size_t n = LZ4F_compressFrame(packed.data(), packed.size(), raw.data(), raw.size(), nullptr);
      if (LZ4F_isError(n)) return fail("lz4: " + std::string(LZ4F_getErrorName(n)));
      packed.resize(n);
      name = "lz4";
    }
    const std::vector<std::uint8_t>& body = name.empty() ? raw : packed;
    Buf c;
    c.u64(chunk_messages_ ? chunk_start_ : 0);
    c.u64(chunk_messages_ ? chunk_end_ : 0);
    c.u64(raw.size());
    c.u32(static_cast<std::uint32_t>(crc32(0L, raw.data(), static_cast<uInt>(raw.size()))));
    c.str(name);
    c.u64(body.size());
    c.raw(body.data(), body.size());
    Buf out;
    out.record(kChunk, c);
    const std::uint64_t at = offset_;
    if (!put(out)) return false;
    Buf ci;  // chunk index for the summary (no message indexes: they are optional)
    ci.u64(chunk_messages_ ? chunk_start_ : 0);
    ci.u64(chunk_messages_ ? chunk_end_ : 0);
    ci.u64(at);
    ci.u64(out.b.size());
    ci.u32(0);  // message index offsets: none
    ci.u64(0);  // message index length
    ci.str(name);
    ci.u64(body.size());
    ci.u64(raw.size());
    chunk_index_.record(kChunkIndex, ci);
    ++chunks_;
    chunk_.b.clear();
    chunk_messages_ = 0;
    return true;
  }

  bool fail(const std::string& what) {
    error_ = path_ + ": " + what;
    return false;
  }

  std::string folder_, file_name_, path_;
  std::FILE* f_ = nullptr;
  std::uint64_t offset_ = 0;
  Compression compression_ = Compression::kNone;
  Buf chunk_, schemas_, channels_, chunk_index_;
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0, chunk_messages_ = 0;
  std::uint32_t chunks_ = 0;
  BagSummary summary_;
  std::string error_;
};

// ---------------------------------------------------------------------------------- reading

// A bounds-checked view: every read says whether the bytes were there.
struct View {
  const std::uint8_t* p = nullptr;
  size_t n = 0;
  bool ok = true;
  template <class T>
  T get() {
    T v{};
    if (n < sizeof(T)) { ok = false; return v; }
    std::memcpy(&v, p, sizeof(T));
    p += sizeof(T);
    n -= sizeof(T);
    return v;
  }
  View take(std::uint64_t len) {
    View v;
    if (len > n) { ok = false; v.ok = false; return v; }
    v.p = p;
    v.n = static_cast<size_t>(len);
    p += len;
    n -= static_cast<size_t>(len);
    return v;
  }
  std::string str() {
    const auto len = get<std::uint32_t>();
    View v = take(len);
    return ok ? std::string(reinterpret_cast<const char*>(v.p), v.n) : std::string();
  }
};

class McapReader : public Reader {
 public:
  ~McapReader() override {
    if (base_) munmap(const_cast<std::uint8_t*>(base_), size_);
  }

  bool open(const std::string& file, std::string* error) {
    // Mapped, not read: a bag of camera frames is gigabytes, and the page cache has it already.
    file_ = file;
    const int fd = ::open(file.c_str(), O_RDONLY);
    if (fd < 0) return fail(error, "cannot open");
    struct stat st {};
    if (fstat(fd, &st) != 0) {
      ::close(fd);
      return fail(error, "cannot read its size");
    }
    size_ = static_cast<size_t>(st.st_size);
    if (size_ > 0) {
      void* p = mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd, 0);
      if (p == MAP_FAILED) {
        ::close(fd);
        return fail(error, "cannot map it into memory");
      }
      base_ = static_cast<const std::uint8_t*>(p);
      madvise(p, size_, MADV_SEQUENTIAL);
    }
    ::close(fd);
    if (size_ < 8 || std::memcmp(base_, kMagic, 8) != 0)
      return fail(error, size_ == 0 ? "empty file" : "not an MCAP file (bad magic)");
    summary_.path = file;
    summary_.storage = Storage::kMcap;
    summary_.bytes = size_;
    if (!read_summary()) {
      // No summary section with statistics (an unfinished file): one pass over the data for the
      // topics and counts, which also finds a truncated or corrupt file before the first message.
      summary_.topics.clear();
      summary_.message_count = 0;
      channels_.clear();
      schemas_.clear();
      top_ = View{base_ + 8, size_ - 8};
      skip_data_ = true;
      Message m;
      while (next(&m)) summary_.count(m.topic, m.time_ns);
      if (!error_.empty()) return fail(error, error_.substr(file_.size() + 2));
      skip_data_ = false;
    }
    top_ = View{base_ + 8, size_ - 8};
    inner_ = View{};
    counting_ = false;
    done_ = false;
    messages_ = 0;
    return true;
  }

  const std::vector<TopicInfo>& topics() const override { return summary_.topics; }
  const BagSummary& summary() const override { return summary_; }
  const std::string& error() const override { return error_; }
  void only_topics(const std::vector<int>& topics) override {
    wanted_.assign(topics.empty() ? 0 : summary_.topics.size(), 0);
    for (int t : topics)
      if (t >= 0 && t < static_cast<int>(wanted_.size())) wanted_[t] = 1;
  }

  bool next(Message* m) override {
    while (error_.empty()) {
      // Records of the chunk being read first, then the next record of the file.
      if (inner_.n > 0) {
        if (record(inner_, "chunk at byte " + std::to_string(chunk_at_), m)) return true;
        continue;
      }
      if (done_ || top_.n == 0) {
        if (!done_) error_ = file_ + ": ends without a footer (truncated?)";
        return false;
      }
      if (record(top_, "byte " + std::to_string(top_.p - base_), m)) return true;
    }
    return false;
  }

 private:
  // Topics and counts from the summary section (Schema, Channel and Statistics records), located
  // by the footer; false when the file has none, or none with statistics.
  bool read_summary() {
    constexpr size_t kFooterRecord = 1 + 8 + 8 + 8 + 4;
    if (size_ < 8 + kFooterRecord + 8 || std::memcmp(base_ + size_ - 8, kMagic, 8) != 0) return false;
    View footer{base_ + size_ - 8 - kFooterRecord, kFooterRecord};
    if (footer.get<std::uint8_t>() != kFooter || footer.get<std::uint64_t>() != 20) return false;
    const auto summary_start = footer.get<std::uint64_t>();
    const auto offsets_start = footer.get<std::uint64_t>();
    const size_t end = offsets_start ? static_cast<size_t>(offsets_start) : size_ - 8 - kFooterRecord;
    if (summary_start == 0 || summary_start < 8 || summary_start > end || end > size_) return false;
    View v{base_ + summary_start, end - static_cast<size_t>(summary_start)};
    bool stats = false;
    Message unused;
    while (v.ok && v.n > 0 && error_.empty()) {
      const std::uint8_t* at = v.p;
      if (v.n >= 9 && at[0] == kStatistics) {
        v.get<std::uint8_t>();
        View body = v.take(v.get<std::uint64_t>());
        summary_.message_count = body.get<std::uint64_t>();
        body.get<std::uint16_t>();
        body.get<std::uint32_t>();
        body.get<std::uint32_t>();
        body.get<std::uint32_t>();
        body.get<std::uint32_t>();
        summary_.start_ns = static_cast<std::int64_t>(body.get<std::uint64_t>());
        summary_.end_ns = static_cast<std::int64_t>(body.get<std::uint64_t>());
        View counts = body.take(body.get<std::uint32_t>());
        while (counts.ok && counts.n > 0) {
          const auto ch = counts.get<std::uint16_t>();
          const auto n = counts.get<std::uint64_t>();
          auto c = channels_.find(ch);
          if (counts.ok && c != channels_.end()) summary_.topics[c->second].message_count = n;
        }
        stats = body.ok && counts.ok;
        continue;
      }
      if (v.n >= 9 && (at[0] == kSchema || at[0] == kChannel)) {
        record(v, "summary byte " + std::to_string(at - base_), &unused);
        continue;
      }
      v.get<std::uint8_t>();
      v.take(v.get<std::uint64_t>());
    }
    if (!error_.empty() || !v.ok || !stats) {
      error_.clear();
      return false;
    }
    if (summary_.message_count == 0) summary_.start_ns = summary_.end_ns = 0;
    return true;
  }

  // Reads one record from `v`; true when it was a message (in *m).
  bool record(View& v, const std::string& where, Message* m) {
    const size_t at = static_cast<size_t>(v.p - base_);
    const auto op = v.get<std::uint8_t>();
    const auto len = v.get<std::uint64_t>();
    View body = v.take(len);
    if (!v.ok) return bad(where, "a record longer than what is left of the file (truncated?)");
    switch (op) {
      case kSchema: {
        const auto id = body.get<std::uint16_t>();
        std::string name = body.str(), enc = body.str(), text = body.str();
        if (!body.ok) return bad(where, "a malformed Schema record");
        schemas_[id] = {name, enc, text};
        return false;
      }
      case kChannel: {
        const auto id = body.get<std::uint16_t>();
        const auto schema = body.get<std::uint16_t>();
        std::string topic = body.str(), encoding = body.str();
        const auto meta_len = body.get<std::uint32_t>();
        View meta = body.take(meta_len);
        std::string qos;
        while (meta.ok && meta.n > 0) {
          std::string k = meta.str(), val = meta.str();
          if (k == "offered_qos_profiles") qos = val;
        }
        if (!body.ok || !meta.ok) return bad(where, "a malformed Channel record");
        if (channels_.count(id)) return false;  // repeated in the summary or another chunk
        if (counting_) {
          auto s = schemas_.find(schema);
          TopicInfo t;
          t.name = topic;
          t.serialization_format = encoding;
          t.offered_qos_profiles = qos;
          if (s != schemas_.end()) {
            t.type = s->second[0];
            t.schema_encoding = s->second[1];
            t.schema = s->second[2];
          }
          channels_[id] = static_cast<int>(summary_.topics.size());
          summary_.topics.push_back(t);
        } else {
          // Second pass: the topics are known; map this id as the first pass did.
          for (size_t i = 0; i < summary_.topics.size(); ++i)
            if (summary_.topics[i].name == topic) channels_[id] = static_cast<int>(i);
        }
        return false;
      }
      case kMessage: {
        const auto ch = body.get<std::uint16_t>();
        body.get<std::uint32_t>();  // sequence
        const auto log_time = body.get<std::uint64_t>();
        body.get<std::uint64_t>();  // publish time
        if (!body.ok) return bad(where, "a malformed Message record");
        auto c = channels_.find(ch);
        if (c != channels_.end() && !wanted_.empty() &&
            (c->second >= static_cast<int>(wanted_.size()) || !wanted_[c->second]))
          return false;  // a topic not asked for: passed over
        if (c == channels_.end())
          return bad(where, "message " + std::to_string(messages_) + " on channel " + std::to_string(ch) +
                                ", which no Channel record defined before it");
        m->topic = c->second;
        m->time_ns = static_cast<std::int64_t>(log_time);
        if (!skip_data_) m->data.assign(body.p, body.p + body.n);
        ++messages_;
        return true;
      }
      case kChunk: {
        body.get<std::uint64_t>();
        body.get<std::uint64_t>();
        const auto raw_size = body.get<std::uint64_t>();
        const auto crc = body.get<std::uint32_t>();
        const std::string comp = body.str();
        const auto rec_len = body.get<std::uint64_t>();
        View recs = body.take(rec_len);
        if (!body.ok) return bad(where, "a malformed Chunk record");
        if (raw_size > kMaxChunk) return bad(where, "a chunk of " + std::to_string(raw_size) + " bytes (limit 1 GiB)");
        chunk_at_ = at;
        if (counting_ && !comp.empty()) summary_.compression = comp;
        const std::uint8_t* records = chunk_.data();
        if (comp.empty()) {
          if (raw_size != recs.n) return bad(where, "a chunk whose size does not match its records");
          records = recs.p;  // read in place
        } else if (comp == "zstd") {
          chunk_.resize(static_cast<size_t>(raw_size));
          const size_t n = ZSTD_decompress(chunk_.data(), chunk_.size(), recs.p, recs.n);
          if (ZSTD_isError(n) || n != raw_size) return bad(where, "a zstd chunk that does not decompress");
        } else if (comp == "lz4") {
          chunk_.resize(static_cast<size_t>(raw_size));
          LZ4F_dctx* ctx = nullptr;
          if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION))) return bad(where, "lz4: no context");
          size_t dst = chunk_.size(), src = recs.n;
          const size_t r = LZ4F_decompress(ctx, chunk_.data(), &dst, recs.p, &src, nullptr);
          LZ4F_freeDecompressionContext(ctx);
          if (LZ4F_isError(r) || dst != raw_size) return bad(where, "an lz4 chunk that does not decompress");
        } else {
          return bad(where, "a chunk compressed with '" + comp + "' (this reader knows zstd and lz4)");
        }
        if (!comp.empty()) records = chunk_.data();
        const size_t n = static_cast<size_t>(raw_size);
        if (crc != 0 && crc32(0L, records, static_cast<uInt>(n)) != crc)
          return bad(where, "a chunk whose CRC does not match (corrupt)");
        inner_ = View{records, n};
        // The chunk's records are addressed from the chunk's own start for error messages.
        return false;
      }
      case kDataEnd:
        done_ = true;  // the summary section repeats what the data section said
        return false;
      case kFooter:
        done_ = true;
        return false;
      default:
        return false;  // Header, indexes, attachments, metadata, statistics: not needed to replay
    }
  }

  bool bad(const std::string& where, const std::string& what) {
    error_ = file_ + ": at " + where + ": " + what;
    return false;
  }
  bool fail(std::string* error, const std::string& what) {
    *error = file_ + ": " + what;
    return false;
  }

  std::string file_;
  const std::uint8_t* base_ = nullptr;  // the mapped file
  size_t size_ = 0;
  std::vector<std::uint8_t> chunk_;  // a decompressed chunk
  View top_, inner_;
  size_t chunk_at_ = 0;
  bool done_ = false, counting_ = true, skip_data_ = false;
  std::vector<char> wanted_;  // per topic; empty: all
  std::uint64_t messages_ = 0;
  std::map<std::uint16_t, std::array<std::string, 3>> schemas_;
  std::map<std::uint16_t, int> channels_;
  BagSummary summary_;
  std::string error_;
};

}  // namespace

std::unique_ptr<Reader> open_mcap(const std::string& file, std::string* error) {
  auto r = std::make_unique<McapReader>();
  if (!r->open(file, error)) return nullptr;
  return r;
}

std::unique_ptr<Writer> create_mcap(const std::string& folder, const std::string& file, Compression c,
                                    std::string* error) {
  auto w = std::make_unique<McapWriter>();
  if (!w->open(folder, file, c, error)) return nullptr;
  return w;
}

}  // namespace roadwork::bag
