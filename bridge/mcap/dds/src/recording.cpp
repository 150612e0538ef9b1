#include "milepost/record/recording.hpp"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <chrono>
#include <sstream>

#include "milepost/common/idl_reflection.hpp"
#include "milepost/common/log.hpp"

namespace milepost::record {

SchemaChoice schema_for_type(const std::string& dds_type) {
  SchemaChoice c;
  const auto& registry = idl::TypeRegistry::builtin();
  const idl::Decl* decl = registry.find(dds_type);
  if (decl != nullptr && decl->kind == idl::Decl::Kind::Struct) {
    c.known = true;
    c.name = decl->qualified;
    c.encoding = "omgidl";
    c.text = registry.omgidl_schema(dds_type);
  }
  return c;
}

mcap::KeyValueMap channel_metadata(const std::string& dds_type, const QosSpec& qos) {
  return {{"dds_type", dds_type},
          {"reliability", qos.reliable ? "reliable" : "best_effort"},
          {"durability", qos.transient_local ? "transient_local" : "volatile"},
          {"history_depth", std::to_string(qos.depth)}};
}

bool parse_channel_metadata(const mcap::KeyValueMap& metadata, std::string& dds_type, QosSpec& qos) {
  auto get = [&](const char* key) -> const std::string* {
    auto it = metadata.find(key);
    return it == metadata.end() ? nullptr : &it->second;
  };
  const std::string* type = get("dds_type");
  const std::string* rel = get("reliability");
  const std::string* dur = get("durability");
  const std::string* depth = get("history_depth");
  if (type == nullptr || rel == nullptr || dur == nullptr || depth == nullptr) return false;
  dds_type = *type;
  qos.reliable = *rel == "reliable";
  qos.transient_local = *dur == "transient_local";
  try {
    qos.depth = std::max(1, std::stoi(*depth));
  } catch (const std::exception&) {
    return false;
  }
  return true;
}

std::string split_file_name(const std::string& output, int index) {
  std::string stem = output;
  std::string ext = ".mcap";
  if (stem.size() > 5 && stem.compare(stem.size() - 5, 5, ".mcap") == 0) stem.resize(stem.size() - 5);
  char buf[16];
  std::snprintf(buf, sizeof buf, "_%04d", index);
  return stem + buf + ext;
}

RecordingWriter::RecordingWriter(RecordingOptions options) : options_(std::move(options)) {
  // Parse the IDL now rather than when the first sample of a topic arrives.
  idl::TypeRegistry::builtin();
  thread_ = std::thread([this] {
    // Compression and disk writes yield to the threads that receive samples.
    ::setpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)), 10);
    run();
  });
}

RecordingWriter::~RecordingWriter() { close(); }

bool RecordingWriter::push(IncomingSample sample) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (closing_ || queued_bytes_ + sample.data.size() > options_.queue_limit_bytes) {
      ++dropped_;
      return false;
    }
    queued_bytes_ += sample.data.size();
    queue_.push_back(std::move(sample));
  }
  cv_.notify_one();
  return true;
}

void RecordingWriter::close() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closing_ = true;
  }
  cv_.notify_one();
  if (thread_.joinable()) thread_.join();
}

void RecordingWriter::run() {
  const auto wall_ns = [] {
    return static_cast<uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                     std::chrono::system_clock::now().time_since_epoch())
                                     .count());
  };
  for (;;) {
    IncomingSample s;
    bool have = false;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait_for(lock, std::chrono::milliseconds(100), [this] { return closing_ || !queue_.empty(); });
      if (!queue_.empty()) {
        s = std::move(queue_.front());
        queue_.pop_front();
        queued_bytes_ -= s.data.size();
        have = true;
      } else if (closing_) {
        break;
      }
    }
    try {
      if (have) write_one(s);
      // Time-based flush, also while idle, so a killed recorder loses at most one period.
      const uint64_t now = wall_ns();
      if (writer_ && now - last_flush_time_ >= options_.flush_period_ns) {
        writer_->flush();
        last_flush_time_ = now;
      }
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(mutex_);
      error_ = e.what();
      closing_ = true;
      queue_.clear();
      queued_bytes_ = 0;
      LOG_ERROR << "recording stopped: " << e.what();
      break;
    }
  }
  try {
    close_file();
  } catch (const std::exception& e) {
    std::lock_guard<std::mutex> lock(mutex_);
    error_ = e.what();
  }
}

void RecordingWriter::open_next_file(uint64_t first_log_time) {
  const bool splitting = options_.split_size_bytes > 0 || options_.split_duration_ns > 0;
  const std::string path = splitting ? split_file_name(options_.output, file_index_) : options_.output;
  ++file_index_;
  mcap::WriterOptions wo;
  wo.profile = "";
  wo.library = "milepost-record";
  wo.compression = options_.compression;
  wo.chunk_size = options_.chunk_size;
  writer_ = std::make_unique<mcap::Writer>(path, wo);
  schema_ids_.clear();
  channel_ids_.clear();
  file_start_time_ = first_log_time;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    files_.push_back(path);
  }
  LOG_INFO << "recording to " << path;
}

void RecordingWriter::close_file() {
  if (!writer_) return;
  writer_->close();
  closed_files_bytes_ += writer_->position();
  bytes_written_ = closed_files_bytes_;
  writer_.reset();
}

void RecordingWriter::write_one(IncomingSample& s) {
  if (writer_) {
    const bool too_big = options_.split_size_bytes > 0 && writer_->position() >= options_.split_size_bytes;
    const bool too_long = options_.split_duration_ns > 0 && s.log_time >= file_start_time_ &&
                          s.log_time - file_start_time_ >= options_.split_duration_ns;
    if (too_big || too_long) close_file();
  }
  if (!writer_) open_next_file(s.log_time);
  auto ch = channel_ids_.find(s.topic);
  if (ch == channel_ids_.end()) {
    uint16_t schema_id = 0;
    auto sc = schema_ids_.find(s.type);
    if (sc != schema_ids_.end()) {
      schema_id = sc->second;
    } else {
      const SchemaChoice choice = schema_for_type(s.type);
      if (choice.known) {
        schema_id = writer_->add_schema(choice.name, choice.encoding,
                                        mcap::Bytes(choice.text.begin(), choice.text.end()));
      }
      schema_ids_[s.type] = schema_id;
    }
    const uint16_t id = writer_->add_channel(schema_id, s.topic, "cdr", channel_metadata(s.type, s.qos));
    ch = channel_ids_.emplace(s.topic, id).first;
  }
  mcap::Message m;
  m.channel_id = ch->second;
  m.sequence = sequences_[s.topic]++;
  m.log_time = s.log_time;
  m.publish_time = s.publish_time;
  m.data = std::move(s.data);
  const size_t size = m.data.size();
  writer_->write(m);
  bytes_written_ = closed_files_bytes_ + writer_->position();
  std::lock_guard<std::mutex> lock(mutex_);
  auto& st = stats_[s.topic];
  st.type = s.type;
  st.messages++;
  st.bytes += size;
}

std::vector<std::string> RecordingWriter::files() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return files_;
}

std::map<std::string, TopicStats> RecordingWriter::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

uint64_t RecordingWriter::dropped() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return dropped_;
}

uint64_t RecordingWriter::bytes_written() const { return bytes_written_; }

std::string RecordingWriter::error() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return error_;
}

}  // namespace milepost::record
