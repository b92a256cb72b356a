#include "web/bridge/joystick_device.hpp"

#include <gtest/gtest.h>

#if LEADTIME_BRIDGE_HAVE_SDL2
#include <SDL2/SDL.h>

#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

#include "shared/core/error.hpp"

namespace leadtime::bridge {
namespace {

using namespace std::chrono_literals;

std::vector<std::pair<Uint16, Uint16>> rumbles;

int record_rumble(void*, Uint16 low, Uint16 high) {
  rumbles.emplace_back(low, high);
  return 0;
}

// A game pad made of SDL's own virtual joystick (no /dev/uinput needed).
class JoystickDeviceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(SDL_InitSubSystem(SDL_INIT_GAMECONTROLLER), 0) << SDL_GetError();
    SDL_VirtualJoystickDesc desc{};
    desc.version = SDL_VIRTUAL_JOYSTICK_DESC_VERSION;
    desc.type = SDL_JOYSTICK_TYPE_GAMECONTROLLER;
    desc.naxes = SDL_CONTROLLER_AXIS_MAX;
    desc.nbuttons = SDL_CONTROLLER_BUTTON_MAX;
    desc.name = "Leadtime test pad";
    desc.Rumble = record_rumble;
    index_ = SDL_JoystickAttachVirtualEx(&desc);
    ASSERT_GE(index_, 0) << SDL_GetError();
    pad_ = SDL_JoystickOpen(index_);
    ASSERT_NE(pad_, nullptr) << SDL_GetError();
    // A released trigger rests at the bottom of its travel.
    set_axis(SDL_CONTROLLER_AXIS_TRIGGERLEFT, -32768);
    set_axis(SDL_CONTROLLER_AXIS_TRIGGERRIGHT, -32768);
    rumbles.clear();
  }
  void TearDown() override {
    if (pad_ != nullptr) SDL_JoystickClose(pad_);
    if (index_ >= 0) {
      for (int i = SDL_NumJoysticks() - 1; i >= 0; --i) {
        if (SDL_JoystickIsVirtual(i) == SDL_TRUE) SDL_JoystickDetachVirtual(i);
      }
    }
    SDL_QuitSubSystem(SDL_INIT_GAMECONTROLLER);
  }
  void set_axis(SDL_GameControllerAxis axis, Sint16 value) { SDL_JoystickSetVirtualAxis(pad_, axis, value); }
  void set_button(SDL_GameControllerButton b, bool down) { SDL_JoystickSetVirtualButton(pad_, b, down ? 1 : 0); }
  JoystickParams params() const {
    JoystickParams p;
    p.index = index_;
    return p;
  }

  int index_ = -1;
  SDL_Joystick* pad_ = nullptr;
};

TEST_F(JoystickDeviceTest, OpensThePadByIndexAndNamesIt) {
  JoystickDevice pad(params());
  EXPECT_EQ(pad.info().backend, "joystick");
  EXPECT_EQ(pad.info().model, "Leadtime test pad");
  EXPECT_FALSE(pad.info().renders_force);
  EXPECT_FALSE(pad.info().simulated);
}

TEST_F(JoystickDeviceTest, ACentredPadIsAtTheWorkspaceCentreAndNotEngaged) {
  JoystickDevice pad(params());
  const DeviceState s = pad.read(0ms);
  EXPECT_EQ(s.position_m, Eigen::Vector3d::Zero());
  EXPECT_EQ(s.buttons, 0u);
  EXPECT_FALSE(s.engaged);
}

TEST_F(JoystickDeviceTest, SticksAndTriggersSpanTheWorkspace) {
  JoystickDevice pad(params());
  set_axis(SDL_CONTROLLER_AXIS_LEFTX, 32767);
  set_axis(SDL_CONTROLLER_AXIS_LEFTY, -32768);  // pushed away from the operator
  set_axis(SDL_CONTROLLER_AXIS_TRIGGERRIGHT, 32767);
  DeviceState s = pad.read(0ms);
  EXPECT_NEAR(s.position_m.x(), 0.08, 1e-12);
  EXPECT_NEAR(s.position_m.y(), 0.08, 1e-12);
  EXPECT_NEAR(s.position_m.z(), 0.06, 1e-12);
  set_axis(SDL_CONTROLLER_AXIS_LEFTX, -32768);
  set_axis(SDL_CONTROLLER_AXIS_LEFTY, 32767);
  set_axis(SDL_CONTROLLER_AXIS_TRIGGERRIGHT, -32768);
  set_axis(SDL_CONTROLLER_AXIS_TRIGGERLEFT, 32767);
  s = pad.read(1ms);
  EXPECT_NEAR(s.position_m.x(), -0.08, 1e-12);
  EXPECT_NEAR(s.position_m.y(), -0.08, 1e-12);
  EXPECT_NEAR(s.position_m.z(), -0.06, 1e-12);
}

