#include "milepost/launch/launch_file.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "milepost/common/config.hpp"
#include "scratch_dir.hpp"

namespace milepost::launch {
namespace {
namespace fs = std::filesystem;
using config::ConfigError;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

class LaunchFileTest : public ::testing::Test {
 protected:

  std::string write(const std::string& rel, const std::string& text) {
    const fs::path p = dir_ / rel;
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
    return p.string();
  }
  std::string write_executable(const std::string& rel) {
    const std::string p = write(rel, "#!/bin/sh\nexit 0\n");
    ::chmod(p.c_str(), 0755);
    return p;
  }
  LaunchFile load(const std::string& text) {
    return load_launch_file(write("launch/graph.yaml", text), LoadOptions{(dir_ / "bin").string()});
  }
  // The line a bad file is refused at, checking the message names the file and the line too.
  int error_line(const std::string& text, const std::string& expected_problem) {
    try {
      load(text);
    } catch (const ConfigError& e) {
      const std::string file = (dir_ / "launch/graph.yaml").string();
      EXPECT_EQ(e.file(), file);
      EXPECT_THAT(e.what(), HasSubstr(file + ":" + std::to_string(e.line())));
      EXPECT_THAT(e.problem(), HasSubstr(expected_problem));
      return e.line();
    }
    ADD_FAILURE() << "the launch file was accepted";
    return -1;
  }

