#include <gtest/gtest.h>

#include "test_support.h"

namespace moladis {
namespace frame_spec {
namespace test {
void registerVectorTests();
}  // namespace test
}  // namespace frame_spec
}  // namespace moladis

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  // One test per vector, registered from the index at run time so a new vector needs no code.
  moladis::frame_spec::test::registerVectorTests();
  return RUN_ALL_TESTS();
}
