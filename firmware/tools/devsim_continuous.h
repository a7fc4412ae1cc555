// moladis-devsim --continuous: the detector and the pipeline over a whole session stream.
#pragma once

namespace moladis {
namespace tools {

// argv as main's; returns the exit status.
int runContinuous(int argc, char** argv);

}  // namespace tools
}  // namespace moladis
