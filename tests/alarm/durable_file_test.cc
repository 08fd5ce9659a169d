#include "durable_file.h"

#include <gtest/gtest.h>

namespace catenary::alarm::durable {
namespace {

// The journal's checksum is the CRC-32 of zlib and IEEE 802.3: its check value over
// "123456789" is 0xCBF43926, and a checksum continued over a second part equals the checksum
// of the whole (the journal checksums a record's header, then its body).
TEST(DurableFile, Crc32IsTheIeeeChecksumAndContinuesAcrossParts) {
  EXPECT_EQ(crc32("123456789"), 0xCBF43926u);
  EXPECT_EQ(crc32(""), 0u);
  EXPECT_EQ(crc32("56789", crc32("1234")), 0xCBF43926u);
  EXPECT_EQ(crc32("", crc32("123456789")), 0xCBF43926u);
}

}  // namespace
}  // namespace catenary::alarm::durable