  ::milepost::test::ScratchDir scratch_{"milepost_launch_file"};
  const fs::path dir_ = scratch_.path();
};

TEST_F(LaunchFileTest, GoodFileRoundTripsIntoTheModel) {
  write("config/talker.yaml", "rate_hz: 10\n");
  const LaunchFile lf = load(R"(# a graph
stop_timeout_s: 2.5
environment: {MILEPOST_LOG_LEVEL: info}
processes:
  - name: talker
    executable: /bin/sh
    args: [-c, "echo hi", "${LAUNCH_DIR}/x"]
    config: ../config/talker.yaml
    set: {rate_hz: 50, topics: [a, b]}
    environment: {FOO: bar}
    restart: on-failure
    max_restarts: 4
    restart_delay_s: 0.25
    required: true
    start_delay_s: 1.5
  - name: listener-2
    executable: /bin/sh
)");
  EXPECT_EQ(lf.path, (dir_ / "launch/graph.yaml").string());
  EXPECT_EQ(lf.dir, (dir_ / "launch").string());
  EXPECT_DOUBLE_EQ(lf.stop_timeout_s, 2.5);
  EXPECT_EQ(lf.environment.at("MILEPOST_LOG_LEVEL"), "info");
  ASSERT_EQ(lf.processes.size(), 2u);

  const ProcessSpec& t = lf.processes[0];
  EXPECT_EQ(t.name, "talker");
  EXPECT_EQ(t.line, 5);
  EXPECT_EQ(t.executable, "/bin/sh");
  EXPECT_THAT(t.args, ElementsAre("-c", "echo hi", (dir_ / "launch/x").string()));
  EXPECT_EQ(t.config, (dir_ / "config/talker.yaml").string());
  EXPECT_THAT(t.overrides, ElementsAre("rate_hz=50", "topics=[a, b]"));
  EXPECT_EQ(t.environment.at("FOO"), "bar");
  EXPECT_EQ(t.restart, RestartPolicy::OnFailure);
  EXPECT_EQ(t.max_restarts, 4);
  EXPECT_DOUBLE_EQ(t.restart_delay_s, 0.25);
  EXPECT_TRUE(t.required);
  EXPECT_DOUBLE_EQ(t.start_delay_s, 1.5);
  EXPECT_THAT(t.command(), ElementsAre("/bin/sh", "-c", "echo hi", (dir_ / "launch/x").string(), "--config",
                                       (dir_ / "config/talker.yaml").string(), "--set", "rate_hz=50",
                                       "--set", "topics=[a, b]"));
  const auto env = lf.environment_of(t);
  EXPECT_EQ(env.at("MILEPOST_LOG_LEVEL"), "info");
  EXPECT_EQ(env.at("FOO"), "bar");

  const ProcessSpec& l = lf.processes[1];
  EXPECT_EQ(l.name, "listener-2");
  EXPECT_EQ(l.line, 16);
  EXPECT_TRUE(l.args.empty());
  EXPECT_TRUE(l.config.empty());
  EXPECT_EQ(l.restart, RestartPolicy::Never);
  EXPECT_EQ(l.max_restarts, 3);
  EXPECT_DOUBLE_EQ(l.restart_delay_s, 0.5);
  EXPECT_FALSE(l.required);
  EXPECT_THAT(l.command(), ElementsAre("/bin/sh"));
}

TEST_F(LaunchFileTest, DefaultsApplyWhenOptionalKeysAreAbsent) {
  const LaunchFile lf = load("processes:\n  - {name: a, executable: /bin/sh}\n");
  EXPECT_DOUBLE_EQ(lf.stop_timeout_s, 5.0);
  EXPECT_TRUE(lf.environment.empty());
}

TEST_F(LaunchFileTest, ProcessEnvironmentOverridesFileEnvironment) {
  const LaunchFile lf = load(R"(environment: {A: file, B: file}
processes:
  - name: p
    executable: /bin/sh
    environment: {B: process}
)");
  const auto env = lf.environment_of(lf.processes[0]);
  EXPECT_EQ(env.at("A"), "file");
  EXPECT_EQ(env.at("B"), "process");
}

TEST_F(LaunchFileTest, UnknownTopLevelKeyNamesItsLine) {
  EXPECT_EQ(error_line("processes:\n  - {name: a, executable: /bin/sh}\nstop_timeout: 3\n", "unknown key"), 3);
}

TEST_F(LaunchFileTest, UnknownProcessKeyNamesItsLine) {
  EXPECT_EQ(error_line(R"(processes:
  - name: a
    executable: /bin/sh
    argz: [x]
)", "unknown key"), 4);
}

TEST_F(LaunchFileTest, WrongTypeNamesItsLine) {
  EXPECT_EQ(error_line(R"(processes:
  - name: a
    executable: /bin/sh
    args: --verbose
)", "must be a list"), 4);
  EXPECT_EQ(error_line(R"(processes:
  - name: a
    executable: /bin/sh

    max_restarts: many
)", "must be an integer"), 5);
  EXPECT_EQ(error_line(R"(processes:
  - name: a
    executable: /bin/sh
    required: perhaps
)", "must be a boolean"), 4);
  EXPECT_EQ(error_line("stop_timeout_s: -1\nprocesses:\n  - {name: a, executable: /bin/sh}\n", ">= 0"), 1);
  EXPECT_EQ(error_line("processes: {name: a}\n", "must be a list"), 1);
}

TEST_F(LaunchFileTest, DuplicateNameNamesTheSecondLine) {
  EXPECT_EQ(error_line(R"(processes:
  - name: a
    executable: /bin/sh
  - name: b
    executable: /bin/sh
  - name: a
    executable: /bin/sh
)", "duplicate process name 'a' (first used at line 2)"), 6);
}

TEST_F(LaunchFileTest, BadRestartValueNamesItsLine) {
  EXPECT_EQ(error_line(R"(processes:
  - name: a
    executable: /bin/sh
    restart: always
)", "one of never, on-failure"), 4);
}

TEST_F(LaunchFileTest, MissingExecutableNamesTheEntryLine) {
  EXPECT_EQ(error_line(R"(processes:
  - name: a
    executable: /bin/sh
  - name: b
    args: [x]
)", "missing"), 4);
}

TEST_F(LaunchFileTest, MissingOrInvalidNameNamesTheLine) {
  EXPECT_EQ(error_line("processes:\n  - executable: /bin/sh\n", "needs a name"), 2);
  EXPECT_EQ(error_line("processes:\n  - name: a.b\n    executable: /bin/sh\n", "not a valid name"), 2);
}

TEST_F(LaunchFileTest, ExecutableNotFoundNamesItsLine) {
  EXPECT_EQ(error_line(R"(processes:
  - name: a
    executable: milepost-no-such-program-anywhere
)", "not found"), 3);
  EXPECT_EQ(error_line(R"(processes:
  - name: a
    executable: ./missing.sh
)", "is not an executable file"), 3);
}

TEST_F(LaunchFileTest, MissingConfigFileNamesItsLine) {
  EXPECT_EQ(error_line(R"(processes:
  - name: a
    executable: /bin/sh
    config: nowhere.yaml
)", "does not exist"), 4);
}

TEST_F(LaunchFileTest, YamlSyntaxErrorNamesItsLine) {
  EXPECT_EQ(error_line("processes:\n  - name: a\n    args: [unclosed\n", ""), 4);
}

TEST_F(LaunchFileTest, EmptyFileAndEmptyProcessListAreRefused) {
  EXPECT_THROW(load(""), ConfigError);
  EXPECT_EQ(error_line("processes: []\n", "is empty"), 1);
  EXPECT_EQ(error_line("stop_timeout_s: 1\n", "missing"), 1);
}

TEST_F(LaunchFileTest, RepeatedKeyIsRefused) {
  EXPECT_EQ(error_line("processes:\n  - name: a\n    executable: /bin/sh\n    executable: /bin/true\n",
                       "given twice"),
            4);
}

TEST_F(LaunchFileTest, SetOverrideAppendsToThatProcessAfterTheFilesOwn) {
  LaunchFile lf = load(R"(processes:
  - {name: a, executable: /bin/sh, set: {rate_hz: 10}}
  - {name: b, executable: /bin/sh}
)");
  apply_override(lf, "a.rate_hz=50");
  apply_override(lf, "a.filter.gain=0.5=x");
  EXPECT_THAT(lf.processes[0].overrides, ElementsAre("rate_hz=10", "rate_hz=50", "filter.gain=0.5=x"));
  EXPECT_THAT(lf.processes[0].command(),
              ElementsAre("/bin/sh", "--set", "rate_hz=10", "--set", "rate_hz=50", "--set", "filter.gain=0.5=x"));
  EXPECT_TRUE(lf.processes[1].overrides.empty());
}

TEST_F(LaunchFileTest, SetOverrideForUnknownProcessOrMalformedIsRefused) {
  LaunchFile lf = load("processes:\n  - {name: a, executable: /bin/sh}\n");
  try {
    apply_override(lf, "nobody.rate_hz=1");
    FAIL() << "accepted an unknown process";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.problem(), HasSubstr("no process named 'nobody'"));
    EXPECT_THAT(e.problem(), HasSubstr("processes: a"));
  }
  EXPECT_THROW(apply_override(lf, "a.rate_hz"), ConfigError);
  EXPECT_THROW(apply_override(lf, "rate_hz=1"), ConfigError);
  EXPECT_THROW(apply_override(lf, "a.=1"), ConfigError);
  EXPECT_THROW(apply_override(lf, ".x=1"), ConfigError);
  EXPECT_TRUE(lf.processes[0].overrides.empty());
}

TEST_F(LaunchFileTest, LaunchDirAndBinDirAreExpanded) {
  const LaunchFile lf = load(R"(environment: {DATA: "${LAUNCH_DIR}/data"}
processes:
  - name: a
    executable: /bin/sh
    args: ["${LAUNCH_DIR}/script.sh", "--tool=${BIN_DIR}/tool", "${HOME}"]
    set: {map: "${LAUNCH_DIR}/map"}
)");
  const std::string launch_dir = (dir_ / "launch").string();
  EXPECT_THAT(lf.processes[0].args,
              ElementsAre(launch_dir + "/script.sh", "--tool=" + (dir_ / "bin").string() + "/tool", "${HOME}"));
  EXPECT_THAT(lf.processes[0].overrides, ElementsAre("map=" + launch_dir + "/map"));
  EXPECT_EQ(lf.environment.at("DATA"), launch_dir + "/data");
}

TEST_F(LaunchFileTest, RelativeConfigIsResolvedAgainstTheLaunchFileDirectory) {
  write("components/x/config/talker.yaml", "rate_hz: 1\n");
  write("launch/local.yaml", "rate_hz: 2\n");
  const LaunchFile lf = load(R"(processes:
  - {name: a, executable: /bin/sh, config: ../components/x/config/talker.yaml}
  - {name: b, executable: /bin/sh, config: local.yaml}
  - {name: c, executable: /bin/sh, config: "${LAUNCH_DIR}/local.yaml"}
)");
  EXPECT_EQ(lf.processes[0].config, (dir_ / "components/x/config/talker.yaml").string());
  EXPECT_EQ(lf.processes[1].config, (dir_ / "launch/local.yaml").string());
  EXPECT_EQ(lf.processes[2].config, (dir_ / "launch/local.yaml").string());
}

TEST_F(LaunchFileTest, ExecutablePathWithSlashIsRelativeToTheLaunchFile) {
  const std::string script = write_executable("tools/run.sh");
  const LaunchFile lf = load("processes:\n  - {name: a, executable: ../tools/run.sh}\n");
  EXPECT_EQ(lf.processes[0].executable, script);
}

TEST_F(LaunchFileTest, BareExecutableIsSearchedInBinDirBeforePath) {
  const std::string in_bin = write_executable("bin/sh");
  const LaunchFile lf = load(R"(processes:
  - {name: a, executable: sh}
  - {name: b, executable: env}
)");
  EXPECT_EQ(lf.processes[0].executable, in_bin);
  EXPECT_TRUE(fs::path(lf.processes[1].executable).is_absolute());
  EXPECT_EQ(fs::path(lf.processes[1].executable).filename(), "env");
}

TEST_F(LaunchFileTest, DomainIdGoesToEveryProcessAboveTheFilesValue) {
  LaunchFile lf = load(R"(environment: {MILEPOST_DOMAIN_ID: "3"}
processes:
  - {name: a, executable: /bin/sh}
  - {name: b, executable: /bin/sh, environment: {MILEPOST_DOMAIN_ID: "4"}}
)");
  apply_domain_id(lf, 17);
  EXPECT_EQ(lf.environment_of(lf.processes[0]).at("MILEPOST_DOMAIN_ID"), "17");
  EXPECT_EQ(lf.environment_of(lf.processes[1]).at("MILEPOST_DOMAIN_ID"), "17");
  EXPECT_THROW(apply_domain_id(lf, 233), std::invalid_argument);
  EXPECT_THROW(apply_domain_id(lf, -1), std::invalid_argument);
}

TEST_F(LaunchFileTest, DescribeShowsCommandEnvironmentAndPolicy) {
  LaunchFile lf = load(R"(processes:
  - name: a
    executable: /bin/sh
    args: [-c, "echo 'hi there'"]
    environment: {FOO: bar}
    restart: on-failure
    max_restarts: 2
    required: true
)");
  const std::string text = describe(lf);
  EXPECT_THAT(text, HasSubstr("a:\n  command: /bin/sh -c 'echo '\\''hi there'\\'''\n"));
  EXPECT_THAT(text, HasSubstr("environment: FOO=bar"));
  EXPECT_THAT(text, HasSubstr("restart: on-failure (max_restarts 2, restart_delay_s 0.5)"));
  EXPECT_THAT(text, HasSubstr("required: true"));
}

TEST(ShellQuote, QuotesOnlyWhatAShellWouldSplitOrExpand) {
  EXPECT_EQ(shell_quote({"/bin/x", "--set", "a.b=1,2", ""}), "/bin/x --set a.b=1,2 ''");
  EXPECT_EQ(shell_quote({"$HOME", "it's"}), "'$HOME' 'it'\\''s'");
}

}  // namespace
}  // namespace milepost::launch
