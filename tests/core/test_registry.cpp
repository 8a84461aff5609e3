// Plugin loading: what is accepted, what is rejected and why.
#include <gtest/gtest.h>

#include "roadwork_core/registry.h"
#include "test_support.h"

using namespace roadwork::core;

namespace {

std::string plugin_dir(const std::string& name) { return std::string(ROADWORK_BINARY_DIR) + "/tests/plugins/" + name; }

const RejectedCandidate* rejected_with(const Registry& r, const std::string& fragment) {
  for (const auto& c : r.rejected())
    if ((c.path + " " + c.what + " " + c.reason).find(fragment) != std::string::npos) return &c;
  return nullptr;
}

}  // namespace

TEST(Registry, BuiltinFolderHoldsTheExamples) {
  Registry r;
  r.load_default();
  const NodeTypeInfo* t = r.find("example.scale");
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->kind, "utility");
  EXPECT_EQ(t->library_name, "roadwork_examples");
  EXPECT_EQ(t->version, "1.0.0");  // the library's version when the type gives none
  ASSERT_EQ(t->contract.inputs().size(), 2u);
  EXPECT_EQ(t->contract.inputs()[1].policy, roadwork::InputPolicy::kSample);
  EXPECT_NE(Registry::builtin_plugin_dir().find("roadwork/plugins"), std::string::npos);
}

TEST(Registry, WrongAbiIsRejected) {
  Registry r;
  r.load_path(plugin_dir("wrong_abi"));
  const auto* c = rejected_with(r, "ABI version " + std::to_string(ROADWORK_ABI_VERSION + 41));
  ASSERT_NE(c, nullptr);
  EXPECT_NE(c->reason.find("needs exactly " + std::to_string(ROADWORK_ABI_VERSION)), std::string::npos) << c->reason;
  EXPECT_TRUE(r.types().empty());
}

TEST(Registry, NewerApiIsRejected) {
  Registry r;
  r.load_path(plugin_dir("newer_api"));
  ASSERT_NE(rejected_with(r, "newer than the runtime"), nullptr);
}

TEST(Registry, LibraryWithoutEntryIsRejected) {
  Registry r;
  r.load_path(plugin_dir("no_entry"));
  ASSERT_NE(rejected_with(r, "no entry point 'roadwork_plugin_entry'"), nullptr);
}

TEST(Registry, DlopenFailureCarriesDlerror) {
  Registry r;
  r.load_path(plugin_dir("unresolved"));
  const auto* c = rejected_with(r, "dlopen failed");
  ASSERT_NE(c, nullptr);
  EXPECT_NE(c->reason.find("roadwork_test_symbol_that_does_not_exist"), std::string::npos) << c->reason;
}

TEST(Registry, NotALibraryAtAll) {
  const std::string dir = rwtest::temp_dir("junk-plugin");
  rwtest::write_file(dir, "libjunk.so", "this is not an ELF file\n");
  Registry r;
  r.load_path(dir);
  ASSERT_NE(rejected_with(r, "libjunk.so library dlopen failed"), nullptr);
}

TEST(Registry, DuplicateTypeNameKeepsTheFirst) {
  Registry r;
  r.load_path(plugin_dir("duplicate"));
  const NodeTypeInfo* t = r.find("test.duplicate");
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->summary, "from library a");
  EXPECT_NE(r.find("test.only_in_a"), nullptr);
  EXPECT_NE(r.find("test.only_in_b"), nullptr) << "the rest of the second library still loads";
  const auto* c = rejected_with(r, "duplicate node type 'test.duplicate'");
  ASSERT_NE(c, nullptr);
  EXPECT_NE(c->path.find("librwtest_dup_b.so"), std::string::npos);
  EXPECT_NE(c->reason.find("librwtest_dup_a.so"), std::string::npos);
}

TEST(Registry, InconsistentContractsAreRejected) {
  Registry r;
  r.load_path(plugin_dir("bad_contract"));
  EXPECT_NE(rejected_with(r, "input port 'IN' declared twice"), nullptr);
  EXPECT_NE(rejected_with(r, "default of option 'ratio' is outside its range"), nullptr);
  EXPECT_NE(rejected_with(r, "unknown kind 'gizmo'"), nullptr);
  EXPECT_NE(r.find("test.fine"), nullptr);
  EXPECT_EQ(r.types().size(), 1u);
}

TEST(Registry, MissingSearchPathEntryIsReported) {
  Registry r;
  r.load_path("/nonexistent/plugins");
  ASSERT_NE(rejected_with(r, "no such file or folder"), nullptr);
}

TEST(Registry, EnvironmentPathComesFirst) {
  ::setenv("ROADWORK_PLUGIN_PATH", (plugin_dir("duplicate") + ":" + plugin_dir("no_entry")).c_str(), 1);
  auto path = Registry::default_search_path();
  ::unsetenv("ROADWORK_PLUGIN_PATH");
  ASSERT_EQ(path.size(), 3u);
  EXPECT_EQ(path[0], plugin_dir("duplicate"));
  EXPECT_EQ(path[1], plugin_dir("no_entry"));
  EXPECT_EQ(path[2], Registry::builtin_plugin_dir());
}
