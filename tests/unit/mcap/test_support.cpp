#include "test_support.hpp"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <type_traits>

namespace milepost::mcap::test {

namespace fs = std::filesystem;

fs::path data_dir() {
  const fs::path dir = fs::path(MILEPOST_SOURCE_DIR) / ".." / "shared" / "data" / "mcap";
  if (!fs::is_directory(dir)) {
    throw std::runtime_error("shared test data missing: " + dir.lexically_normal().string() +
                             " does not exist (the tests read ../shared/data beside the checkout)");
  }
  return dir;
}

std::vector<fs::path> mcap_files(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file() && e.path().extension() == ".mcap") out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

Bytes read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path.string());
  return Bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void write_file(const fs::path& path, const Bytes& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

Json Json::string(std::string s) {
  Json j;
  j.kind = Kind::String;
  j.text = std::move(s);
  return j;
}
Json Json::array(std::vector<Json> items) {
  Json j;
  j.kind = Kind::Array;
  j.items = std::move(items);
  return j;
}
Json Json::object(std::map<std::string, Json> members) {
  Json j;
  j.kind = Kind::Object;
  j.members = std::move(members);
  return j;
}

const Json& Json::operator[](const std::string& key) const {
  auto it = members.find(key);
  if (kind != Kind::Object || it == members.end()) throw std::runtime_error("JSON has no member '" + key + "'");
  return it->second;
}

bool Json::operator==(const Json& o) const {
  return kind == o.kind && text == o.text && items == o.items && members == o.members;
}

std::string Json::dump() const {
  switch (kind) {
    case Kind::Null: return "null";
    case Kind::Bool:
    case Kind::Number: return text;
    case Kind::String: return "\"" + text + "\"";
    case Kind::Array: {
      std::string s = "[";
      for (size_t i = 0; i < items.size(); ++i) s += (i ? "," : "") + items[i].dump();
      return s + "]";
    }
    case Kind::Object: {
      std::string s = "{";
      bool first = true;
      for (const auto& [k, v] : members) {
        s += (first ? "\"" : ",\"") + k + "\":" + v.dump();
        first = false;
      }
      return s + "}";
    }
  }
  return "";
}

namespace {

class JsonParser {
 public:
  explicit JsonParser(const std::string& s) : s_(s) {}
  Json parse() {
    Json v = value();
    space();
    if (pos_ != s_.size()) fail("trailing characters");
    return v;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error("bad JSON at character " + std::to_string(pos_) + ": " + what);
  }
  void space() {
    while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
  }
  char peek() {
    space();
    if (pos_ >= s_.size()) fail("unexpected end");
    return s_[pos_];
  }
  void expect(char c) {
    if (peek() != c) fail(std::string("expected '") + c + "'");
    ++pos_;
  }
  std::string string_body() {
    expect('"');
    std::string out;
    while (true) {
      if (pos_ >= s_.size()) fail("unterminated string");
      char c = s_[pos_++];
      if (c == '"') return out;
      if (c != '\\') {
        out += c;
        continue;
      }
      if (pos_ >= s_.size()) fail("unterminated escape");
      c = s_[pos_++];
      switch (c) {
        case 'n': out += '\n'; break;
        case 't': out += '\t'; break;
        case 'r': out += '\r'; break;
        case 'b': out += '\b'; break;
        case 'f': out += '\f'; break;
        case 'u': {
          if (pos_ + 4 > s_.size()) fail("short \\u escape");
          const unsigned code = static_cast<unsigned>(std::stoul(s_.substr(pos_, 4), nullptr, 16));
          pos_ += 4;
          if (code < 0x80) {
            out += static_cast<char>(code);
          } else if (code < 0x800) {
            out += static_cast<char>(0xC0 | (code >> 6));
            out += static_cast<char>(0x80 | (code & 0x3F));
          } else {
            out += static_cast<char>(0xE0 | (code >> 12));
            out += static_cast<char>(0x80 | ((code >> 6) & 0x3F));
            out += static_cast<char>(0x80 | (code & 0x3F));
          }
          break;
        }
        default: out += c;
      }
    }
  }
  Json value() {
    const char c = peek();
    if (c == '{') {
      ++pos_;
      Json j = Json::object({});
      if (peek() == '}') {
        ++pos_;
        return j;
      }
      while (true) {
        std::string k = string_body();
        expect(':');
        j.members[k] = value();
        if (peek() == ',') {
          ++pos_;
          continue;
        }
        expect('}');
        return j;
      }
    }
    if (c == '[') {
      ++pos_;
      Json j = Json::array({});
      if (peek() == ']') {
        ++pos_;
        return j;
      }
      while (true) {
        j.items.push_back(value());
        if (peek() == ',') {
          ++pos_;
          continue;
        }
        expect(']');
        return j;
      }
    }
    if (c == '"') return Json::string(string_body());
    Json j;
    for (const char* word : {"true", "false", "null"}) {
      if (s_.compare(pos_, std::strlen(word), word) == 0) {
        pos_ += std::strlen(word);
        j.kind = word[0] == 'n' ? Json::Kind::Null : Json::Kind::Bool;
        if (j.kind == Json::Kind::Bool) j.text = word;
        return j;
      }
    }
    const size_t start = pos_;
    while (pos_ < s_.size() && std::strchr("+-0123456789.eE", s_[pos_]) != nullptr) ++pos_;
    if (start == pos_) fail("unexpected character");
    j.kind = Json::Kind::Number;
    j.text = s_.substr(start, pos_ - start);
    return j;
  }

  const std::string& s_;
  size_t pos_ = 0;
};

Json str(uint64_t v) { return Json::string(std::to_string(v)); }
Json str(const std::string& v) { return Json::string(v); }
Json bytes(const Bytes& b) {
  std::vector<Json> items;
  items.reserve(b.size());
  for (uint8_t v : b) items.push_back(str(v));
  return Json::array(std::move(items));
}
Json map(const KeyValueMap& m) {
  std::map<std::string, Json> out;
  for (const auto& [k, v] : m) out[k] = str(v);
  return Json::object(std::move(out));
}
Json map(const std::map<uint16_t, uint64_t>& m) {
  std::map<std::string, Json> out;
  for (const auto& [k, v] : m) out[std::to_string(k)] = str(v);
  return Json::object(std::move(out));
}

}  // namespace

Json parse_json(const std::string& text) { return JsonParser(text).parse(); }

std::string ConformanceRecord::dump() const { return type + " " + Json::object(fields).dump(); }

ConformanceRecord to_conformance(const Record& record) {
  ConformanceRecord c;
  c.type = opcode_name(opcode_of(record));
  auto& f = c.fields;
  std::visit(
      [&](const auto& r) {
        using T = std::decay_t<decltype(r)>;
        if constexpr (std::is_same_v<T, Header>) {
          f = {{"profile", str(r.profile)}, {"library", str(r.library)}};
        } else if constexpr (std::is_same_v<T, Footer>) {
          f = {{"summary_start", str(r.summary_start)},
               {"summary_offset_start", str(r.summary_offset_start)},
               {"summary_crc", str(r.summary_crc)}};
        } else if constexpr (std::is_same_v<T, Schema>) {
          f = {{"id", str(r.id)}, {"name", str(r.name)}, {"encoding", str(r.encoding)}, {"data", bytes(r.data)}};
        } else if constexpr (std::is_same_v<T, Channel>) {
          f = {{"id", str(r.id)},
               {"schema_id", str(r.schema_id)},
               {"topic", str(r.topic)},
               {"message_encoding", str(r.message_encoding)},
               {"metadata", map(r.metadata)}};
        } else if constexpr (std::is_same_v<T, Message>) {
          f = {{"channel_id", str(r.channel_id)},
               {"sequence", str(r.sequence)},
               {"log_time", str(r.log_time)},
               {"publish_time", str(r.publish_time)},
               {"data", bytes(r.data)}};
        } else if constexpr (std::is_same_v<T, Chunk>) {
          f = {{"message_start_time", str(r.message_start_time)},
               {"message_end_time", str(r.message_end_time)},
               {"uncompressed_size", str(r.uncompressed_size)},
               {"uncompressed_crc", str(r.uncompressed_crc)},
               {"compression", str(r.compression)},
               {"records", bytes(r.records)}};
        } else if constexpr (std::is_same_v<T, MessageIndex>) {
          std::vector<Json> entries;
          for (const auto& [t, o] : r.records) entries.push_back(Json::array({str(t), str(o)}));
          f = {{"channel_id", str(r.channel_id)}, {"records", Json::array(std::move(entries))}};
        } else if constexpr (std::is_same_v<T, ChunkIndex>) {
          f = {{"message_start_time", str(r.message_start_time)},
               {"message_end_time", str(r.message_end_time)},
               {"chunk_start_offset", str(r.chunk_start_offset)},
               {"chunk_length", str(r.chunk_length)},
               {"message_index_offsets", map(r.message_index_offsets)},
               {"message_index_length", str(r.message_index_length)},
               {"compression", str(r.compression)},
               {"compressed_size", str(r.compressed_size)},
               {"uncompressed_size", str(r.uncompressed_size)}};
        } else if constexpr (std::is_same_v<T, Attachment>) {
          // The suite leaves the crc out of its listing.
          f = {{"log_time", str(r.log_time)},
               {"create_time", str(r.create_time)},
               {"name", str(r.name)},
               {"media_type", str(r.media_type)},
               {"data", bytes(r.data)}};
        } else if constexpr (std::is_same_v<T, AttachmentIndex>) {
          f = {{"offset", str(r.offset)},         {"length", str(r.length)},
               {"log_time", str(r.log_time)},     {"create_time", str(r.create_time)},
               {"data_size", str(r.data_size)},   {"name", str(r.name)},
               {"media_type", str(r.media_type)}};
        } else if constexpr (std::is_same_v<T, Statistics>) {
          f = {{"message_count", str(r.message_count)},
               {"schema_count", str(r.schema_count)},
               {"channel_count", str(r.channel_count)},
               {"attachment_count", str(r.attachment_count)},
               {"metadata_count", str(r.metadata_count)},
               {"chunk_count", str(r.chunk_count)},
               {"message_start_time", str(r.message_start_time)},
               {"message_end_time", str(r.message_end_time)},
               {"channel_message_counts", map(r.channel_message_counts)}};
        } else if constexpr (std::is_same_v<T, Metadata>) {
          f = {{"name", str(r.name)}, {"metadata", map(r.metadata)}};
        } else if constexpr (std::is_same_v<T, MetadataIndex>) {
          f = {{"offset", str(r.offset)}, {"length", str(r.length)}, {"name", str(r.name)}};
        } else if constexpr (std::is_same_v<T, SummaryOffset>) {
          f = {{"group_opcode", str(r.group_opcode)},
               {"group_start", str(r.group_start)},
               {"group_length", str(r.group_length)}};
        } else if constexpr (std::is_same_v<T, DataEnd>) {
          f = {{"data_section_crc", str(r.data_section_crc)}};
        } else if constexpr (std::is_same_v<T, UnknownRecord>) {
          f = {{"opcode", str(r.opcode)}, {"content", bytes(r.content)}};
        }
      },
      record);
  return c;
}

std::vector<ConformanceRecord> conformance_records(const Json& file) {
  std::vector<ConformanceRecord> out;
  for (const Json& r : file["records"].items) {
    ConformanceRecord c;
    c.type = r["type"].text;
    for (const Json& pair : r["fields"].items) {
      if (pair.items.size() != 2) throw std::runtime_error("a conformance field is not a [name, value] pair");
      c.fields[pair.items[0].text] = pair.items[1];
    }
    out.push_back(std::move(c));
  }
  return out;
}

std::vector<std::string> conformance_features(const Json& file) {
  std::vector<std::string> out;
  for (const Json& f : file["meta"]["variant"]["features"].items) out.push_back(f.text);
  return out;
}

}  // namespace milepost::mcap::test
