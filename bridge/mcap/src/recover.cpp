#include "milepost/mcap/recover.hpp"

#include <map>
#include <optional>

#include "milepost/mcap/codec.hpp"
#include "milepost/mcap/crc32.hpp"
#include "milepost/mcap/stream_reader.hpp"

namespace milepost::mcap {
namespace {

// Copies records into the writer once each: the same schema or channel may appear in several
// chunks and again in the summary.
class Salvage {
 public:
  Salvage(Writer& writer, RecoverResult& result) : writer_(writer), result_(result) {}

  void take(const Record& record) {
    if (const auto* s = std::get_if<Schema>(&record)) {
      if (s->id != 0 && schemas_.emplace(s->id, *s).second) {
        writer_.add_schema(*s);
        ++result_.schemas;
      }
    } else if (const auto* c = std::get_if<Channel>(&record)) {
      if (channels_.count(c->id) != 0) return;
      if (c->schema_id != 0 && schemas_.count(c->schema_id) == 0) return;  // its schema was lost
      channels_.emplace(c->id, *c);
      writer_.add_channel(*c);
      ++result_.channels;
    } else if (const auto* m = std::get_if<Message>(&record)) {
      if (channels_.count(m->channel_id) == 0) return;  // its channel was lost
      writer_.write(*m);
      ++result_.messages;
    } else if (const auto* a = std::get_if<Attachment>(&record)) {
      const Bytes content = encode_content(*a);
      if (a->crc != 0 && crc32(content.data(), attachment_crc_span(*a)) != a->crc) {
        ++result_.corrupt_attachments;
        return;
      }
      writer_.write_attachment(*a);
      ++result_.attachments;
    } else if (const auto* md = std::get_if<Metadata>(&record)) {
      writer_.write_metadata(*md);
      ++result_.metadata;
    }
  }

 private:
  Writer& writer_;
  RecoverResult& result_;
  std::map<uint16_t, Schema> schemas_;
  std::map<uint16_t, Channel> channels_;
};

}  // namespace

RecoverResult recover(const std::string& in_path, const std::string& out_path, WriterOptions options) {
  RecoverResult result;
  StreamReaderOptions read_options;
  read_options.expand_chunks = false;
  // A bad data section CRC must not stop the salvage; chunk and attachment CRCs are checked here,
  // per record, so only the damaged record is dropped.
  read_options.validate_crcs = false;
  StreamReader reader(in_path, read_options);

  // The Header first: without it nothing here is an MCAP file.
  std::optional<RecordEntry> first = reader.next();
  const Header header = first ? std::get<Header>(first->record) : Header{};
  options.profile = header.profile;
  Writer writer(out_path, options);
  Salvage salvage(writer, result);
  try {
    while (auto e = reader.next()) {
      if (std::holds_alternative<DataEnd>(e->record)) break;  // the summary only repeats what came before
      if (const auto* chunk = std::get_if<Chunk>(&e->record)) {
        std::vector<RecordEntry> inner;
        try {
          inner = read_chunk_records(*chunk, e->location.offset);
        } catch (const FormatError&) {
          ++result.corrupt_chunks;  // the record is whole but its contents are not: skip it
          continue;
        }
        for (const auto& r : inner) salvage.take(r.record);
        ++result.chunks;
        continue;
      }
      salvage.take(e->record);
    }
    result.complete = true;
  } catch (const FormatError& error) {
    result.stop_reason = error.what();
  }
  result.valid_end = reader.position();
  result.bytes_lost = result.complete ? 0 : reader.file_size() - result.valid_end;
  writer.close();
  return result;
}

}  // namespace milepost::mcap
