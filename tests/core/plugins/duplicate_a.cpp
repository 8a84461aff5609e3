// Two libraries exporting the same node type name ("test.duplicate"); the second is rejected.
#include <roadwork/plugin.h>

namespace {
class Dup : public roadwork::Node {
 public:
  static void contract(roadwork::Contract& c) { c.source(); }
  roadwork::Status process(roadwork::Context& ctx) override {
    ctx.finish();
    return roadwork::Status::ok();
  }
};
}  // namespace

ROADWORK_PLUGIN("duplicate_a", "1.0",
                roadwork::node_type<Dup>("test.duplicate", roadwork::kind::kUtility, "from library a"),
                roadwork::node_type<Dup>("test.only_in_a", roadwork::kind::kUtility, "unique to library a"))
