// Subcommands of `roadwork map` (the roadwork-map executable).
#pragma once

#include <string>
#include <vector>

namespace roadwork::map {
struct WzdxOptions;
}

namespace roadwork::map::cli {

using Args = std::vector<std::string>;  // the arguments after the subcommand's name

int cmd_ingest(const Args& args);  // roadwork map ingest --map STORE RUN_DIR|FILE...
int cmd_sites(const Args& args);   // roadwork map sites --map STORE [--json]
int cmd_wzdx(const Args& args);    // roadwork map wzdx --map STORE -o FILE
int cmd_diff(const Args& args);    // roadwork map diff --official FILE --map STORE
int cmd_serve(const Args& args);   // roadwork map serve --map STORE [--port N]
int cmd_bench(const Args& args);   // roadwork map bench ...

bool wants_help(const Args& args);
// Value of `--name VALUE` at args[*i] (advancing *i); false with a message when it is missing.
bool take_value(const Args& args, size_t* i, std::string* value);

// The feed's flags (cmd_wzdx.cpp), which `serve` takes too: their help text, and taking the one
// at args[*i]: 1 when it was one (advancing *i past its value), 0 when it is no feed flag, -1
// after printing why its value is bad.
const char* wzdx_flags_help();
int take_wzdx_flag(const Args& args, size_t* i, WzdxOptions* o);
// Exit code for a store that cannot be opened: 2 for a GeoPackage (a bad input file), 1 for a
// database that cannot be reached (a runtime failure).
int store_open_failure_code(const std::string& location);

}  // namespace roadwork::map::cli
