// toml++'s compiled part, built into the static standcal (tools/CMakeLists.txt): the same
// Debian headers that build libtomlplusplus.so, with TOML_IMPLEMENTATION in this one unit,
// so that standcal needs no shared library beyond what it is linked with statically.
#define TOML_IMPLEMENTATION 1
#include <toml++/toml.h>
