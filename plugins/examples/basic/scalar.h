// A message type defined by a plugin rather than the SDK: any struct with a kType string works.
// Plugins that exchange it include this header.
#pragma once

namespace roadwork_examples {

struct Scalar {
  static constexpr const char* kType = "example.SCALAR";
  double value = 0.0;
};

}  // namespace roadwork_examples
