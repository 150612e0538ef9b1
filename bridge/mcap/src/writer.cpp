#include "milepost/mcap/writer.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "milepost/mcap/codec.hpp"

namespace milepost::mcap {

Writer::Writer(const std::string& path, WriterOptions options) : options_(std::move(options)), path_(path) {
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) throw std::runtime_error("cannot create " + path + ": " + std::strerror(errno));
  write_bytes(Bytes(kMagic, kMagic + kMagicSize));
  write_record(Header{options_.profile, options_.library});
}

Writer::~Writer() {
  try {
    close();
  } catch (...) {
    // A destructor must not throw; call close() to see the error.
  }
}

void Writer::require_open(const char* what) const {
  if (file_ == nullptr) throw std::logic_error(std::string("mcap::Writer::") + what + " after close()");
}

void Writer::write_bytes(const Bytes& bytes) {
  if (!bytes.empty() && std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) {
    throw std::runtime_error("cannot write " + path_ + ": " + std::strerror(errno));
  }
  position_ += bytes.size();
  if (in_data_section_) {
    if (options_.data_section_crc) data_crc_.update(bytes.data(), bytes.size());
  } else {
    summary_crc_.update(bytes.data(), bytes.size());
  }
}

void Writer::write_record(const Record& record) {
  Bytes out;
  append_record(out, record);
  write_bytes(out);
}

void Writer::add_to_chunk(const Record& record) { append_record(chunk_, record); }

uint16_t Writer::add_schema(const std::string& name, const std::string& encoding, const Bytes& data) {
  uint16_t id = 1;
  while (schemas_.count(id) != 0) {
    if (id == UINT16_MAX) throw std::length_error("mcap::Writer: no schema id left");
    ++id;
  }
  return add_schema(Schema{id, name, encoding, data});
}

uint16_t Writer::add_schema(const Schema& schema) {
  require_open("add_schema");
  if (schema.id == 0) throw std::invalid_argument("mcap::Writer: schema id 0 is reserved");
  if (schemas_.count(schema.id) != 0) {
    throw std::invalid_argument("mcap::Writer: schema id " + std::to_string(schema.id) + " already used");
  }
  schemas_[schema.id] = schema;
  schema_order_.push_back(schema.id);
  ++stats_.schema_count;
  if (options_.use_chunks) {
    add_to_chunk(schema);
  } else {
    write_record(schema);
  }
  return schema.id;
}

uint16_t Writer::add_channel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                             const KeyValueMap& metadata) {
  uint16_t id = 1;
  while (channels_.count(id) != 0) {
    if (id == UINT16_MAX) throw std::length_error("mcap::Writer: no channel id left");
    ++id;
  }
  return add_channel(Channel{id, schema_id, topic, message_encoding, metadata});
}

uint16_t Writer::add_channel(const Channel& channel) {
  require_open("add_channel");
  if (channel.schema_id != 0 && schemas_.count(channel.schema_id) == 0) {
    throw std::invalid_argument("mcap::Writer: channel '" + channel.topic + "' names unknown schema " +
                                std::to_string(channel.schema_id));
  }
  if (channels_.count(channel.id) != 0) {
    throw std::invalid_argument("mcap::Writer: channel id " + std::to_string(channel.id) + " already used");
  }
  channels_[channel.id] = channel;
  channel_order_.push_back(channel.id);
  ++stats_.channel_count;
  if (options_.use_chunks) {
    add_to_chunk(channel);
  } else {
    write_record(channel);
  }
  return channel.id;
}

void Writer::write(const Message& message) {
  require_open("write");
  if (channels_.count(message.channel_id) == 0) {
    throw std::invalid_argument("mcap::Writer: message on unknown channel " + std::to_string(message.channel_id));
  }
  if (stats_.message_count == 0) {
    stats_.message_start_time = stats_.message_end_time = message.log_time;
  } else {
    stats_.message_start_time = std::min(stats_.message_start_time, message.log_time);
    stats_.message_end_time = std::max(stats_.message_end_time, message.log_time);
  }
  ++stats_.message_count;
  ++stats_.channel_message_counts[message.channel_id];
  if (!options_.use_chunks) {
    write_record(message);
    return;
  }
  if (!chunk_has_messages_) {
    chunk_start_ = chunk_end_ = message.log_time;
    chunk_has_messages_ = true;
  } else {
    chunk_start_ = std::min(chunk_start_, message.log_time);
    chunk_end_ = std::max(chunk_end_, message.log_time);
  }
  auto& index = chunk_indexes_by_channel_[message.channel_id];
  index.channel_id = message.channel_id;
  index.records.emplace_back(message.log_time, chunk_.size());
  add_to_chunk(message);
  if (chunk_.size() >= options_.chunk_size) close_chunk();
}

