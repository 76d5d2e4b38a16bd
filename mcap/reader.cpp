#include "mcap/reader.h"

#include <lz4frame.h>
#include <zstd.h>

#include <memory>
#include <stdexcept>

#include "mcap/bytes.h"
#include "mcap/crc32.h"
#include "sim/error.h"

namespace seatwin::mcap {

namespace {

using namespace bytes;

// bounded field reads inside one record's content; throws std::runtime_error naming the field
class Fields {
 public:
  explicit Fields(std::string_view c) : c_(c) {}
  template <class T>
  T Get(const char* field) {
    Need(sizeof(T), field);
    T v;
    std::memcpy(&v, c_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  std::string_view Block32(const char* field) { return Take(Get<std::uint32_t>(field), field); }
  std::string_view Block64(const char* field) { return Take(Get<std::uint64_t>(field), field); }
  std::string_view Rest() { return c_.substr(pos_); }
  std::size_t pos() const { return pos_; }

 private:
  void Need(std::uint64_t n, const char* field) const {
    if (n > c_.size() - pos_)
      throw std::runtime_error(std::string("field '") + field + "' needs " + std::to_string(n) + " bytes, " +
                               std::to_string(c_.size() - pos_) + " left in the record");
  }
  std::string_view Take(std::uint64_t n, const char* field) {
    Need(n, field);
    const auto v = c_.substr(pos_, n);
    pos_ += n;
    return v;
  }
  std::string_view c_;
  std::size_t pos_ = 0;
};

std::string Decompress(const std::string& compression, std::string_view data, std::uint64_t size) {
  if (compression.empty()) {
    if (data.size() != size) throw std::runtime_error("uncompressed chunk size differs from its records' length");
    return std::string(data);
  }
  if (size > (std::uint64_t{1} << 32)) throw std::runtime_error("chunk claims more than 4 GiB uncompressed");
  std::string out(size, '\0');
  if (compression == "zstd") {
    const std::size_t n = ZSTD_decompress(out.data(), out.size(), data.data(), data.size());
    if (ZSTD_isError(n) || n != size) throw std::runtime_error("zstd chunk does not decompress to its size");
    return out;
  }
  if (compression == "lz4") {
    LZ4F_dctx* ctx = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION))) throw std::runtime_error("lz4 context");
    std::unique_ptr<LZ4F_dctx, decltype(&LZ4F_freeDecompressionContext)> guard(ctx, LZ4F_freeDecompressionContext);
    std::size_t out_at = 0, in_at = 0;
    while (in_at < data.size()) {
      std::size_t out_n = out.size() - out_at, in_n = data.size() - in_at;
      const std::size_t r = LZ4F_decompress(ctx, out.data() + out_at, &out_n, data.data() + in_at, &in_n, nullptr);
      if (LZ4F_isError(r)) throw std::runtime_error(std::string("lz4 chunk: ") + LZ4F_getErrorName(r));
      out_at += out_n;
      in_at += in_n;
      if (r == 0) break;
      if (in_n == 0 && out_n == 0) throw std::runtime_error("lz4 chunk does not decompress to its size");
    }
    if (out_at != size) throw std::runtime_error("lz4 chunk does not decompress to its size");
    return out;
  }
  throw std::runtime_error("unknown chunk compression '" + compression + "'");
}

class Walker {
 public:
  Walker(McapFile* f, std::string file) : f_(f), file_(std::move(file)) {}
  void Run(std::string_view all);

