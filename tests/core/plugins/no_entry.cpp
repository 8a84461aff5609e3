// A shared library that is not a roadwork plugin.
extern "C" __attribute__((visibility("default"))) int some_function(void) { return 42; }
