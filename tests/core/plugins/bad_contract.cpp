// Node types whose self-description is inconsistent: each is rejected with its reason, the
// valid one in the same library still loads.
#include <roadwork/plugin.h>

namespace {
struct Base : roadwork::Node {
  roadwork::Status process(roadwork::Context&) override { return roadwork::Status::ok(); }
};
struct TwoPorts : Base {
  static void contract(roadwork::Contract& c) {
    c.input("IN", "X");
    c.input("IN", "X");
  }
};
struct BadDefault : Base {
  static void contract(roadwork::Contract& c) {
    c.input("IN", "X");
    c.option_double("ratio", 5.0).range(0, 1);
  }
};
struct Fine : Base {
  static void contract(roadwork::Contract& c) { c.input("IN", "X"); }
};
}  // namespace

ROADWORK_PLUGIN("bad_contract", "1.0",
                roadwork::node_type<TwoPorts>("test.two_ports", roadwork::kind::kUtility, "port declared twice"),
                roadwork::node_type<BadDefault>("test.bad_default", roadwork::kind::kUtility, "default out of range"),
                roadwork::node_type<Fine>("test.bad_kind", "gizmo", "unknown kind"),
                roadwork::node_type<Fine>("test.fine", roadwork::kind::kUtility, "loads"))
