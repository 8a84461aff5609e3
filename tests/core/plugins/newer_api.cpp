// A plugin built against an API newer than the runtime's.
#include <roadwork/plugin.h>

extern "C" ROADWORK_PLUGIN_EXPORT const roadwork_plugin_v1* roadwork_plugin_entry(void) {
  static const roadwork_plugin_v1 p = {ROADWORK_ABI_VERSION, ROADWORK_API_VERSION + 1, "newer_api", "1.0", 0, nullptr};
  return &p;
}
