// Maps the class ids of another team's YOLO-format set onto the model's four classes by name, as
// its data.yaml gives them (`names:` as a list or as an id -> name map). A set labels its own
// things: a "road-cone" is our traffic_cone, a "car" none of ours. Boxes of classes with no
// counterpart are dropped from the truth (the detector must not fire on them: a box there is a
// false positive), and the model's classes that no name maps to are ones the set cannot grade;
// any box of those is a box "of another class" (the report counts the images that have one).
#pragma once

#include <array>
#include <map>
#include <string>

#include <roadwork/messages.h>

namespace roadwork::evaldet {

struct ClassMap {
  std::map<int, int> to_model;             // set id -> model class; ids not here are other things
  std::map<int, std::string> names;        // set id -> its name, for the report
  std::array<bool, kNumClasses> labelled{};  // model classes the set has a name for
  std::string source;                      // the data.yaml it came from; empty: the model's own ids
};

// The model class a set's class name stands for, or -1. Case, spaces, '-' and '_' do not count;
// besides the model's own names, the usual names of a traffic cone ("cone", "road cone", "safety
// cone", "traffic cone", "pylon") map to traffic_cone.
int model_class_for_name(const std::string& name);

// Reads FILE's `names`. Returns false with *err naming the file and what was wrong.
bool read_class_map(const std::string& file, ClassMap* map, std::string* err);

// The map of a set folder: DIR/data.yaml, else DIR/../data.yaml (Roboflow and Ultralytics put it
// beside the split folders), else the identity on the model's classes (a rendered set).
bool class_map_for_set(const std::string& dir, ClassMap* map, std::string* err);

}  // namespace roadwork::evaldet