TEST_F(JoystickDeviceTest, HalfDeflectionIsHalfWayAfterTheDeadZone) {
  JoystickDevice pad(params());
  set_axis(SDL_CONTROLLER_AXIS_LEFTX, 2000);  // 6 %: inside the 8 % dead zone
  EXPECT_EQ(pad.read(0ms).position_m.x(), 0.0);
  set_axis(SDL_CONTROLLER_AXIS_LEFTX, 16384);  // 50 %
  const double u = (16384.0 / 32767.0 - 0.08) / 0.92;
  EXPECT_NEAR(pad.read(1ms).position_m.x(), 0.08 * u, 1e-12);
}

TEST_F(JoystickDeviceTest, ButtonsMapToBitsAndAIsTheDeadMan) {
  JoystickDevice pad(params());
  set_button(SDL_CONTROLLER_BUTTON_B, true);
  set_button(SDL_CONTROLLER_BUTTON_DPAD_LEFT, true);
  DeviceState s = pad.read(0ms);
  EXPECT_EQ(s.buttons, (1u << 1) | (1u << 13));
  EXPECT_FALSE(s.engaged) << "B is not the dead-man switch";
  set_button(SDL_CONTROLLER_BUTTON_A, true);
  s = pad.read(1ms);
  EXPECT_TRUE(s.engaged);
  EXPECT_EQ(s.buttons, (1u << 0) | (1u << 1) | (1u << 13));
  set_button(SDL_CONTROLLER_BUTTON_A, false);
  EXPECT_FALSE(pad.read(2ms).engaged);
}

TEST_F(JoystickDeviceTest, VelocityIsTheFilteredDerivative) {
  JoystickDevice pad(params());
  (void)pad.read(0ms);
  set_axis(SDL_CONTROLLER_AXIS_LEFTX, 32767);  // a step of 8 cm
  const DeviceState first = pad.read(1ms);
  // One 1 ms step of a 15 Hz first-order filter on 80 m/s.
  const double alpha = 1.0 - std::exp(-2.0 * std::numbers::pi * 15.0 * 0.001);
  EXPECT_NEAR(first.velocity_mps.x(), alpha * 80.0, 1e-9);
  double travelled_m = first.velocity_mps.x() * 0.001;
  DeviceState s = first;
  for (int ms = 2; ms <= 500; ++ms) {
    s = pad.read(std::chrono::milliseconds(ms));
    travelled_m += s.velocity_mps.x() * 0.001;
  }
  EXPECT_LT(std::abs(s.velocity_mps.x()), 1e-9) << "still again";
  EXPECT_NEAR(travelled_m, 0.08, 1e-9) << "the filter keeps the distance";
  EXPECT_EQ(s.velocity_mps.y(), 0.0);
}

TEST_F(JoystickDeviceTest, ForceBecomesRumble) {
  JoystickDevice pad(params());
  (void)pad.read(0ms);
  pad.apply_force(Eigen::Vector3d(0.0, 2.5, 0.0));  // half of the 5 N limit
  EXPECT_EQ(pad.rumble_level(), 32768);
  ASSERT_FALSE(rumbles.empty());
  EXPECT_EQ(rumbles.back(), std::make_pair(Uint16{32768}, Uint16{32768}));
  pad.apply_force(Eigen::Vector3d(0.0, 2.51, 0.0));
  EXPECT_EQ(pad.rumble_level(), 32768) << "a change too small to send";
  pad.apply_force(Eigen::Vector3d(30.0, 0.0, 0.0));
  EXPECT_EQ(pad.rumble_level(), 65535) << "full at and above the limit";
  pad.apply_force(Eigen::Vector3d::Zero());
  EXPECT_EQ(pad.rumble_level(), 0);
  EXPECT_EQ(rumbles.back(), std::make_pair(Uint16{0}, Uint16{0}));
}

TEST_F(JoystickDeviceTest, ABadIndexNamesTheFlag) {
  JoystickParams p = params();
  p.index = 7;
  try {
    JoystickDevice pad(p);
    ADD_FAILURE() << "opened a pad that is not there";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--joystick-index 7: SDL finds"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace leadtime::bridge

#else
TEST(JoystickDevice, NotBuiltIn) { GTEST_SKIP() << "built without SDL2: no joystick backend"; }
#endif