 private:
  // the records of [begin, end) of `s`; returns the offset after the Footer (or end)
  std::size_t Records(std::string_view s, std::size_t begin, bool in_chunk, const std::string& chunk_where);
  void Record(std::uint8_t op, std::string_view content, const std::string& where, std::size_t at);
  // takes a chunk's uncompressed size from the file's budget (kMaxMcapExpansion), before its allocation
  void ClaimUnpacked(std::uint64_t size) {
    if (size > unpack_budget_)
      throw std::runtime_error(
          "chunks claim more than the limit kMcapUnpackFreeBytes + kMaxMcapExpansion x the "
          "file's size uncompressed (this one " +
          std::to_string(size) + " bytes)");
    unpack_budget_ -= size;
  }
  [[noreturn]] void Fail(const std::string& where, const std::string& what) const {
    throw sim::InputError(sim::FileLocation{file_}, "record at " + where + ": " + what);
  }
  McapFile* f_;
  std::string file_;
  std::map<std::uint16_t, std::pair<std::string, std::pair<std::string, std::string>>> schemas_;
  bool footer_ = false;
  std::uint32_t data_crc_ = 0;
  std::size_t data_end_at_ = 0;
  std::uint64_t unpack_budget_ = 0;  ///< the uncompressed bytes the chunks not yet read may still claim
};

void Walker::Run(std::string_view all) {
  if (all.size() < 16 || all.substr(0, 8) != kMagic)
    throw sim::InputError(sim::FileLocation{file_}, "byte 0: not an MCAP file (no leading magic)");
  unpack_budget_ = kMcapUnpackFreeBytes + kMaxMcapExpansion * all.size();  // (a file under 2^55 bytes)
  const std::size_t end = Records(all, 8, false, "");
  if (!footer_)
    throw sim::InputError(sim::FileLocation{file_}, "byte " + std::to_string(all.size()) +
                                                        ": the file ends without a Footer record (truncated?)");
  if (all.size() - end != 8 || all.substr(end) != kMagic)
    throw sim::InputError(sim::FileLocation{file_},
                          "byte " + std::to_string(end) + ": no trailing magic after the Footer");
  if (data_crc_ != 0 && ComputeCrc32(all.substr(0, data_end_at_)) != data_crc_)
    Fail("byte " + std::to_string(data_end_at_), "DataEnd: data section CRC mismatch");
}

std::size_t Walker::Records(std::string_view s, std::size_t at, bool in_chunk, const std::string& chunk_where) {
  while (at < s.size() && !footer_) {
    const std::string where = "byte " + std::to_string(at) + chunk_where;
    if (s.size() - at < 9) Fail(where, "a record header needs 9 bytes, " + std::to_string(s.size() - at) + " left");
    const auto op = static_cast<std::uint8_t>(s[at]);
    std::uint64_t len;
    std::memcpy(&len, s.data() + at + 1, 8);
    if (len > s.size() - at - 9)
      Fail(where, "opcode " + std::to_string(op) + " claims " + std::to_string(len) + " bytes, " +
                      std::to_string(s.size() - at - 9) + " left" + (in_chunk ? " in the chunk" : " in the file"));
    if (in_chunk && op != kSchema && op != kChannel && op != kMessage)
      Fail(where, "opcode " + std::to_string(op) + " is not allowed inside a chunk");
    try {
      Record(op, s.substr(at + 9, len), where, at);
    } catch (const std::runtime_error& e) {
      if (dynamic_cast<const sim::InputError*>(&e)) throw;
      Fail(where, std::string("opcode ") + std::to_string(op) + ": " + e.what());
    }
    at += 9 + len;
  }
  return at;
}

void Walker::Record(std::uint8_t op, std::string_view content, const std::string& where, std::size_t at) {
  Fields r(content);
  switch (op) {
    case kHeader: f_->profile = std::string(r.Block32("profile")); break;
    case kFooter: footer_ = true; break;
    case kDataEnd:
      data_crc_ = r.Get<std::uint32_t>("data_section_crc");
      data_end_at_ = at;
      break;
    case kSchema: {
      const auto id = r.Get<std::uint16_t>("id");
      const std::string name(r.Block32("name")), enc(r.Block32("encoding")), data(r.Block32("data"));
      schemas_[id] = {name, {enc, data}};
      break;
    }
    case kChannel: {
      McapChannel c;
      c.id = r.Get<std::uint16_t>("id");
      const auto schema = r.Get<std::uint16_t>("schema_id");
      c.topic = std::string(r.Block32("topic"));
      c.message_encoding = std::string(r.Block32("message_encoding"));
      r.Block32("metadata");
      if (schema != 0) {
        const auto s = schemas_.find(schema);
        if (s == schemas_.end())
          throw std::runtime_error("channel " + c.topic + " uses unknown schema " + std::to_string(schema));
        c.schema_name = s->second.first;
        c.schema_encoding = s->second.second.first;
        c.schema_text = s->second.second.second;
      }
      f_->channels[c.id] = c;
      break;
    }
    case kMessage: {
      McapMessage m;
      m.channel_id = r.Get<std::uint16_t>("channel_id");
      m.sequence = r.Get<std::uint32_t>("sequence");
      m.log_time_ns = r.Get<std::uint64_t>("log_time");
      r.Get<std::uint64_t>("publish_time");
      m.data = r.Rest();
      m.where = where;
      if (!f_->channels.count(m.channel_id))
        throw std::runtime_error("message on unknown channel " + std::to_string(m.channel_id));
      f_->messages.push_back(m);
      break;
    }
    case kChunk: {
      r.Get<std::uint64_t>("message_start_time");
      r.Get<std::uint64_t>("message_end_time");
      const auto size = r.Get<std::uint64_t>("uncompressed_size");
      const auto crc = r.Get<std::uint32_t>("uncompressed_crc");
      const std::string compression(r.Block32("compression"));
      const std::string_view stored = r.Block64("records");
      ClaimUnpacked(size);
      f_->storage.push_back(Decompress(compression, stored, size));
      const std::string& records = f_->storage.back();
      if (crc != 0 && ComputeCrc32(records) != crc) throw std::runtime_error("chunk CRC mismatch");
      Records(records, 0, true, " (chunk at " + where + ")");
      break;
    }
    case kAttachment: {
      r.Get<std::uint64_t>("log_time");
      r.Get<std::uint64_t>("create_time");
      const std::string name(r.Block32("name"));
      r.Block32("media_type");
      const std::string_view data = r.Block64("data");
      const std::size_t crc_at = r.pos();
      const auto crc = r.Get<std::uint32_t>("crc");
      if (crc != 0 && ComputeCrc32(content.substr(0, crc_at)) != crc)
        throw std::runtime_error("attachment CRC mismatch");
      f_->attachments[name] = std::string(data);
      break;
    }
    default: break;  // indexes, statistics, metadata: not needed to read the messages
  }
}

}  // namespace

McapFile ReadMcap(std::string bytes, const std::string& file_for_errors) {
  McapFile f;
  f.storage.push_back(std::move(bytes));
  Walker w(&f, file_for_errors);
  w.Run(f.storage.front());
  return f;
}

}  // namespace seatwin::mcap
