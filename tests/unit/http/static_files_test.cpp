#include "server/http/static_files.hpp"

#include <gtest/gtest.h>

namespace leadtime::server {
namespace {

TEST(StaticFiles, MapsPathsUnderTheRoot) {
  EXPECT_EQ(resolve_static_path("/srv/web", "/"), std::filesystem::path("/srv/web/index.html"));
  EXPECT_EQ(resolve_static_path("/srv/web", "/assets/app.js"), std::filesystem::path("/srv/web/assets/app.js"));
  EXPECT_EQ(resolve_static_path("/srv/web", "/docs/"), std::filesystem::path("/srv/web/docs/index.html"));
}

TEST(StaticFiles, RefusesPathsThatLeaveTheRoot) {
  for (const char* bad : {"/../etc/passwd", "/assets/../../x", "//etc/passwd", "/a\\b", "relative", ""}) {
    EXPECT_FALSE(resolve_static_path("/srv/web", bad).has_value()) << bad;
  }
}

TEST(StaticFiles, KnowsTheConsoleTypes) {
  EXPECT_EQ(mime_type("index.html"), "text/html; charset=utf-8");
  EXPECT_EQ(mime_type("a/b.js"), "text/javascript; charset=utf-8");
  EXPECT_EQ(mime_type("x.css"), "text/css; charset=utf-8");
  EXPECT_EQ(mime_type("x.bin"), "application/octet-stream");
}

}  // namespace
}  // namespace leadtime::server
