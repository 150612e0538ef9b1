#pragma once
// Shared by the MCAP tests: where the shared data lives, a small JSON reader for the conformance
// files, the conformance suite's way of writing a record as strings, and scratch directories.
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "milepost/mcap/records.hpp"
#include "scratch_dir.hpp"

namespace milepost::mcap::test {

// ${MILEPOST_SOURCE_DIR}/../shared/data/mcap. Throws std::runtime_error with a clear message when
// the folder is missing, so a test fails (never skips) without the data.
std::filesystem::path data_dir();

// Every `.mcap` under `dir`, recursively, sorted.
std::vector<std::filesystem::path> mcap_files(const std::filesystem::path& dir);

Bytes read_file(const std::filesystem::path& path);
void write_file(const std::filesystem::path& path, const Bytes& bytes);

// A fresh directory removed when the object dies (tests/support).
using milepost::test::ScratchDir;

// JSON as the conformance files use it: numbers are kept as their text.
struct Json {
  enum class Kind { Null, Bool, Number, String, Array, Object } kind = Kind::Null;
  std::string text;  // Bool ("true"/"false"), Number, String
  std::vector<Json> items;  // Array
  std::map<std::string, Json> members;  // Object

  static Json string(std::string s);
  static Json array(std::vector<Json> items);
  static Json object(std::map<std::string, Json> members);

  const Json& operator[](const std::string& key) const;  // throws if absent
  bool operator==(const Json& o) const;
  bool operator!=(const Json& o) const { return !(*this == o); }
  std::string dump() const;
};

Json parse_json(const std::string& text);

// One record as the conformance .json lists it: its type name and fields as strings.
struct ConformanceRecord {
  std::string type;
  std::map<std::string, Json> fields;
  bool operator==(const ConformanceRecord& o) const { return type == o.type && fields == o.fields; }
  std::string dump() const;
};

ConformanceRecord to_conformance(const Record& record);
std::vector<ConformanceRecord> conformance_records(const Json& file);  // the "records" list
std::vector<std::string> conformance_features(const Json& file);      // meta.variant.features

}  // namespace milepost::mcap::test
