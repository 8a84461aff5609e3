// Subcommands of the `roadwork` command-line tool.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "roadwork_core/graph_builder.h"
#include "roadwork_core/graph_file.h"

namespace roadwork::cli {

using Args = std::vector<std::string>;

int cmd_run(const Args& args);
int cmd_validate(const Args& args);
int cmd_plugins(const Args& args);
int cmd_graph(const Args& args);

// git-style extensions: `roadwork foo ...` runs `roadwork-foo ...` from the same bin folder.
std::string executable_dir();
std::vector<std::string> external_commands();  // "eval", "sim", ...
int run_external(const std::string& name, const Args& args);  // returns only on failure

bool wants_help(const Args& args);

// --set NODE.OPTION=VALUE | PARAMETER=VALUE; false (with a message) on a malformed one.
bool parse_set(const std::string& kv, std::vector<core::Override>* out);
// GRAPH [--set K=V]... from args[first...] (run and validate's shape); false, with a message on
// stderr, for an unknown option, a second graph file or none.
bool parse_graph_args(const Args& args, size_t first, const char* command, std::string* graph,
                      std::vector<core::Override>* sets);
// The nodes that can drop packets in real-time mode, as a note after a valid graph.
void print_dropping_nodes(const core::BuiltGraph& g, FILE* f);

}  // namespace roadwork::cli
