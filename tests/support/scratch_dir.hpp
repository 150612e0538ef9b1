#pragma once
// A fresh directory under the system's temporary directory, unique to the object (mkdtemp), and
// removed with everything in it when the object dies. Tests hold one per test (a fixture member) or
// one per suite.
#include <stdlib.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>

namespace milepost::test {

class ScratchDir {
 public:
  // `prefix` names the directory, e.g. "milepost_map_cli" -> /tmp/milepost_map_cli_Ab12Cd.
  explicit ScratchDir(const std::string& prefix = "milepost_test") {
    std::string tmpl = (std::filesystem::temp_directory_path() / (prefix + "_XXXXXX")).string();
    if (::mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("cannot create a directory like " + tmpl);
    path_ = tmpl;
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }
  // The path of `name` inside, as a string (what most file APIs take).
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

}  // namespace milepost::test
