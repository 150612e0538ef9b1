#include "milepost/mcap/stream_reader.hpp"

#include <cstdio>
#include <cstring>

#include "milepost/mcap/compression.hpp"

namespace milepost::mcap {
namespace {

std::string hex32(uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08x", v);
  return buf;
}

}  // namespace

std::vector<RecordEntry> parse_records(const uint8_t* data, size_t size, uint64_t chunk_offset) {
  std::vector<RecordEntry> out;
  size_t pos = 0;
  while (pos < size) {
    RecordLocation where{pos, true, chunk_offset};
    const size_t left = size - pos;
    if (left < kRecordPrefixSize) {
      throw FormatError(chunk_offset, "truncated record at " + where.describe() + ": needs " +
                                          std::to_string(kRecordPrefixSize) + " bytes, " + std::to_string(left) + " left");
    }
    const uint8_t opcode = data[pos];
    const uint64_t length = get_u64(data + pos + 1);
    if (length > left - kRecordPrefixSize) {
      throw FormatError(chunk_offset, "truncated " + opcode_name(opcode) + " record at " + where.describe() +
                                          ": needs " + std::to_string(length) + " bytes, " +
                                          std::to_string(left - kRecordPrefixSize) + " left");
    }
    RecordEntry e{parse_record(opcode, data + pos + kRecordPrefixSize, static_cast<size_t>(length), where), where,
                  kRecordPrefixSize + length};
    out.push_back(std::move(e));
    pos += kRecordPrefixSize + static_cast<size_t>(length);
  }
  return out;
}

std::vector<RecordEntry> read_chunk_records(const Chunk& chunk, uint64_t chunk_offset, bool validate_crc) {
  const Bytes records = decompress(chunk.compression, chunk.records, chunk.uncompressed_size, chunk_offset);
  if (validate_crc && chunk.uncompressed_crc != 0) {
    const uint32_t got = crc32(records.data(), records.size());
    if (got != chunk.uncompressed_crc) {
      throw FormatError(chunk_offset, "chunk CRC mismatch at offset " + std::to_string(chunk_offset) +
                                          ": the record says " + hex32(chunk.uncompressed_crc) +
                                          ", the records hash to " + hex32(got));
    }
  }
  return parse_records(records.data(), records.size(), chunk_offset);
}

StreamReader::StreamReader(const std::string& path, StreamReaderOptions options)
    : StreamReader(std::make_shared<FileSource>(path), options) {}

StreamReader::StreamReader(std::shared_ptr<const ByteSource> source, StreamReaderOptions options)
    : source_(std::move(source)), options_(options) {}

void StreamReader::read_magic(uint64_t offset, const char* which) {
  const uint64_t left = source_->size() - offset;
  if (left < kMagicSize) {
    throw FormatError(offset, std::string("truncated file at offset ") + std::to_string(offset) + ": " + which +
                                  " magic needs " + std::to_string(kMagicSize) + " bytes, " +
                                  std::to_string(left) + " left");
  }
  uint8_t magic[kMagicSize];
  source_->read(offset, magic, kMagicSize);
  if (std::memcmp(magic, kMagic, kMagicSize) != 0) {
    throw FormatError(offset, std::string("not an MCAP file: bad ") + which + " magic at offset " +
                                  std::to_string(offset));
  }
}

std::optional<RecordEntry> StreamReader::next() {
  if (finished_) return std::nullopt;
  if (!started_) {
    read_magic(0, "leading");
    if (options_.validate_crcs) data_crc_.update(kMagic, kMagicSize);
    position_ = kMagicSize;
    started_ = true;
  }
  while (true) {
    if (!chunk_records_.empty()) {
      RecordEntry e = std::move(chunk_records_.front());
      chunk_records_.pop_front();
      return e;
    }
    if (seen_footer_) {
      read_magic(position_, "trailing");
      position_ += kMagicSize;
      finished_ = true;
      return std::nullopt;
    }
    RecordEntry e = read_top_level();
    if (std::holds_alternative<UnknownRecord>(e.record) && !options_.report_unknown) continue;
    if (options_.expand_chunks && std::holds_alternative<Chunk>(e.record)) {
      for (auto& r : read_chunk_records(std::get<Chunk>(e.record), e.location.offset, options_.validate_crcs)) {
        if (std::holds_alternative<UnknownRecord>(r.record) && !options_.report_unknown) continue;
        chunk_records_.push_back(std::move(r));
      }
      continue;
    }
    return e;
  }
}

RecordEntry StreamReader::read_top_level() {
  const uint64_t offset = position_;
  const uint64_t left = source_->size() - offset;
  if (left == 0) {
    throw FormatError(offset, "truncated file at offset " + std::to_string(offset) +
                                  ": it ends without a Footer record and trailing magic");
  }
  if (left < kRecordPrefixSize) {
    throw FormatError(offset, "truncated record at offset " + std::to_string(offset) + ": needs " +
                                  std::to_string(kRecordPrefixSize) + " bytes, " + std::to_string(left) + " left");
  }
  uint8_t prefix[kRecordPrefixSize];
  source_->read(offset, prefix, kRecordPrefixSize);
  const uint8_t opcode = prefix[0];
  const uint64_t length = get_u64(prefix + 1);
  if (length > left - kRecordPrefixSize) {
    throw FormatError(offset, "truncated " + opcode_name(opcode) + " record at offset " + std::to_string(offset) +
                                  ": needs " + std::to_string(length) + " bytes, " +
                                  std::to_string(left - kRecordPrefixSize) + " left");
  }
  if (!seen_header_ && opcode != static_cast<uint8_t>(Opcode::Header)) {
    throw FormatError(offset, "malformed file: the record at offset " + std::to_string(offset) + " is " +
                                  opcode_name(opcode) + ", the first record must be a Header");
  }
  const Bytes content = source_->read(offset + kRecordPrefixSize, static_cast<size_t>(length));
  const RecordLocation where{offset, false, 0};
  RecordEntry e{parse_record(opcode, content.data(), content.size(), where), where, kRecordPrefixSize + length};
  seen_header_ = true;

  const bool validate = options_.validate_crcs;
  if (auto* end = std::get_if<DataEnd>(&e.record)) {
    if (validate && in_data_section_ && end->data_section_crc != 0 && end->data_section_crc != data_crc_.value()) {
      throw FormatError(offset, "data section CRC mismatch at offset " + std::to_string(offset) +
                                    ": DataEnd says " + hex32(end->data_section_crc) + ", the data section hashes to " +
                                    hex32(data_crc_.value()));
    }
    in_data_section_ = false;
  } else if (in_data_section_ && validate) {
    data_crc_.update(prefix, kRecordPrefixSize);
    data_crc_.update(content.data(), content.size());
  }
  if (auto* a = std::get_if<Attachment>(&e.record); a && validate && a->crc != 0) {
    const uint32_t got = crc32(content.data(), attachment_crc_span(*a));
    if (got != a->crc) {
      throw FormatError(offset, "attachment CRC mismatch at offset " + std::to_string(offset) + ": the record says " +
                                    hex32(a->crc) + ", its fields hash to " + hex32(got));
    }
  }
  if (auto* f = std::get_if<Footer>(&e.record)) {
    if (in_data_section_) {
      throw FormatError(offset, "malformed file: the Footer at offset " + std::to_string(offset) +
                                    " follows no DataEnd record");
    }
    if (validate && f->summary_crc != 0) {
      // The CRC covers the summary (and summary offsets) and the Footer up to summary_crc.
      const uint64_t start = f->summary_start != 0 ? f->summary_start : offset;
      if (start > offset) {
        throw FormatError(offset, "malformed Footer at offset " + std::to_string(offset) + ": summary_start " +
                                      std::to_string(start) + " lies past it");
      }
      Crc32 c;
      const Bytes summary = source_->read(start, static_cast<size_t>(offset - start));
      c.update(summary.data(), summary.size());
      c.update(prefix, kRecordPrefixSize);
      c.update(content.data(), 16);
      if (c.value() != f->summary_crc) {
        throw FormatError(offset, "summary CRC mismatch at offset " + std::to_string(offset) + ": Footer says " +
                                      hex32(f->summary_crc) + ", the summary hashes to " + hex32(c.value()));
      }
    }
    seen_footer_ = true;
  }
  position_ = offset + kRecordPrefixSize + length;
  return e;
}

}  // namespace milepost::mcap
