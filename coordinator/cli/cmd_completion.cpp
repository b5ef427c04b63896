// `sextant completion bash`: a bash completion script for `sextant`, written from the CLI's own
// option tables (the sub-commands and options CLI11 holds once main() has added them all), so
// that it cannot drift from them. Hidden from --help: the build runs it to install
// share/bash-completion/completions/sextant (docs/install.md).
//
// What it completes: sub-commands (nested ones too: `security init`), each command's options,
// the value of an option that takes one: its choices where a validator names them
// (CLI::IsMember: "{lockstep,realtime}"), directories for a directory, nothing for a number,
// else file names; file names for positional arguments.
#include <iostream>
#include <memory>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "cli.h"

namespace sextant::cli {

namespace {

/// How the value of an option is completed.
std::string value_completion(const CLI::Option& option) {
  const std::string type = option.get_type_name();
  std::smatch choices;
  if (std::regex_search(type, choices, std::regex(R"(\{([^{}]*)\})"))) {
    std::string words = choices[1];
    for (char& c : words) {
      if (c == ',') c = ' ';
    }
    return "COMPREPLY=($(compgen -W '" + words + "' -- \"$cur\"))";
  }
  if (type.find("DIR") != std::string::npos) {
    return "compopt -o filenames 2> /dev/null; COMPREPLY=($(compgen -d -- \"$cur\"))";
  }
  if (std::regex_search(type, std::regex(R"(^(INT|UINT|FLOAT|NUMBER)\b)"))) {
    return "COMPREPLY=()";  // a number: nothing to offer
  }
  return "compopt -o filenames 2> /dev/null; COMPREPLY=($(compgen -f -- \"$cur\"))";
}

bool hidden(const CLI::App& command) { return command.get_group().empty(); }

bool takes_value(const CLI::Option& option) {
  return option.get_type_size_max() > 0 && option.get_items_expected_max() > 0;
}

/// The command paths ("", "/run", "/security/init") of `command` and its visible descendants,
/// with the bash of each: its case arm and the arms completing its options' values.
struct Script {
  std::vector<std::string> paths;
  std::ostringstream commands;  // case "$path" arms: words of the command
  std::ostringstream values;    // case "$path:$prev" arms: values of an option
};

/// The options of `command`, with those of its option groups (CLI11 keeps a group as a
/// sub-command without a name).
std::vector<const CLI::Option*> options_of(const CLI::App& command) {
  std::vector<const CLI::Option*> options = command.get_options();
  for (const CLI::App* group :
       command.get_subcommands([](const CLI::App* child) { return child->get_name().empty(); })) {
    for (const CLI::Option* option : options_of(*group)) options.push_back(option);
  }
  return options;
}

void walk(const CLI::App& command, const std::string& path, Script& script) {
  script.paths.push_back(path);
  std::string words, subcommands;
  bool positionals = false;
  for (const CLI::Option* option : options_of(command)) {
    if (!option->nonpositional()) {
      positionals = true;
      continue;
    }
    std::vector<std::string> names;
    for (const std::string& s : option->get_snames()) names.push_back("-" + s);
    for (const std::string& l : option->get_lnames()) names.push_back("--" + l);
    for (const std::string& name : names) {
      words += (words.empty() ? "" : " ") + name;
      if (takes_value(*option)) {
        script.values << "    '" << path << ":" << name << "') " << value_completion(*option)
                      << "; return ;;\n";
      }
    }
  }
  const std::vector<const CLI::App*> children = command.get_subcommands(
      [](const CLI::App* child) { return !child->get_name().empty() && !hidden(*child); });
  for (const CLI::App* child : children) {
    subcommands += (subcommands.empty() ? "" : " ") + child->get_name();
  }
  script.commands << "    '" << path << "') options='" << words << "'; commands='" << subcommands
                  << "'; files=" << (positionals ? 1 : 0) << " ;;\n";
  for (const CLI::App* child : children) walk(*child, path + "/" + child->get_name(), script);
}

std::string bash_completion(const CLI::App& root) {
  Script script;
  walk(root, "", script);
  std::string known;
  for (const std::string& path : script.paths) {
    if (!path.empty()) known += (known.empty() ? "" : "|") + ("'" + path + "'");
  }
  const std::string name = root.get_name();
  std::ostringstream out;
  out << "# bash completion for " << name << ", written by `" << name
      << " completion bash` from its own option tables.\n"
      << "_" << name << "() {\n"
      << "  local cur=\"${COMP_WORDS[COMP_CWORD]}\" prev=\"${COMP_WORDS[COMP_CWORD-1]}\"\n"
      << "  local path='' i options commands files\n"
      << "  # The sub-commands named so far, e.g. /security/init.\n"
      << "  for ((i = 1; i < COMP_CWORD; i++)); do\n"
      << "    case \"$path/${COMP_WORDS[i]}\" in\n"
      << "      " << known << ") path=\"$path/${COMP_WORDS[i]}\" ;;\n"
      << "    esac\n"
      << "  done\n"
      << "  case \"$path:$prev\" in\n"
      << script.values.str() << "  esac\n"
      << "  case \"$path\" in\n"
      << script.commands.str() << "  esac\n"
      << "  if [[ \"$cur\" == -* ]]; then\n"
      << "    COMPREPLY=($(compgen -W \"$options\" -- \"$cur\"))\n"
      << "    return\n"
      << "  fi\n"
      << "  COMPREPLY=($(compgen -W \"$commands\" -- \"$cur\"))\n"
      << "  if [[ $files == 1 ]]; then\n"
      << "    compopt -o filenames 2> /dev/null\n"
      << "    COMPREPLY+=($(compgen -f -- \"$cur\"))\n"
      << "  fi\n"
      << "}\n"
      << "complete -F _" << name << " " << name << "\n";
  return out.str();
}

}  // namespace

void add_completion(CLI::App& app, Context& context) {
  CLI::App* cmd = app.add_subcommand(
      "completion", "Print a shell completion script for sextant (bash), made from its options");
  cmd->group("");  // hidden: the build installs its output (docs/install.md)
  auto shell = std::make_shared<std::string>();
  cmd->add_option("shell", *shell, "The shell")->required()->check(CLI::IsMember({"bash"}));
  cmd->callback([&app, &context, shell] {
    if (*shell == "bash") std::cout << bash_completion(app);
    context.exit_code = 0;
  });
}

}  // namespace sextant::cli
