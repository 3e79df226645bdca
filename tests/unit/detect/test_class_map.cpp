#include <fstream>

#include <gtest/gtest.h>

#include "evfuse/detect/class_map.hpp"
#include "temp_dir.hpp"

namespace evfuse::detect {
namespace {

std::string error_of(const std::string& text, const testing::TempDir& dir) {
  const auto file = dir.write("classes.yaml", text);
  const auto m = ClassMap::load(file);
  EXPECT_FALSE(m.ok()) << text;
  return m.ok() ? "" : m.error().message;
}

TEST(ClassMap, TumtrafAndLookups) {
  const ClassMap m = ClassMap::tumtraf();
  EXPECT_EQ(m.names, (std::vector<std::string>{"PEDESTRIAN", "BICYCLE", "CAR", "MOTORCYCLE", "BUS",
                                               "TRUCK", "EMERGENCY_VEHICLE"}));
  EXPECT_EQ(m.id("CAR"), 2);
  EXPECT_EQ(m.id("car"), std::nullopt);
  EXPECT_EQ(m.name(6), "EMERGENCY_VEHICLE");
  EXPECT_EQ(m.name(7), "CLASS_7");
  EXPECT_EQ(m.name(-1), "CLASS_-1");
}

TEST(ClassMap, DeployedFileIsTumtraf) {
  const auto m = ClassMap::load(EVFUSE_SOURCE_DIR "/deploy/config/classes.yaml");
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(m->names, ClassMap::tumtraf().names);
}

TEST(ClassMap, LoadsAFile) {
  testing::TempDir dir;
  const auto m = ClassMap::load(dir.write("c.yaml", "# two\nclasses: [CAR, TRAILER_2]\n"));
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(m->names, (std::vector<std::string>{"CAR", "TRAILER_2"}));
}

TEST(ClassMap, ErrorsNameTheFileLineAndKey) {
  testing::TempDir dir;
  const std::string f = (dir.path() / "classes.yaml").string();
  EXPECT_EQ(ClassMap::load(dir.path() / "none.yaml").error().message,
            (dir.path() / "none.yaml").string() + ": class map not found");
  EXPECT_EQ(error_of("names: [CAR]\n", dir),
            f + ": key 'classes': missing (required; see deploy/config/)");
  EXPECT_EQ(error_of("classes: [CAR]\nnames: [BUS]\n", dir),
            f + ":2: key 'names': unknown key (not a setting here)");
  EXPECT_EQ(error_of("# x\nclasses: [CAR, car]\n", dir),
            f + ":2: key 'classes': class 1 'car': expected an upper-case name of A-Z 0-9 _ "
                "(TUMTraf classes)");
  EXPECT_EQ(error_of("classes: [CAR, BUS, CAR]\n", dir),
            f + ":1: key 'classes': class 2 'CAR': given twice");
  EXPECT_EQ(error_of("classes: [CAR, \"\"]\n", dir), f + ":1: key 'classes': class 1 is empty");
  EXPECT_EQ(error_of("classes: []\n", dir),
            f + ":1: key 'classes': expected at least one class name");
  EXPECT_EQ(error_of("classes: CAR\n", dir),
            f + ":1: key 'classes': expected a list, got a scalar");
  EXPECT_EQ(error_of("classes: [CAR\n", dir).rfind(f + ":", 0), 0u);
}

}  // namespace
}  // namespace evfuse::detect
