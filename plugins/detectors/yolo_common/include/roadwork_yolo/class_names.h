// Class names of a model and their mapping to roadwork::ObjectClass.
#pragma once

#include <string>
#include <vector>

#include <roadwork/status.h>

namespace roadwork::yolo {

// Parses Ultralytics' `names` metadata: a Python dict literal "{0: 'barrier', 1: 'cone'}"; also
// accepts a list "['barrier', 'cone']" or JSON. Indices must be 0..n-1.
Status parse_names(const std::string& text, std::vector<std::string>* names);

// ObjectClass id for a model class name, -1 when it is none of the four. Case, spaces and
// hyphens are ignored; common spellings are accepted ("cone", "vertical_panel_pass_left", ...).
int object_class_for_name(const std::string& name);

}  // namespace roadwork::yolo
