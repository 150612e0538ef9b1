// The MCAP conformance suite (shared/data/mcap/conformance): the streaming reader must report
// exactly the records each .json lists, and the writer fed those records must reproduce the
// non-pad .mcap files byte for byte.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <sstream>

#include "milepost/mcap/stream_reader.hpp"
#include "milepost/mcap/writer.hpp"
#include "test_support.hpp"

namespace milepost::mcap {
namespace {

namespace fs = std::filesystem;
using test::ConformanceRecord;

constexpr size_t kConformanceFiles = 416;

std::vector<fs::path> conformance_files() {
  const auto files = test::mcap_files(test::data_dir() / "conformance");
  if (files.size() != kConformanceFiles) {
    throw std::runtime_error("expected " + std::to_string(kConformanceFiles) + " conformance files, found " +
                             std::to_string(files.size()));
  }
  return files;
}

test::Json expected_json(const fs::path& mcap) {
  fs::path json = mcap;
  json.replace_extension(".json");
  const Bytes text = test::read_file(json);
  return test::parse_json(std::string(text.begin(), text.end()));
}

bool has(const std::vector<std::string>& features, const std::string& f) {
  return std::find(features.begin(), features.end(), f) != features.end();
}

// Empty when the reader agrees with the listing, else what differs.
std::string compare_reader(const fs::path& file) {
  const auto expected = test::conformance_records(expected_json(file));
  std::vector<ConformanceRecord> got;
  try {
    StreamReader reader(file.string());
    while (auto e = reader.next()) {
      if (std::holds_alternative<MessageIndex>(e->record)) continue;  // the suite leaves them out
      got.push_back(test::to_conformance(e->record));
    }
  } catch (const std::exception& e) {
    return std::string("threw: ") + e.what();
  }
  for (size_t i = 0; i < std::max(expected.size(), got.size()); ++i) {
    if (i >= got.size()) return "record " + std::to_string(i) + " missing: " + expected[i].dump();
    if (i >= expected.size()) return "extra record " + std::to_string(i) + ": " + got[i].dump();
    if (!(got[i] == expected[i])) {
      return "record " + std::to_string(i) + ": expected " + expected[i].dump() + "\n      got " + got[i].dump();
    }
  }
  return "";
}

TEST(McapConformance, StreamReaderReportsExactlyTheListedRecordsOfEveryFile) {
  const auto files = conformance_files();
  std::vector<std::string> failures;
  for (const auto& f : files) {
    const std::string diff = compare_reader(f);
    if (!diff.empty()) failures.push_back(f.filename().string() + ": " + diff);
  }
  std::ostringstream report;
  for (const auto& f : failures) report << "  " << f << "\n";
  EXPECT_TRUE(failures.empty()) << failures.size() << " of " << files.size() << " files differ:\n" << report.str();
}

// Feeds a .json's records to the Writer as the official writer test runners do and returns the
// bytes written.
Bytes write_from_json(const test::Json& json, const fs::path& out) {
  const auto features = conformance_features(json);
  const auto records = test::conformance_records(json);
  WriterOptions o;
  o.use_chunks = has(features, "ch");
  o.message_indexes = has(features, "mx");
  o.chunk_indexes = has(features, "chx");
  o.statistics = has(features, "st");
  o.repeat_schemas = has(features, "rsh");
  o.repeat_channels = has(features, "rch");
  o.attachment_indexes = has(features, "ax");
  o.metadata_indexes = has(features, "mdx");
  o.summary_offsets = has(features, "sum");
  o.compression = Compression::None;
  o.chunk_size = UINT64_MAX;
  if (records.empty() || records[0].type != "Header") throw std::runtime_error("the listing does not start with a Header");
  o.profile = records[0].fields.at("profile").text;
  o.library = records[0].fields.at("library").text;

  auto num = [](const test::Json& j) { return std::stoull(j.text); };
  auto bytes = [](const test::Json& j) {
    Bytes b;
    for (const auto& v : j.items) b.push_back(static_cast<uint8_t>(std::stoul(v.text)));
    return b;
  };
  auto kv = [](const test::Json& j) {
    KeyValueMap m;
    for (const auto& [k, v] : j.members) m[k] = v.text;
    return m;
  };
  std::map<uint64_t, uint16_t> schema_ids, channel_ids;
  Writer w(out.string(), o);
  for (const auto& r : records) {
    const auto& f = r.fields;
    if (r.type == "Schema") {
      schema_ids[num(f.at("id"))] = w.add_schema(f.at("name").text, f.at("encoding").text, bytes(f.at("data")));
    } else if (r.type == "Channel") {
      const uint64_t schema = num(f.at("schema_id"));
      channel_ids[num(f.at("id"))] = w.add_channel(schema == 0 ? 0 : schema_ids.at(schema), f.at("topic").text,
                                                   f.at("message_encoding").text, kv(f.at("metadata")));
    } else if (r.type == "Message") {
      Message m;
      m.channel_id = channel_ids.at(num(f.at("channel_id")));
      m.sequence = static_cast<uint32_t>(num(f.at("sequence")));
      m.log_time = num(f.at("log_time"));
      m.publish_time = num(f.at("publish_time"));
      m.data = bytes(f.at("data"));
      w.write(m);
    } else if (r.type == "Attachment") {
      Attachment a;
      a.log_time = num(f.at("log_time"));
      a.create_time = num(f.at("create_time"));
      a.name = f.at("name").text;
      a.media_type = f.at("media_type").text;
      a.data = bytes(f.at("data"));
      w.write_attachment(a);
    } else if (r.type == "Metadata") {
      w.write_metadata(Metadata{f.at("name").text, kv(f.at("metadata"))});
    } else if (r.type == "DataEnd") {
      break;  // what follows is the summary, which the writer derives itself
    }
  }
  w.close();
  return test::read_file(out);
}

TEST(McapConformance, WriterReproducesEveryNonPadFileByteForByte) {
  const auto files = conformance_files();
  test::ScratchDir scratch;
  size_t checked = 0;
  std::vector<std::string> failures;
  for (const auto& f : files) {
    const test::Json json = expected_json(f);
    if (has(test::conformance_features(json), "pad")) continue;  // extra bytes no writer emits
    ++checked;
    try {
      const Bytes want = test::read_file(f);
      const Bytes got = write_from_json(json, scratch / "out.mcap");
      if (got != want) {
        size_t at = 0;
        while (at < got.size() && at < want.size() && got[at] == want[at]) ++at;
        failures.push_back(f.filename().string() + ": first difference at offset " + std::to_string(at) + " (" +
                           std::to_string(got.size()) + " bytes written, " + std::to_string(want.size()) +
                           " expected)");
      }
    } catch (const std::exception& e) {
      failures.push_back(f.filename().string() + ": threw " + e.what());
    }
  }
  EXPECT_GT(checked, 100u);
  std::ostringstream report;
  for (const auto& f : failures) report << "  " << f << "\n";
  EXPECT_TRUE(failures.empty()) << failures.size() << " of " << checked << " variants differ:\n" << report.str();
}

}  // namespace
}  // namespace milepost::mcap
