// Option values from graph files, checked against a node type's schema.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <roadwork/contract.h>
#include <roadwork/options.h>

#include "roadwork_core/diagnostics.h"
#include "roadwork_core/graph_file.h"

namespace roadwork::core {

// Builds the complete, typed option set of one node: defaults for everything not given,
// every given value parsed and range-checked, paths resolved (and checked when must_exist).
// Every problem is reported; the result is only meaningful when none was.
Options resolve_options(const Contract& contract, const std::vector<std::pair<std::string, RawValue>>& given,
                        const std::string& node, const SourceLoc& node_loc, Diagnostics& diags);

// Parses one value for one spec; returns false with `error` set when it does not fit.
bool parse_option_value(const OptionSpec& spec, const RawValue& raw, OptionValue* out, std::string* error);

}  // namespace roadwork::core
