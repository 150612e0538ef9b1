// The tests' scratch directory: fresh and unique per object, gone with everything in it afterwards.
#include "scratch_dir.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace milepost::test {
namespace {

namespace fs = std::filesystem;

TEST(ScratchDir, IsAFreshDirectoryOfItsOwnRemovedWithItsContents) {
  fs::path kept;
  {
    const ScratchDir a("milepost_scratch_test");
    const ScratchDir b("milepost_scratch_test");
    ASSERT_TRUE(fs::is_directory(a.path()));
    EXPECT_NE(a.path(), b.path());
    EXPECT_TRUE(fs::is_empty(a.path()));
    EXPECT_EQ(a.path().parent_path(), fs::temp_directory_path());
    EXPECT_EQ(a.path().filename().string().rfind("milepost_scratch_test_", 0), 0u) << a.path();
    EXPECT_EQ(a / "x.txt", a.path() / "x.txt");
    EXPECT_EQ(a.file("x.txt"), (a.path() / "x.txt").string());
    fs::create_directories(a / "sub" / "deeper");
    std::ofstream(a / "sub" / "deeper" / "file.txt") << "data";
    kept = a.path();
  }
  EXPECT_FALSE(fs::exists(kept));
}

}  // namespace
}  // namespace milepost::test
