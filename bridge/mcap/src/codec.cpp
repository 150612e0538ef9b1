#include "milepost/mcap/codec.hpp"

#include <cstring>
#include <type_traits>

namespace milepost::mcap {

std::string opcode_name(uint8_t opcode) {
  static const char* const kNames[] = {nullptr,          "Header",         "Footer",     "Schema",
                                       "Channel",        "Message",        "Chunk",      "MessageIndex",
                                       "ChunkIndex",     "Attachment",     "AttachmentIndex",
                                       "Statistics",     "Metadata",       "MetadataIndex",
                                       "SummaryOffset",  "DataEnd"};
  if (opcode >= 1 && opcode <= 0x0F) return kNames[opcode];
  static const char kHex[] = "0123456789abcdef";
  return std::string("opcode 0x") + kHex[opcode >> 4] + kHex[opcode & 0xF];
}

uint8_t opcode_of(const Record& record) {
  return std::visit(
      [](const auto& r) -> uint8_t {
        using T = std::decay_t<decltype(r)>;
        if constexpr (std::is_same_v<T, Header>) return 0x01;
        if constexpr (std::is_same_v<T, Footer>) return 0x02;
        if constexpr (std::is_same_v<T, Schema>) return 0x03;
        if constexpr (std::is_same_v<T, Channel>) return 0x04;
        if constexpr (std::is_same_v<T, Message>) return 0x05;
        if constexpr (std::is_same_v<T, Chunk>) return 0x06;
        if constexpr (std::is_same_v<T, MessageIndex>) return 0x07;
        if constexpr (std::is_same_v<T, ChunkIndex>) return 0x08;
        if constexpr (std::is_same_v<T, Attachment>) return 0x09;
        if constexpr (std::is_same_v<T, AttachmentIndex>) return 0x0A;
        if constexpr (std::is_same_v<T, Statistics>) return 0x0B;
        if constexpr (std::is_same_v<T, Metadata>) return 0x0C;
        if constexpr (std::is_same_v<T, MetadataIndex>) return 0x0D;
        if constexpr (std::is_same_v<T, SummaryOffset>) return 0x0E;
        if constexpr (std::is_same_v<T, DataEnd>) return 0x0F;
        if constexpr (std::is_same_v<T, UnknownRecord>) return r.opcode;
      },
      record);
}

FormatError::FormatError(uint64_t offset, const std::string& message)
    : std::runtime_error(message), offset_(offset) {}

std::string RecordLocation::describe() const {
  if (!in_chunk) return "offset " + std::to_string(offset);
  return "offset " + std::to_string(offset) + " in the chunk at offset " + std::to_string(chunk_offset);
}

void put_u16(Bytes& out, uint16_t v) {
  out.push_back(static_cast<uint8_t>(v));
  out.push_back(static_cast<uint8_t>(v >> 8));
}
void put_u32(Bytes& out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<uint8_t>(v >> (8 * i)));
}
void put_u64(Bytes& out, uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<uint8_t>(v >> (8 * i)));
}
uint32_t get_u32(const uint8_t* p) {
  uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}
