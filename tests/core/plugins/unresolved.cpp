// Links, but dlopen(RTLD_NOW) fails: the symbol below is defined nowhere.
#include <roadwork/plugin.h>

extern "C" int roadwork_test_symbol_that_does_not_exist(void);

namespace {
class Nothing : public roadwork::Node {
 public:
  static void contract(roadwork::Contract& c) { c.source(); }
  roadwork::Status process(roadwork::Context& ctx) override {
    ctx.finish();
    return roadwork_test_symbol_that_does_not_exist() ? roadwork::Status::ok() : roadwork::Status::internal("x");
  }
};
}  // namespace

ROADWORK_PLUGIN("unresolved", "1.0", roadwork::node_type<Nothing>("test.unresolved", roadwork::kind::kUtility, "never loads"))
