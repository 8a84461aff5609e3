// A plugin whose entry point answers with an ABI number the runtime does not have.
#include <roadwork/plugin.h>

extern "C" ROADWORK_PLUGIN_EXPORT const roadwork_plugin_v1* roadwork_plugin_entry(void) {
  static const roadwork_plugin_v1 p = {ROADWORK_ABI_VERSION + 41, ROADWORK_API_VERSION, "wrong_abi", "1.0", 0, nullptr};
  return &p;
}