uint64_t get_u64(const uint8_t* p) {
  uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

namespace {

void put_bytes(Bytes& out, const void* data, size_t size) {
  const auto* p = static_cast<const uint8_t*>(data);
  out.insert(out.end(), p, p + size);
}
void put_string(Bytes& out, const std::string& s) {
  put_u32(out, static_cast<uint32_t>(s.size()));
  put_bytes(out, s.data(), s.size());
}
void put_bytes32(Bytes& out, const Bytes& b) {
  put_u32(out, static_cast<uint32_t>(b.size()));
  put_bytes(out, b.data(), b.size());
}
void put_bytes64(Bytes& out, const Bytes& b) {
  put_u64(out, b.size());
  put_bytes(out, b.data(), b.size());
}
// A map or array is prefixed with its length in bytes, known only after its entries are written.
template <typename F>
void put_sized(Bytes& out, F&& entries) {
  const size_t at = out.size();
  put_u32(out, 0);
  entries();
  const auto n = static_cast<uint32_t>(out.size() - at - 4);
  for (int i = 0; i < 4; ++i) out[at + i] = static_cast<uint8_t>(n >> (8 * i));
}
void put_string_map(Bytes& out, const KeyValueMap& m) {
  put_sized(out, [&] {
    for (const auto& [k, v] : m) {
      put_string(out, k);
      put_string(out, v);
    }
  });
}
void put_u16_u64_map(Bytes& out, const std::map<uint16_t, uint64_t>& m) {
  put_sized(out, [&] {
    for (const auto& [k, v] : m) {
      put_u16(out, k);
      put_u64(out, v);
    }
  });
}

void encode(Bytes& out, const Header& r) {
  put_string(out, r.profile);
  put_string(out, r.library);
}
void encode(Bytes& out, const Footer& r) {
  put_u64(out, r.summary_start);
  put_u64(out, r.summary_offset_start);
  put_u32(out, r.summary_crc);
}
void encode(Bytes& out, const Schema& r) {
  put_u16(out, r.id);
  put_string(out, r.name);
  put_string(out, r.encoding);
  put_bytes32(out, r.data);
}
void encode(Bytes& out, const Channel& r) {
  put_u16(out, r.id);
  put_u16(out, r.schema_id);
  put_string(out, r.topic);
  put_string(out, r.message_encoding);
  put_string_map(out, r.metadata);
}
void encode(Bytes& out, const Message& r) {
  put_u16(out, r.channel_id);
  put_u32(out, r.sequence);
  put_u64(out, r.log_time);
  put_u64(out, r.publish_time);
  put_bytes(out, r.data.data(), r.data.size());
}
void encode(Bytes& out, const Chunk& r) {
  put_u64(out, r.message_start_time);
  put_u64(out, r.message_end_time);
  put_u64(out, r.uncompressed_size);
  put_u32(out, r.uncompressed_crc);
  put_string(out, r.compression);
  put_bytes64(out, r.records);
}
void encode(Bytes& out, const MessageIndex& r) {
  put_u16(out, r.channel_id);
  put_sized(out, [&] {
    for (const auto& [t, o] : r.records) {
      put_u64(out, t);
      put_u64(out, o);
    }
  });
}
void encode(Bytes& out, const ChunkIndex& r) {
  put_u64(out, r.message_start_time);
  put_u64(out, r.message_end_time);
  put_u64(out, r.chunk_start_offset);
  put_u64(out, r.chunk_length);
  put_u16_u64_map(out, r.message_index_offsets);
  put_u64(out, r.message_index_length);
  put_string(out, r.compression);
  put_u64(out, r.compressed_size);
  put_u64(out, r.uncompressed_size);
}
void encode(Bytes& out, const Attachment& r) {
  put_u64(out, r.log_time);
  put_u64(out, r.create_time);
  put_string(out, r.name);
  put_string(out, r.media_type);
  put_bytes64(out, r.data);
  put_u32(out, r.crc);
}
void encode(Bytes& out, const AttachmentIndex& r) {
  put_u64(out, r.offset);
  put_u64(out, r.length);
  put_u64(out, r.log_time);
  put_u64(out, r.create_time);
  put_u64(out, r.data_size);
  put_string(out, r.name);
  put_string(out, r.media_type);
}
void encode(Bytes& out, const Statistics& r) {
  put_u64(out, r.message_count);
  put_u16(out, r.schema_count);
  put_u32(out, r.channel_count);
  put_u32(out, r.attachment_count);
  put_u32(out, r.metadata_count);
  put_u32(out, r.chunk_count);
  put_u64(out, r.message_start_time);
  put_u64(out, r.message_end_time);
  put_u16_u64_map(out, r.channel_message_counts);
}
void encode(Bytes& out, const Metadata& r) {
  put_string(out, r.name);
  put_string_map(out, r.metadata);
}
void encode(Bytes& out, const MetadataIndex& r) {
  put_u64(out, r.offset);
  put_u64(out, r.length);
  put_string(out, r.name);
}
void encode(Bytes& out, const SummaryOffset& r) {
  out.push_back(r.group_opcode);
  put_u64(out, r.group_start);
  put_u64(out, r.group_length);
}
void encode(Bytes& out, const DataEnd& r) { put_u32(out, r.data_section_crc); }
void encode(Bytes& out, const UnknownRecord& r) { put_bytes(out, r.content.data(), r.content.size()); }

// Reads the fields of one record's content, naming the record and field when one runs past the end.
class FieldReader {
 public:
  FieldReader(uint8_t opcode, const uint8_t* data, size_t size, const RecordLocation& where)
      : opcode_(opcode), data_(data), size_(size), where_(where) {}

  uint8_t u8(const char* field) { return *take(1, field); }
  uint16_t u16(const char* field) {
    const uint8_t* p = take(2, field);
    return static_cast<uint16_t>(p[0] | (p[1] << 8));
  }
  uint32_t u32(const char* field) { return get_u32(take(4, field)); }
  uint64_t u64(const char* field) { return get_u64(take(8, field)); }
  std::string string(const char* field) {
    const uint32_t n = u32(field);
    const uint8_t* p = take(n, field);
    return std::string(reinterpret_cast<const char*>(p), n);
  }
  Bytes bytes32(const char* field) {
    const uint32_t n = u32(field);
    const uint8_t* p = take(n, field);
    return Bytes(p, p + n);
  }
  Bytes bytes64(const char* field) {
    const uint64_t n = u64(field);
    const uint8_t* p = take(n, field);
    return Bytes(p, p + n);
  }
  Bytes rest() {
    const uint8_t* p = data_ + pos_;
    pos_ = size_;
    return Bytes(p, data_ + size_);
  }
  // A u32 byte length, then a sub-reader over exactly that many bytes.
  FieldReader sized(const char* field) {
    const uint32_t n = u32(field);
    const uint8_t* p = take(n, field);
    FieldReader sub(opcode_, p, n, where_);
    sub.field_prefix_ = field;
    return sub;
  }
  bool done() const { return pos_ >= size_; }
  KeyValueMap string_map(const char* field) {
    FieldReader sub = sized(field);
    KeyValueMap m;
    while (!sub.done()) {
      std::string k = sub.string(field);
      m[std::move(k)] = sub.string(field);
    }
    return m;
  }
  std::map<uint16_t, uint64_t> u16_u64_map(const char* field) {
    FieldReader sub = sized(field);
    std::map<uint16_t, uint64_t> m;
    while (!sub.done()) {
      const uint16_t k = sub.u16(field);
      m[k] = sub.u64(field);
    }
    return m;
  }

 private:
  const uint8_t* take(uint64_t n, const char* field) {
    if (n > size_ - pos_) {
      throw FormatError(where_.file_offset(),
                        "truncated " + opcode_name(opcode_) + " record at " + where_.describe() +
                            ": field '" + (field_prefix_ ? field_prefix_ : field) + "' needs " +
                            std::to_string(n) + " bytes, " + std::to_string(size_ - pos_) + " left");
    }
    const uint8_t* p = data_ + pos_;
    pos_ += static_cast<size_t>(n);
    return p;
  }

  uint8_t opcode_;
  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
  const RecordLocation& where_;
  const char* field_prefix_ = nullptr;
};

}  // namespace

Bytes encode_content(const Record& record) {
  Bytes out;
  std::visit([&](const auto& r) { encode(out, r); }, record);
  return out;
}

void append_record(Bytes& out, const Record& record) {
  out.push_back(opcode_of(record));
  const size_t at = out.size();
  put_u64(out, 0);
  std::visit([&](const auto& r) { encode(out, r); }, record);
  const uint64_t n = out.size() - at - 8;
  for (int i = 0; i < 8; ++i) out[at + i] = static_cast<uint8_t>(n >> (8 * i));
}

size_t attachment_crc_span(const Attachment& a) {
  return 8 + 8 + 4 + a.name.size() + 4 + a.media_type.size() + 8 + a.data.size();
}

Record parse_record(uint8_t opcode, const uint8_t* content, size_t size, const RecordLocation& where) {
  FieldReader f(opcode, content, size, where);
  switch (static_cast<Opcode>(opcode)) {
    case Opcode::Header: {
      Header r;
      r.profile = f.string("profile");
      r.library = f.string("library");
      return r;
    }
    case Opcode::Footer: {
      Footer r;
      r.summary_start = f.u64("summary_start");
      r.summary_offset_start = f.u64("summary_offset_start");
      r.summary_crc = f.u32("summary_crc");
      return r;
    }
    case Opcode::Schema: {
      Schema r;
      r.id = f.u16("id");
      r.name = f.string("name");
      r.encoding = f.string("encoding");
      r.data = f.bytes32("data");
      return r;
    }
    case Opcode::Channel: {
      Channel r;
      r.id = f.u16("id");
      r.schema_id = f.u16("schema_id");
      r.topic = f.string("topic");
      r.message_encoding = f.string("message_encoding");
      r.metadata = f.string_map("metadata");
      return r;
    }
    case Opcode::Message: {
      Message r;
      r.channel_id = f.u16("channel_id");
      r.sequence = f.u32("sequence");
      r.log_time = f.u64("log_time");
      r.publish_time = f.u64("publish_time");
      r.data = f.rest();
      return r;
    }
    case Opcode::Chunk: {
      Chunk r;
      r.message_start_time = f.u64("message_start_time");
      r.message_end_time = f.u64("message_end_time");
      r.uncompressed_size = f.u64("uncompressed_size");
      r.uncompressed_crc = f.u32("uncompressed_crc");
      r.compression = f.string("compression");
      r.records = f.bytes64("records");
      return r;
    }
    case Opcode::MessageIndex: {
      MessageIndex r;
      r.channel_id = f.u16("channel_id");
      FieldReader entries = f.sized("records");
      while (!entries.done()) {
        const uint64_t t = entries.u64("records");
        r.records.emplace_back(t, entries.u64("records"));
      }
      return r;
    }
    case Opcode::ChunkIndex: {
      ChunkIndex r;
      r.message_start_time = f.u64("message_start_time");
      r.message_end_time = f.u64("message_end_time");
      r.chunk_start_offset = f.u64("chunk_start_offset");
      r.chunk_length = f.u64("chunk_length");
      r.message_index_offsets = f.u16_u64_map("message_index_offsets");
      r.message_index_length = f.u64("message_index_length");
      r.compression = f.string("compression");
      r.compressed_size = f.u64("compressed_size");
      r.uncompressed_size = f.u64("uncompressed_size");
      return r;
    }
    case Opcode::Attachment: {
      Attachment r;
      r.log_time = f.u64("log_time");
      r.create_time = f.u64("create_time");
      r.name = f.string("name");
      r.media_type = f.string("media_type");
      r.data = f.bytes64("data");
      r.crc = f.u32("crc");
      return r;
    }
    case Opcode::AttachmentIndex: {
      AttachmentIndex r;
      r.offset = f.u64("offset");
      r.length = f.u64("length");
      r.log_time = f.u64("log_time");
      r.create_time = f.u64("create_time");
      r.data_size = f.u64("data_size");
      r.name = f.string("name");
      r.media_type = f.string("media_type");
      return r;
    }
    case Opcode::Statistics: {
      Statistics r;
      r.message_count = f.u64("message_count");
      r.schema_count = f.u16("schema_count");
      r.channel_count = f.u32("channel_count");
      r.attachment_count = f.u32("attachment_count");
      r.metadata_count = f.u32("metadata_count");
      r.chunk_count = f.u32("chunk_count");
      r.message_start_time = f.u64("message_start_time");
      r.message_end_time = f.u64("message_end_time");
      r.channel_message_counts = f.u16_u64_map("channel_message_counts");
      return r;
    }
    case Opcode::Metadata: {
      Metadata r;
      r.name = f.string("name");
      r.metadata = f.string_map("metadata");
      return r;
    }
    case Opcode::MetadataIndex: {
      MetadataIndex r;
      r.offset = f.u64("offset");
      r.length = f.u64("length");
      r.name = f.string("name");
      return r;
    }
    case Opcode::SummaryOffset: {
      SummaryOffset r;
      r.group_opcode = f.u8("group_opcode");
      r.group_start = f.u64("group_start");
      r.group_length = f.u64("group_length");
      return r;
    }
    case Opcode::DataEnd: {
      DataEnd r;
      r.data_section_crc = f.u32("data_section_crc");
      return r;
    }
  }
  UnknownRecord r;
  r.opcode = opcode;
  r.content.assign(content, content + size);
  return r;
}

}  // namespace milepost::mcap
