// The sketch's two entry points, kept out of moladis.ino so that the .ino needs none of the
// IDE's prototype generation and every line of the firmware is plain C++ (gnu++14).
#pragma once

namespace moladis {
namespace app {

void setup();
void loop();

}  // namespace app
}  // namespace moladis
