// milepost-mcap: inspect, print, filter and recover MCAP recordings, after the MCAP project's own
// `mcap` tool. A malformed file is reported with the byte offset where reading failed (exit 1).
#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "milepost/common/cli.hpp"
#include "milepost/common/memory.hpp"
#include "milepost/common/text.hpp"
#include "milepost/mcap/indexed_reader.hpp"
#include "milepost/mcap/recover.hpp"
#include "milepost/mcap/writer.hpp"

namespace milepost {
namespace {

const char* kProgram = "milepost-mcap";
const char* kSummary =
    "Inspect and rewrite MCAP recordings.\n\n"
    "commands:\n"
    "  info FILE              library, profile, messages, time range, compression, channels\n"
    "  cat FILE               one line per message (log time, topic, size, first bytes)\n"
    "  filter IN -o OUT       copy the chosen topics and time range to a new file\n"
    "  recover IN -o OUT      salvage a truncated or damaged file into a new, indexed one\n\n"
    "`milepost-mcap COMMAND --help` describes each command.";

constexpr uint64_t kNsPerS = 1000000000;

// "1585866235.112411371" (seconds, up to nine decimals) -> nanoseconds, exactly.
mcap::Timestamp parse_seconds(const std::string& text, const std::string& what) {
  const auto dot = text.find('.');
  const std::string whole = text.substr(0, dot);
  std::string frac = dot == std::string::npos ? "" : text.substr(dot + 1);
  auto digits = [](const std::string& s) {
    return std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  if (whole.empty() || !digits(whole) || !digits(frac) || frac.size() > 9 || whole.size() > 10) {
    throw cli::UsageError(what + " needs seconds like 1585866235.25, got '" + text + "'");
  }
  frac.resize(9, '0');
  return std::stoull(whole) * kNsPerS + std::stoull(frac);
}

std::string seconds(mcap::Timestamp t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%" PRIu64 ".%09" PRIu64, t / kNsPerS, t % kNsPerS);
  return buf;
}

std::string utc(mcap::Timestamp t) {
  const std::time_t s = static_cast<std::time_t>(t / kNsPerS);
  std::tm tm{};
  gmtime_r(&s, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  char out[96];
  std::snprintf(out, sizeof out, "%s.%09" PRIu64 "Z", buf, t % kNsPerS);
  return out;
}

std::string human_bytes(double n) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  int u = 0;
  while (n >= 1024.0 && u < 4) {
    n /= 1024.0;
    ++u;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f %s", n, units[u]);
  return buf;
}

std::string hex(const uint8_t* p, size_t n) {
  static const char kHex[] = "0123456789abcdef";
  std::string s;
  for (size_t i = 0; i < n; ++i) {
    if (i) s += ' ';
    s += kHex[p[i] >> 4];
    s += kHex[p[i] & 0xF];
  }
  return s;
}

// Commands take "-o OUT" as the MCAP tool does; ArgParser knows long options only.
std::vector<std::string> command_args(int argc, char** argv) {
  std::vector<std::string> args;
  for (int i = 2; i < argc; ++i) args.emplace_back(std::string(argv[i]) == "-o" ? "--output" : argv[i]);
  return args;
}

void add_selection_options(cli::ArgParser& args) {
  args.option("topics", "A,B", "only these topics (comma-separated)")
      .option("start", "S", "only messages with log time >= S (seconds, e.g. 1585866235.5)")
      .option("end", "S", "only messages with log time < S (seconds)");
}

mcap::ReadMessagesOptions selection(const cli::ArgParser& args) {
  mcap::ReadMessagesOptions o;
  if (auto t = args.get_optional("topics")) o.topics = cli::split(*t, ',');
  if (auto s = args.get_optional("start")) o.start = parse_seconds(*s, "--start");
  if (auto e = args.get_optional("end")) o.end = parse_seconds(*e, "--end");
  return o;
}

int cmd_info(const std::vector<std::string>& argv) {
  cli::ArgParser args(std::string(kProgram) + " info", "Summarize an MCAP file.");
  args.positional("FILE", "the MCAP file");
  if (!args.parse(argv)) return 0;
  mcap::IndexedReader reader(args.positionals()[0]);
  mcap::Statistics stats = reader.statistics().value_or(mcap::Statistics{});
  if (stats.channel_message_counts.empty() && stats.message_count > 0) {
    reader.read_messages({}, [&](const mcap::MessageView& v) {
      ++stats.channel_message_counts[v.message.channel_id];
      return true;
    });
  }
  const double duration_s = static_cast<double>(stats.message_end_time - stats.message_start_time) * 1e-9;
  std::cout << "library:     " << reader.header().library << "\n"
            << "profile:     " << reader.header().profile << "\n"
            << "messages:    " << stats.message_count << "\n";
  if (stats.message_count > 0) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.9f s", duration_s);
    std::cout << "duration:    " << buf << "\n"
              << "start:       " << utc(stats.message_start_time) << " (" << seconds(stats.message_start_time) << ")\n"
              << "end:         " << utc(stats.message_end_time) << " (" << seconds(stats.message_end_time) << ")\n";
  }
  struct Group {
    uint64_t chunks = 0, compressed = 0, uncompressed = 0;
  };
  std::map<std::string, Group> groups;
  for (const auto& ci : reader.chunk_indexes()) {
    auto& g = groups[ci.compression.empty() ? "none" : ci.compression];
    ++g.chunks;
    g.compressed += ci.compressed_size;
    g.uncompressed += ci.uncompressed_size;
  }
  std::cout << "chunks:      " << reader.chunk_indexes().size() << "\n";
  if (!groups.empty()) {
    std::cout << "compression:\n";
    for (const auto& [name, g] : groups) {
      char ratio[32];
      std::snprintf(ratio, sizeof ratio, "%.2f", g.compressed ? double(g.uncompressed) / double(g.compressed) : 0.0);
      std::cout << "  " << name << ": [" << g.chunks << "/" << reader.chunk_indexes().size() << " chunks] ["
                << human_bytes(double(g.uncompressed)) << " -> " << human_bytes(double(g.compressed))
                << ", ratio " << ratio << "]\n";
    }
  }
  std::cout << "channels:    " << reader.channels().size() << "\n";
  size_t width = 0;
  for (const auto& [id, ch] : reader.channels()) width = std::max(width, ch.topic.size());
  for (const auto& [id, ch] : reader.channels()) {
    const auto it = stats.channel_message_counts.find(id);
    const uint64_t count = it == stats.channel_message_counts.end() ? 0 : it->second;
    std::string schema = "(no schema)";
    if (auto s = reader.schemas().find(ch.schema_id); ch.schema_id != 0 && s != reader.schemas().end()) {
      schema = s->second.name + " [" + s->second.encoding + "]";
    }
    char line[512];
    std::snprintf(line, sizeof line, "  (%u) %-*s %8" PRIu64 " msgs", static_cast<unsigned>(id),
                  static_cast<int>(width), ch.topic.c_str(), count);
    std::cout << line;
    if (duration_s > 0) {
      char rate[32];
      std::snprintf(rate, sizeof rate, " (%.2f Hz)", double(count) / duration_s);
      std::cout << rate;
    }
    std::cout << " : " << schema << " " << ch.message_encoding << "\n";
  }
  std::cout << "attachments: " << reader.attachment_indexes().size() << "\n"
            << "metadata:    " << reader.metadata_indexes().size() << "\n";
  return 0;
}

int cmd_cat(const std::vector<std::string>& argv) {
  cli::ArgParser args(std::string(kProgram) + " cat", "Print the messages of an MCAP file in log-time order.");
  args.positional("FILE", "the MCAP file");
  add_selection_options(args);
  args.option("bytes", "N", "bytes of each payload shown in hex", "16").flag("json", "one JSON object per line");
  if (!args.parse(argv)) return 0;
  const auto preview = static_cast<size_t>(std::max(0LL, args.get_int("bytes")));
  const bool json = args.has("json");
  const auto select = selection(args);
  mcap::IndexedReader reader(args.positionals()[0]);
  reader.read_messages(select, [&](const mcap::MessageView& v) {
    const auto& m = v.message;
    const size_t n = std::min(preview, m.data.size());
    if (json) {
      std::cout << "{\"log_time\":" << m.log_time << ",\"publish_time\":" << m.publish_time
                << ",\"channel_id\":" << m.channel_id << ",\"topic\":" << text::json_string(v.channel.topic)
                << ",\"schema\":" << text::json_string(v.schema ? v.schema->name : "") << ",\"sequence\":" << m.sequence
                << ",\"size\":" << m.data.size() << ",\"preview_hex\":" << text::json_string(hex(m.data.data(), n))
                << "}\n";
    } else {
      std::cout << seconds(m.log_time) << " " << v.channel.topic << " [" << (v.schema ? v.schema->name : "")
                << "] " << m.data.size() << " bytes: " << hex(m.data.data(), n)
                << (n < m.data.size() ? " ..." : "") << "\n";
    }
    return static_cast<bool>(std::cout);
  });
  return 0;
}

mcap::WriterOptions output_options(const cli::ArgParser& args) {
  mcap::WriterOptions o;
  const std::string c = args.get("compression");
  auto parsed = mcap::parse_compression(c);
  if (!parsed || c.empty()) throw cli::UsageError("--compression takes zstd, lz4 or none, got '" + c + "'");
  o.compression = *parsed;
  o.chunk_size = static_cast<uint64_t>(cli::parse_int(args.get("chunk-size"), "--chunk-size"));
  return o;
}

int cmd_filter(const std::vector<std::string>& argv) {
  cli::ArgParser args(std::string(kProgram) + " filter",
                      "Copy messages of the chosen topics and time range to a new indexed file. Metadata is\n"
                      "kept, and attachments whose log time is in the range.");
  args.positional("IN", "the input MCAP file").option("output", "OUT", "the output file (also -o OUT)");
  add_selection_options(args);
  args.option("compression", "C", "chunk compression of the output: zstd, lz4 or none", "zstd")
      .option("chunk-size", "BYTES", "uncompressed bytes per chunk", "4194304");
  if (!args.parse(argv)) return 0;
  if (!args.has("output")) throw cli::UsageError("filter needs -o OUT");
  const auto select = selection(args);
  mcap::WriterOptions options = output_options(args);
  mcap::IndexedReader reader(args.positionals()[0]);
  options.profile = reader.header().profile;

  std::set<uint16_t> channels, schemas;
  for (const auto& [id, ch] : reader.channels()) {
    if (select.topics.empty() || std::find(select.topics.begin(), select.topics.end(), ch.topic) != select.topics.end()) {
      channels.insert(id);
      if (ch.schema_id != 0) schemas.insert(ch.schema_id);
    }
  }
  mcap::Writer writer(args.get("output"), options);
  for (uint16_t id : schemas) {
    if (auto s = reader.schemas().find(id); s != reader.schemas().end()) writer.add_schema(s->second);
  }
  for (uint16_t id : channels) {
    mcap::Channel ch = reader.channels().at(id);
    if (ch.schema_id != 0 && reader.schemas().count(ch.schema_id) == 0) ch.schema_id = 0;
    writer.add_channel(ch);
  }
  uint64_t copied = 0;
  reader.read_messages(select, [&](const mcap::MessageView& v) {
    writer.write(v.message);
    ++copied;
    return true;
  });
  for (const auto& mi : reader.metadata_indexes()) writer.write_metadata(reader.read_metadata(mi));
  for (const auto& ai : reader.attachment_indexes()) {
    if (ai.log_time >= select.start && ai.log_time < select.end) writer.write_attachment(reader.read_attachment(ai));
  }
  writer.close();
  std::cerr << kProgram << ": wrote " << copied << " messages on " << channels.size() << " channels to "
            << args.get("output") << "\n";
  return 0;
}

int cmd_recover(const std::vector<std::string>& argv) {
  cli::ArgParser args(std::string(kProgram) + " recover",
                      "Salvage a truncated or damaged MCAP file (e.g. its writer was killed): keep every\n"
                      "schema, channel, attachment, metadata and the messages of every intact chunk, and\n"
                      "write them to a new, indexed file.");
  args.positional("IN", "the damaged MCAP file").option("output", "OUT", "the output file (also -o OUT)");
  args.option("compression", "C", "chunk compression of the output: zstd, lz4 or none", "zstd")
      .option("chunk-size", "BYTES", "uncompressed bytes per chunk", "4194304");
  if (!args.parse(argv)) return 0;
  if (!args.has("output")) throw cli::UsageError("recover needs -o OUT");
  const auto r = mcap::recover(args.positionals()[0], args.get("output"), output_options(args));
  std::cout << "recovered " << r.messages << " messages from " << r.chunks << " chunks, " << r.schemas
            << " schemas, " << r.channels << " channels, " << r.attachments << " attachments, " << r.metadata
            << " metadata into " << args.get("output") << "\n";
  if (r.corrupt_chunks || r.corrupt_attachments) {
    std::cout << "skipped " << r.corrupt_chunks << " corrupt chunks, " << r.corrupt_attachments
              << " corrupt attachments\n";
  }
  if (r.complete) {
    std::cout << "the input's data section was complete\n";
  } else {
    std::cout << "lost " << r.bytes_lost << " bytes after offset " << r.valid_end << ": " << r.stop_reason << "\n";
  }
  return 0;
}

}  // namespace
}  // namespace milepost

int main(int argc, char** argv) {
  using namespace milepost;
  keep_large_blocks_in_heap();
  return cli::run_main(kProgram, [&]() -> int {
    if (argc < 2) throw cli::UsageError("missing COMMAND (info, cat, filter, recover)");
    const std::string cmd = argv[1];
    if (cmd == "--help" || cmd == "-h" || cmd == "help") {
      std::cout << "usage: " << kProgram << " COMMAND [options]\n\n" << kSummary << "\n";
      return 0;
    }
    const auto args = command_args(argc, argv);
    if (cmd == "info") return cmd_info(args);
    if (cmd == "cat") return cmd_cat(args);
    if (cmd == "filter") return cmd_filter(args);
    if (cmd == "recover") return cmd_recover(args);
    throw cli::UsageError("unknown command '" + cmd + "' (info, cat, filter, recover)");
  });
}
