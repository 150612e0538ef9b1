#include "milepost/mcap/indexed_reader.hpp"

#include <algorithm>
#include <cstring>
#include <queue>
#include <set>
#include <tuple>

#include "milepost/mcap/codec.hpp"
#include "milepost/mcap/crc32.hpp"
#include "milepost/mcap/stream_reader.hpp"

namespace milepost::mcap {
namespace {

std::string at(uint64_t offset) { return "offset " + std::to_string(offset); }

// Reads and parses the one record at `offset`, which must fit in [offset, limit).
RecordEntry read_record_at(const ByteSource& source, uint64_t offset, uint64_t limit) {
  if (limit > source.size()) limit = source.size();
  if (offset > limit || limit - offset < kRecordPrefixSize) {
    throw FormatError(offset, "truncated record at " + at(offset) + ": needs " + std::to_string(kRecordPrefixSize) +
                                  " bytes, " + std::to_string(offset > limit ? 0 : limit - offset) + " left");
  }
  uint8_t prefix[kRecordPrefixSize];
  source.read(offset, prefix, kRecordPrefixSize);
  const uint64_t length = get_u64(prefix + 1);
  const uint64_t left = limit - offset - kRecordPrefixSize;
  if (length > left) {
    throw FormatError(offset, "truncated " + opcode_name(prefix[0]) + " record at " + at(offset) + ": needs " +
                                  std::to_string(length) + " bytes, " + std::to_string(left) + " left");
  }
  const Bytes content = source.read(offset + kRecordPrefixSize, static_cast<size_t>(length));
  const RecordLocation where{offset, false, 0};
  return {parse_record(prefix[0], content.data(), content.size(), where), where, kRecordPrefixSize + length};
}

template <typename T>
T read_expected(const ByteSource& source, uint64_t offset, uint64_t length, const char* what) {
  RecordEntry e = read_record_at(source, offset, offset + length);
  T* r = std::get_if<T>(&e.record);
  if (r == nullptr) {
    throw FormatError(offset, std::string("malformed index: ") + what + " points at " + at(offset) +
                                  ", which holds a " + opcode_name(opcode_of(e.record)) + " record");
  }
  return std::move(*r);
}

}  // namespace

IndexedReader::IndexedReader(const std::string& path) : IndexedReader(std::make_shared<FileSource>(path)) {}

IndexedReader::IndexedReader(std::shared_ptr<const ByteSource> source) : source_(std::move(source)) {
  const uint64_t size = source_->size();
  if (size < kMagicSize) {
    throw FormatError(0, "truncated file at offset 0: magic needs 8 bytes, " + std::to_string(size) + " left");
  }
  uint8_t magic[kMagicSize];
  source_->read(0, magic, kMagicSize);
  if (std::memcmp(magic, kMagic, kMagicSize) != 0) throw FormatError(0, "not an MCAP file: bad leading magic at offset 0");
  header_ = read_expected<Header>(*source_, kMagicSize, size - kMagicSize, "the file start");
  if (!read_summary()) scan();
}

void IndexedReader::learn(const Record& record) {
  if (const auto* s = std::get_if<Schema>(&record)) {
    if (s->id != 0) schemas_.emplace(s->id, *s);
  } else if (const auto* c = std::get_if<Channel>(&record)) {
    channels_.emplace(c->id, *c);
  }
}

bool IndexedReader::read_summary() {
  const uint64_t size = source_->size();
  if (size < kMagicSize + kFooterRecordSize + kMagicSize) return false;
  const uint64_t footer_offset = size - kMagicSize - kFooterRecordSize;
  uint8_t tail[kFooterRecordSize + kMagicSize];
  source_->read(footer_offset, tail, sizeof tail);
  if (std::memcmp(tail + kFooterRecordSize, kMagic, kMagicSize) != 0) return false;
  if (tail[0] != static_cast<uint8_t>(Opcode::Footer) || get_u64(tail + 1) != 20) return false;
  footer_ = std::get<Footer>(parse_record(tail[0], tail + kRecordPrefixSize, 20, {footer_offset, false, 0}));
  if (footer_.summary_start == 0) return false;
  if (footer_.summary_start > footer_offset || footer_.summary_start < kMagicSize) {
    throw FormatError(footer_offset, "malformed Footer at " + at(footer_offset) + ": summary_start " +
                                         std::to_string(footer_.summary_start) + " lies outside the file");
  }
  const Bytes summary = source_->read(footer_.summary_start, static_cast<size_t>(footer_offset - footer_.summary_start));
  if (footer_.summary_crc != 0) {
    Crc32 c;
    c.update(summary.data(), summary.size());
    c.update(tail, kRecordPrefixSize + 16);
    if (c.value() != footer_.summary_crc) {
      throw FormatError(footer_offset, "summary CRC mismatch at " + at(footer_offset) +
                                           ": the Footer's summary_crc does not match the summary section");
    }
  }
  size_t pos = 0;
  while (pos < summary.size()) {
    const uint64_t offset = footer_.summary_start + pos;
    const RecordEntry e = read_record_at(*source_, offset, footer_offset);
    pos += static_cast<size_t>(e.length);
    learn(e.record);
    if (const auto* s = std::get_if<Statistics>(&e.record)) statistics_ = *s;
    if (const auto* ci = std::get_if<ChunkIndex>(&e.record)) chunk_indexes_.push_back(*ci);
    if (const auto* ai = std::get_if<AttachmentIndex>(&e.record)) attachment_indexes_.push_back(*ai);
    if (const auto* mi = std::get_if<MetadataIndex>(&e.record)) metadata_indexes_.push_back(*mi);
  }
  if (chunk_indexes_.empty()) {
    // Messages outside chunks cannot be indexed: only a file known to hold none needs no scan.
    if (!statistics_ || statistics_->message_count != 0) return false;
  }
  // Chunk messages are decodable only if the summary repeats every channel they use.
  std::set<uint16_t> used;
  for (const auto& ci : chunk_indexes_) {
    for (const auto& [id, offset] : ci.message_index_offsets) used.insert(id);
  }
  if (statistics_) {
    for (const auto& [id, count] : statistics_->channel_message_counts) used.insert(id);
  }
  if (channels_.empty() && !chunk_indexes_.empty()) return false;
  for (uint16_t id : used) {
    if (channels_.count(id) == 0) return false;
  }
  used_summary_ = true;
  return true;
}

void IndexedReader::scan() {
  schemas_.clear();
  channels_.clear();
  chunk_indexes_.clear();
  attachment_indexes_.clear();
  metadata_indexes_.clear();
  loose_messages_.clear();
  Statistics stats;
  auto count_message = [&](const Message& m) {
    if (stats.message_count == 0) {
      stats.message_start_time = stats.message_end_time = m.log_time;
    } else {
      stats.message_start_time = std::min(stats.message_start_time, m.log_time);
      stats.message_end_time = std::max(stats.message_end_time, m.log_time);
    }
    ++stats.message_count;
    ++stats.channel_message_counts[m.channel_id];
  };
  StreamReaderOptions options;
  options.expand_chunks = false;
  StreamReader reader(source_, options);
  bool data_section = true;
  while (auto e = reader.next()) {
    const uint64_t offset = e->location.offset;
    if (std::holds_alternative<DataEnd>(e->record)) data_section = false;
    if (auto* f = std::get_if<Footer>(&e->record)) footer_ = *f;
    if (!data_section) continue;
    learn(e->record);
    if (auto* m = std::get_if<Message>(&e->record)) {
      count_message(*m);
      loose_messages_.emplace_back(offset, std::move(*m));
    } else if (auto* c = std::get_if<Chunk>(&e->record)) {
      ChunkIndex ci;
      ci.message_start_time = c->message_start_time;
      ci.message_end_time = c->message_end_time;
      ci.chunk_start_offset = offset;
      ci.chunk_length = e->length;
      ci.compression = c->compression;
      ci.compressed_size = c->records.size();
      ci.uncompressed_size = c->uncompressed_size;
      for (const auto& r : read_chunk_records(*c, offset)) {
        learn(r.record);
        if (const auto* m = std::get_if<Message>(&r.record)) count_message(*m);
      }
      chunk_indexes_.push_back(std::move(ci));
      ++stats.chunk_count;
    } else if (auto* a = std::get_if<Attachment>(&e->record)) {
      attachment_indexes_.push_back({offset, e->length, a->log_time, a->create_time, a->data.size(), a->name, a->media_type});
      ++stats.attachment_count;
    } else if (auto* md = std::get_if<Metadata>(&e->record)) {
      metadata_indexes_.push_back({offset, e->length, md->name});
      ++stats.metadata_count;
    }
  }
  stats.schema_count = static_cast<uint16_t>(schemas_.size());
  stats.channel_count = static_cast<uint32_t>(channels_.size());
  statistics_ = stats;
  used_summary_ = false;
}

std::vector<std::pair<uint64_t, Message>> IndexedReader::load_chunk(const ChunkIndex& index) {
  const Chunk chunk = read_expected<Chunk>(*source_, index.chunk_start_offset, index.chunk_length, "a ChunkIndex");
  ++chunks_decompressed_;
  std::vector<std::pair<uint64_t, Message>> out;
  for (auto& r : read_chunk_records(chunk, index.chunk_start_offset)) {
    learn(r.record);
    if (auto* m = std::get_if<Message>(&r.record)) out.emplace_back(r.location.offset, std::move(*m));
  }
  return out;
}

std::vector<uint16_t> IndexedReader::wanted_channels(const ReadMessagesOptions& options) const {
  std::vector<uint16_t> ids;
  for (const auto& [id, channel] : channels_) {
    if (std::find(options.topics.begin(), options.topics.end(), channel.topic) != options.topics.end()) ids.push_back(id);
  }
  return ids;
}

void IndexedReader::read_messages(const ReadMessagesOptions& options,
                                  const std::function<bool(const MessageView&)>& on_message) {
  if (options.start >= options.end) return;
  const bool all_topics = options.topics.empty();
  const std::vector<uint16_t> wanted = wanted_channels(options);
  if (!all_topics && wanted.empty()) return;
  auto wanted_channel = [&](uint16_t id) {
    return all_topics || std::find(wanted.begin(), wanted.end(), id) != wanted.end();
  };
  auto selected = [&](const Message& m) {
    return m.log_time >= options.start && m.log_time < options.end && wanted_channel(m.channel_id);
  };

  std::vector<const ChunkIndex*> pending;
  for (const auto& ci : chunk_indexes_) {
    if (ci.message_end_time < options.start || ci.message_start_time >= options.end) continue;
    if (!all_topics && !ci.message_index_offsets.empty() &&
        std::none_of(ci.message_index_offsets.begin(), ci.message_index_offsets.end(),
                     [&](const auto& kv) { return wanted_channel(kv.first); })) {
      continue;
    }
    pending.push_back(&ci);
  }
  std::sort(pending.begin(), pending.end(), [](const ChunkIndex* a, const ChunkIndex* b) {
    return std::tie(a->message_start_time, a->chunk_start_offset) < std::tie(b->message_start_time, b->chunk_start_offset);
  });

  // Min-heap on (log_time, file position): a chunk is opened only once the earliest message still
  // waiting is no earlier than the chunk's start, so overlapping chunks merge in order.
  struct Entry {
    Timestamp log_time;
    uint64_t chunk_offset, record_offset;
    std::shared_ptr<Message> message;
    bool operator>(const Entry& o) const {
      return std::tie(log_time, chunk_offset, record_offset) > std::tie(o.log_time, o.chunk_offset, o.record_offset);
    }
  };
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> heap;
  for (const auto& [offset, m] : loose_messages_) {
    if (selected(m)) heap.push({m.log_time, offset, 0, std::make_shared<Message>(m)});
  }
  size_t next = 0;
  while (true) {
    while (next < pending.size() && (heap.empty() || pending[next]->message_start_time <= heap.top().log_time)) {
      const ChunkIndex& ci = *pending[next++];
      for (auto& [inner, m] : load_chunk(ci)) {
        if (selected(m)) heap.push({m.log_time, ci.chunk_start_offset, inner, std::make_shared<Message>(std::move(m))});
      }
    }
    if (heap.empty()) break;
    Entry top = heap.top();
    heap.pop();
    auto channel = channels_.find(top.message->channel_id);
    if (channel == channels_.end()) {
      throw FormatError(top.chunk_offset, "malformed file: a message at " + at(top.chunk_offset) +
                                              " uses channel " + std::to_string(top.message->channel_id) +
                                              ", which no Channel record defines");
    }
    const Schema* schema = nullptr;
    if (channel->second.schema_id != 0) {
      auto s = schemas_.find(channel->second.schema_id);
      if (s != schemas_.end()) schema = &s->second;
    }
    if (!on_message(MessageView{*top.message, channel->second, schema})) return;
  }
}

std::vector<Message> IndexedReader::read_messages(const ReadMessagesOptions& options) {
  std::vector<Message> out;
  read_messages(options, [&](const MessageView& v) {
    out.push_back(v.message);
    return true;
  });
  return out;
}

Attachment IndexedReader::read_attachment(const AttachmentIndex& index) const {
  Attachment a = read_expected<Attachment>(*source_, index.offset, index.length, "an AttachmentIndex");
  if (a.crc != 0) {
    // The crc covers the fields before it, which encode back to the bytes that were read.
    const Bytes content = encode_content(a);
    if (crc32(content.data(), attachment_crc_span(a)) != a.crc) {
      throw FormatError(index.offset, "attachment CRC mismatch at " + at(index.offset));
    }
  }
  return a;
}

Metadata IndexedReader::read_metadata(const MetadataIndex& index) const {
  return read_expected<Metadata>(*source_, index.offset, index.length, "a MetadataIndex");
}

}  // namespace milepost::mcap
