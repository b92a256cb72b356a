#include "web/bridge/device_factory.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "shared/core/error.hpp"

namespace leadtime::bridge {
namespace {

std::string error_of(std::string_view name, const DeviceOptions& options = {}) {
  try {
    (void)make_device(name, options);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(BridgeDeviceFactory, KnowsItsBackends) {
  const auto& list = device_backends();
  ASSERT_EQ(list.size(), 3u);
  EXPECT_EQ(list[0].name, "sim");
  EXPECT_TRUE(list[0].built_in);
  EXPECT_EQ(list[1].name, "joystick");
  EXPECT_EQ(list[2].name, "spacenav");
#if LEADTIME_BRIDGE_HAVE_SDL2
  EXPECT_TRUE(list[1].built_in);
#endif
#if LEADTIME_BRIDGE_HAVE_SPNAV
  EXPECT_TRUE(list[2].built_in);
#endif
}

TEST(BridgeDeviceFactory, MakesTheSimWithItsScript) {
  DeviceOptions o;
  o.script = "push-forward";
  const auto d = make_device("sim", o);
  EXPECT_EQ(d->info().backend, "sim");
  EXPECT_NE(d->info().model.find("push-forward"), std::string::npos);
  o.script = "no-such-script";
  EXPECT_NE(error_of("sim", o).find("--script 'no-such-script'"), std::string::npos) << error_of("sim", o);
}

TEST(BridgeDeviceFactory, AnUnknownBackendListsTheAvailableOnes) {
  const std::string e = error_of("phantom");
  EXPECT_NE(e.find("--device 'phantom': no such backend"), std::string::npos) << e;
  EXPECT_NE(e.find("available: sim"), std::string::npos) << e;
#if LEADTIME_BRIDGE_HAVE_SDL2
  EXPECT_NE(e.find("joystick"), std::string::npos) << e;
#endif
}

TEST(BridgeDeviceFactory, SpacenavWithoutItsDaemonSaysSo) {
#if LEADTIME_BRIDGE_HAVE_SPNAV
  if (std::filesystem::exists("/var/run/spnav.sock")) GTEST_SKIP() << "spacenavd is running here";
  const std::string e = error_of("spacenav");
  EXPECT_NE(e.find("cannot connect to spacenavd"), std::string::npos) << e;
  EXPECT_NE(e.find("is the daemon running?"), std::string::npos) << e;
#else
  EXPECT_NE(error_of("spacenav").find("built without it"), std::string::npos) << error_of("spacenav");
#endif
}

}  // namespace
}  // namespace leadtime::bridge
