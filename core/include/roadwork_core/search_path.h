// Where the runtime looks for what a graph names: plugin libraries, and the files a graph's
// paths point at (subgraphs, scenarios, models) when they are not beside the graph file.
#pragma once

#include <string>
#include <vector>

namespace roadwork::core {

// The folder of libroadwork_core: <prefix>/lib in an install, build/lib in a build tree. The
// built-in plugin folder and the shipped graphs are found relative to it.
std::string runtime_library_dir();

// Folders listed in a plugin-path file, one per line ('#' starts a comment; a relative line is
// relative to the file's folder): $ROADWORK_CONFIG_DIR/plugin-path, else
// $XDG_CONFIG_HOME/roadwork/plugin-path, else ~/.config/roadwork/plugin-path. Empty if none.
std::vector<std::string> configured_plugin_dirs();
std::string plugin_path_file();  // the file configured_plugin_dirs() reads (it may not exist)

// The folders a relative path of a graph file is looked up in after the graph file's own
// folder: each folder of $ROADWORK_GRAPH_PATH, then the shipped graphs folder (the installed
// share/roadwork/graphs, or the source tree's graphs/ for a build-tree runtime). A copy of a
// shipped graph placed elsewhere therefore runs unchanged: `../scenarios/x.yaml` resolves against
// the shipped graphs folder when no such file lies beside the copy.
std::vector<std::string> graph_search_path();

// `path` resolved against `base_dir`, or, when no file is there, against the first folder of
// graph_search_path() that has it. `looked` (optional) gets every place tried, in order.
std::string resolve_graph_path(const std::string& path, const std::string& base_dir,
                               std::vector<std::string>* looked = nullptr);

}  // namespace roadwork::core