void Writer::write_attachment(const Attachment& attachment) {
  require_open("write_attachment");
  Attachment a = attachment;
  Bytes content = encode_content(a);
  a.crc = options_.attachment_crc ? crc32(content.data(), attachment_crc_span(a)) : 0;
  const uint64_t offset = position_;
  Bytes out;
  append_record(out, a);
  write_bytes(out);
  flush_file();
  ++stats_.attachment_count;
  if (options_.attachment_indexes) {
    attachment_indexes_.push_back(
        {offset, out.size(), a.log_time, a.create_time, a.data.size(), a.name, a.media_type});
  }
}

void Writer::write_metadata(const Metadata& metadata) {
  require_open("write_metadata");
  const uint64_t offset = position_;
  Bytes out;
  append_record(out, metadata);
  write_bytes(out);
  flush_file();
  ++stats_.metadata_count;
  if (options_.metadata_indexes) metadata_indexes_.push_back({offset, out.size(), metadata.name});
}

void Writer::close_chunk() {
  if (chunk_.empty()) return;
  Chunk chunk;
  chunk.message_start_time = chunk_has_messages_ ? chunk_start_ : 0;
  chunk.message_end_time = chunk_has_messages_ ? chunk_end_ : 0;
  chunk.uncompressed_size = chunk_.size();
  chunk.uncompressed_crc = options_.chunk_crc ? crc32(chunk_.data(), chunk_.size()) : 0;
  chunk.compression = compression_name(options_.compression);
  chunk.records = compress(options_.compression, chunk_.data(), chunk_.size(), options_.compression_level);

  ChunkIndex index;
  index.message_start_time = chunk.message_start_time;
  index.message_end_time = chunk.message_end_time;
  index.chunk_start_offset = position_;
  index.compression = chunk.compression;
  index.compressed_size = chunk.records.size();
  index.uncompressed_size = chunk.uncompressed_size;
  write_record(chunk);
  index.chunk_length = position_ - index.chunk_start_offset;
  if (options_.message_indexes) {
    const uint64_t start = position_;
    for (const auto& [channel_id, message_index] : chunk_indexes_by_channel_) {
      index.message_index_offsets[channel_id] = position_;
      write_record(message_index);
    }
    index.message_index_length = position_ - start;
  }
  if (options_.chunk_indexes) chunk_indexes_.push_back(std::move(index));
  ++stats_.chunk_count;
  flush_file();

  chunk_.clear();
  chunk_has_messages_ = false;
  chunk_start_ = chunk_end_ = 0;
  chunk_indexes_by_channel_.clear();
}

void Writer::flush_file() {
  if (std::fflush(file_) != 0) throw std::runtime_error("cannot write " + path_ + ": " + std::strerror(errno));
}

void Writer::flush() {
  require_open("flush");
  close_chunk();
  flush_file();
}

void Writer::write_summary() {
  const uint64_t summary_start = position_;
  std::vector<SummaryOffset> groups;
  auto group = [&](Opcode opcode, auto&& write_group) {
    const uint64_t start = position_;
    write_group();
    if (position_ != start) groups.push_back({static_cast<uint8_t>(opcode), start, position_ - start});
  };
  if (options_.repeat_schemas) {
    group(Opcode::Schema, [&] {
      for (uint16_t id : schema_order_) write_record(schemas_.at(id));
    });
  }
  if (options_.repeat_channels) {
    group(Opcode::Channel, [&] {
      for (uint16_t id : channel_order_) write_record(channels_.at(id));
    });
  }
  if (options_.statistics) group(Opcode::Statistics, [&] { write_record(stats_); });
  group(Opcode::MetadataIndex, [&] {
    for (const auto& r : metadata_indexes_) write_record(r);
  });
  group(Opcode::AttachmentIndex, [&] {
    for (const auto& r : attachment_indexes_) write_record(r);
  });
  group(Opcode::ChunkIndex, [&] {
    for (const auto& r : chunk_indexes_) write_record(r);
  });
  const bool has_summary = position_ != summary_start;

  uint64_t summary_offset_start = 0;
  if (options_.summary_offsets && !groups.empty()) {
    summary_offset_start = position_;
    for (const auto& g : groups) write_record(g);
  }

  Footer footer{has_summary ? summary_start : 0, summary_offset_start, 0};
  // The summary CRC runs through the Footer's summary_offset_start field.
  Bytes footer_bytes;
  append_record(footer_bytes, footer);
  if (options_.summary_crc) {
    summary_crc_.update(footer_bytes.data(), footer_bytes.size() - 4);
    footer.summary_crc = summary_crc_.value();
  }
  write_record(footer);
}

void Writer::close() {
  if (file_ == nullptr) return;
  try {
    close_chunk();
    const uint32_t data_crc = options_.data_section_crc ? data_crc_.value() : 0;
    in_data_section_ = false;
    write_record(DataEnd{data_crc});
    summary_crc_.reset();
    write_summary();
    write_bytes(Bytes(kMagic, kMagic + kMagicSize));
  } catch (...) {
    std::fclose(file_);
    file_ = nullptr;
    throw;
  }
  std::FILE* f = file_;
  file_ = nullptr;
  if (std::fclose(f) != 0) throw std::runtime_error("cannot write " + path_ + ": " + std::strerror(errno));
}

}  // namespace milepost::mcap
