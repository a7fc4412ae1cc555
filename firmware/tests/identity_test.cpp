// BLE address -> device_id (transmitted order) -> advertised name, as SPEC 2 and the server.
#include <gtest/gtest.h>
#include <string.h>

#include "moladis/core/identity.h"

namespace moladis {
namespace {

TEST(Identity, AddressIsReversedIntoTransmittedOrder) {
  uint8_t id[6] = {};
  ASSERT_TRUE(core::deviceIdFromAddress("f6:e5:d4:C3:b2:a1", id));
  const uint8_t expected[6] = {0xa1, 0xb2, 0xc3, 0xd4, 0xe5, 0xf6};
  EXPECT_EQ(0, memcmp(id, expected, 6));
}

TEST(Identity, NameUsesTheLastTwoDeviceIdBytesLikeTheServer) {
  // The server: f"MOLADIS-{header.device_id[-4:]}" with device_id "a1b2c3d4e5f6".
  const uint8_t id[6] = {0xa1, 0xb2, 0xc3, 0xd4, 0xe5, 0xf6};
  char name[16];
  ASSERT_TRUE(core::advertisedName(id, name, sizeof name));
  EXPECT_STREQ(name, "MOLADIS-e5f6");
  EXPECT_FALSE(core::advertisedName(id, name, 12));
}

TEST(Identity, MalformedAddressesAreRefused) {
  uint8_t id[6] = {1, 2, 3, 4, 5, 6};
  for (const char* bad : {"", "f6:e5:d4:c3:b2", "f6:e5:d4:c3:b2:a1:00", "f6-e5-d4-c3-b2-a1",
                          "g6:e5:d4:c3:b2:a1", "f6:e5:d4:c3:b2:a"}) {
    EXPECT_FALSE(core::deviceIdFromAddress(bad, id)) << bad;
  }
  EXPECT_FALSE(core::deviceIdFromAddress(nullptr, id));
  EXPECT_EQ(id[0], 1);
}

}  // namespace
}  // namespace moladis
