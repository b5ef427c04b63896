// `sextant completion bash`: the bash completion the packages install, made from the CLI's
// own option tables. Checked by running it in bash (COMP_WORDS as bash sets them on TAB)
// against what `sextant --help` and `sextant COMMAND --help` print: CLI11's own listing, not
// the walk that wrote the script.
#include <gtest/gtest.h>

#include <algorithm>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "support/cli.h"

namespace sextant {
namespace {

using namespace ::sextant::testing;

/// Words of a space-separated list, sorted.
std::set<std::string> words_of(const std::string& text) {
  std::istringstream in(text);
  std::set<std::string> words;
  for (std::string w; in >> w;) words.insert(w);
  return words;
}

/// The sub-commands `sextant ARGS --help` lists under "Subcommands:".
std::set<std::string> listed_subcommands(const std::string& help) {
  std::set<std::string> names;
  std::istringstream lines(help);
  bool inside = false;
  for (std::string line; std::getline(lines, line);) {
    if (line == "Subcommands:") {
      inside = true;
    } else if (inside && line.rfind("  ", 0) == 0 && line.size() > 2 && line[2] != ' ') {
      names.insert(line.substr(2, line.find(' ', 2) - 2));
    } else if (inside && !line.empty() && line[0] != ' ') {
      inside = false;
    }
  }
  return names;
}

/// The long options `sextant ARGS --help` lists ("  --out TEXT   ...", "  -h,--help ...").
std::set<std::string> listed_options(const std::string& help) {
  std::set<std::string> names;
  const std::regex option(R"(^  (?:-\w,)?(--[\w-]+))");
  std::istringstream lines(help);
  for (std::string line; std::getline(lines, line);) {
    std::smatch m;
    if (std::regex_search(line, m, option)) names.insert(m[1]);
  }
  return names;
}

class CompletionCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test_dir();
    const CliRun script = sextant("completion bash", dir_);
    ASSERT_EQ(script.exit_code, 0) << script.err;
    write(dir_ / "sextant.bash", script.out);
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// What bash offers for the command line `words` (the last one being completed).
  std::set<std::string> complete(const std::vector<std::string>& words) {
    std::string array;
    for (const std::string& w : words) array += " '" + w + "'";
    write(dir_ / "complete.sh", "source '" + (dir_ / "sextant.bash").string() +
                                    "' || exit 3\nCOMP_WORDS=(" + array +
                                    ")\nCOMP_CWORD=$(( ${#COMP_WORDS[@]} - 1 ))\n"
                                    "COMPREPLY=()\n_sextant\necho \"${COMPREPLY[*]}\"\n");
    const std::string command = "cd '" + dir_.string() + "' && bash --norc --noprofile '" +
                                (dir_ / "complete.sh").string() + "' > '" +
                                (dir_ / "reply.txt").string() + "' 2>&1";
    EXPECT_EQ(std::system(command.c_str()), 0) << slurp(dir_ / "reply.txt");
    return words_of(slurp(dir_ / "reply.txt"));
  }

  fs::path dir_;
};

TEST_F(CompletionCli, OffersEverySubcommandTheHelpListsAndNoHiddenOne) {
  const std::set<std::string> listed = listed_subcommands(sextant("--help", dir_).out);
  ASSERT_GE(listed.size(), 6u);  // analyze, sim, plot, campaign, generate, bench (+ DDS ones)
  EXPECT_EQ(complete({"sextant", ""}), listed);
  EXPECT_EQ(listed.count("completion"), 0u);  // hidden
  EXPECT_EQ(complete({"sextant", "ca"}), (std::set<std::string>{"campaign"}));
  EXPECT_EQ(complete({"sextant", "--v"}), (std::set<std::string>{"--version"}));
}

TEST_F(CompletionCli, OffersEachCommandsOwnOptions) {
  const std::set<std::string> listed = listed_subcommands(sextant("--help", dir_).out);
  for (const std::string& command : listed) {
    const std::set<std::string> options = listed_options(sextant(command + " --help", dir_).out);
    ASSERT_FALSE(options.empty()) << command;
    std::set<std::string> offered;
    for (const std::string& o : complete({"sextant", command, "--"})) offered.insert(o);
    EXPECT_EQ(offered, options) << command;
  }
}

TEST_F(CompletionCli, NestedCommandsChoicesAndFiles) {
  const std::set<std::string> formats{"png", "svg"};
  EXPECT_EQ(complete({"sextant", "sim", "scenario.yaml", "--format", ""}), formats);
  EXPECT_EQ(complete({"sextant", "analyze", "f.yaml", "--method", ""}),
            (std::set<std::string>{"auto", "dense", "sparse"}));
  EXPECT_TRUE(complete({"sextant", "generate", "henneberg", "--seed", ""}).empty());  // a number
  // A positional argument: file names (of the directory completed in).
  write(dir_ / "cube-scenario.yaml", "");
  EXPECT_EQ(complete({"sextant", "sim", "cube-"}), (std::set<std::string>{"cube-scenario.yaml"}));
#ifdef SEXTANT_HAVE_DDS
  EXPECT_EQ(complete({"sextant", "security", ""}),
            listed_subcommands(sextant("security --help", dir_).out));
  EXPECT_EQ(complete({"sextant", "security", "init", "--a"}), (std::set<std::string>{"--agents"}));
  EXPECT_EQ(complete({"sextant", "run", "x.yaml", "--mode", ""}),
            (std::set<std::string>{"lockstep", "realtime"}));
#endif
}

TEST_F(CompletionCli, OnlyBash) {
  const CliRun zsh = sextant("completion zsh", dir_);
  EXPECT_EQ(zsh.exit_code, 2);
  EXPECT_NE(zsh.err.find("zsh"), std::string::npos) << zsh.err;
  EXPECT_TRUE(zsh.out.empty());
}

}  // namespace
}  // namespace sextant
