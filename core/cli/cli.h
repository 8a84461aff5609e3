// Subcommands of the `roadwork` command-line tool.
#pragma once

#include <string>
#include <vector>

namespace roadwork::cli {

using Args = std::vector<std::string>;

int cmd_run(const Args& args);
int cmd_validate(const Args& args);
int cmd_plugins(const Args& args);

// git-style extensions: `roadwork foo ...` runs `roadwork-foo ...` from the same bin folder.
std::string executable_dir();
std::vector<std::string> external_commands();  // "eval", "sim", ...
int run_external(const std::string& name, const Args& args);  // returns only on failure

bool wants_help(const Args& args);

}  // namespace roadwork::cli
