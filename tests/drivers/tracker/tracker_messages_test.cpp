#include <gtest/gtest.h>

#include "cellbench/tracker/ndi_messages.hpp"
#include "cellbench/tracker/tracker_error.hpp"

namespace {

using namespace cellbench::tracker;  // NOLINT(google-build-using-namespace)

TEST(TrackerMessages, ErrorCodesAreReadable) {
  EXPECT_EQ(ndi_error_message(0x04), "0x04 Invalid CRC calculated for command");
  EXPECT_EQ(ndi_error_message(0x0C), "0x0C Command is invalid while in the current mode");
  EXPECT_EQ(ndi_error_message(0x01), "0x01 Invalid command");
  EXPECT_EQ(ndi_error_message(0xF1), "0xF1 Too much environmental infrared");
  EXPECT_NE(ndi_error_message(0x99).find("unknown"), std::string::npos);
  EXPECT_EQ(ndi_warning_message(0x01), "0x01 Possible hardware fault");
  EXPECT_NE(ndi_warning_message(0x42).find("unknown"), std::string::npos);
}

TEST(TrackerMessages, StatusBitsAreNamed) {
  EXPECT_EQ(describe_system_status(0x0000), "none");
  EXPECT_EQ(describe_system_status(0x0042), "too much external IR, port occupied");
  EXPECT_EQ(describe_port_status(0x71), "occupied, initialised, enabled, out of volume");
}

TEST(TrackerMessages, DeviceErrorNamesTheCommand) {
  const NdiDeviceError e("PENA 0AD", 0x0E);
  EXPECT_EQ(e.code(), 0x0E);
  EXPECT_STREQ(e.what(),
               "tracker refused PENA 0AD: ERROR 0x0E Selected port handle not initialized");
}

}  // namespace
