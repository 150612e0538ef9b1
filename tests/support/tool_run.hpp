#pragma once
// Running one of the project's executables from a test, through the shell: exit code, stdout
// and stderr. MILEPOST_BIN_DIR comes from milepost_gtest.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace milepost::test_tools {

struct ToolRun {
  int code = -1;
  std::string out;  // stdout (and stderr when no err_file was given)
  std::string err;  // stderr, when read through err_file
};

// `MILEPOST_BIN_DIR/tool args`. stderr goes to `err_file` and is read into `err`; with no
// err_file it is merged into `out`.
inline ToolRun run_tool(const std::string& tool, const std::string& args, const std::filesystem::path& err_file = {}) {
  const std::string redirect = err_file.empty() ? " 2>&1" : " 2>'" + err_file.string() + "'";
  const std::string cmd = std::string(MILEPOST_BIN_DIR) + "/" + tool + " " + args + redirect;
  ToolRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf{};
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (!err_file.empty()) {
    std::ifstream e(err_file);
    r.err.assign(std::istreambuf_iterator<char>(e), std::istreambuf_iterator<char>());
  }
  return r;
}

// A path as one shell word.
inline std::string quoted(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

}  // namespace milepost::test_tools
