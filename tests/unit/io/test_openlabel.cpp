// OpenLABEL 1.0.0 writer and validating reader: exact round trip, TUMTraf layout, clear errors.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "evfuse/io/openlabel.hpp"

namespace evfuse::io {
namespace {

LabelFile sample() {
  LabelFile f;
  f.annotator = "test";
  f.comment = "two frames";
  f.coordinate_frame = "event_pixels";
  f.sensor_id = "cam";
  f.image_width = 640;
  f.image_height = 480;
  LabelObject car{
      "3", "CAR_003", "CAR", {100.25, 50.5, 40, 20.125}, "cam", true, "PARTIALLY_OCCLUDED", 0.25};
  LabelObject ped{
      "7", "PEDESTRIAN_007", "PEDESTRIAN", {10, 11, 3.5, 4}, "cam", false, "NOT_OCCLUDED", 0};
  f.frames.push_back({0, Microseconds{20000}, "000000.png", {car, ped}});
  car.box.x_center += 1.0 / 3.0;
  f.frames.push_back({1, Microseconds{60000}, "000001.png", {car}});
  f.frames.push_back({2, Microseconds{100000}, "000002.png", {}});
  return f;
}

TEST(OpenLabel, RoundTripIsExact) {
  const LabelFile f = sample();
  const auto back = parse_openlabel(to_openlabel_json(f));
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back.value(), f);
}

TEST(OpenLabel, WritesTumTrafLayout) {
  const auto j = nlohmann::json::parse(to_openlabel_json(sample()));
  const auto& ol = j.at("openlabel");
  EXPECT_EQ(ol["metadata"]["schema_version"], "1.0.0");
  EXPECT_EQ(ol["objects"]["7"]["type"], "PEDESTRIAN");
  const auto& frame = ol["frames"]["0"];
  EXPECT_DOUBLE_EQ(frame["frame_properties"]["timestamp"].get<double>(), 0.02);
  EXPECT_EQ(frame["frame_properties"]["t_us"], 20000);
  const auto& data = frame["objects"]["3"]["object_data"];
  EXPECT_EQ(data["type"], "CAR");
  EXPECT_EQ(data["bbox"][0]["name"], "full_bbox");
  EXPECT_EQ(data["bbox"][0]["val"], nlohmann::json({100.25, 50.5, 40, 20.125}));
  EXPECT_EQ(data["bbox"][0]["attributes"]["boolean"][0]["name"], "moving");
  EXPECT_EQ(data["bbox"][0]["attributes"]["boolean"][0]["val"], true);
  EXPECT_EQ(data["bbox"][0]["attributes"]["text"][0]["val"], "cam");
}

std::string first_error(const std::string& text) {
  const auto r = parse_openlabel(text, "f.json");
  return r.ok() ? std::string("accepted") : r.error().message;
}

TEST(OpenLabel, RejectsInvalidDocumentsWithThePath) {
  auto j = nlohmann::json::parse(to_openlabel_json(sample()));
  EXPECT_NE(first_error("{").find("not valid JSON"), std::string::npos);
  EXPECT_NE(first_error("{}").find("f.json.openlabel: required key missing"), std::string::npos);

  auto bad = j;
  bad["openlabel"]["metadata"]["schema_version"] = "0.3.0";
  EXPECT_NE(first_error(bad.dump()).find("schema_version: expected \"1.0.0\""), std::string::npos);

  bad = j;
  bad["openlabel"]["frames"]["0"]["objects"]["3"]["object_data"]["bbox"][0]["val"] = {1, 2, 3};
  EXPECT_NE(first_error(bad.dump()).find("frames.0.objects.3.object_data.bbox[0].val: expected 4"),
            std::string::npos)
      << first_error(bad.dump());

  bad = j;
  bad["openlabel"]["frames"]["1"]["objects"]["3"]["object_data"].erase("type");
  EXPECT_NE(first_error(bad.dump()).find("frames.1.objects.3.object_data.type: required"),
            std::string::npos);

  bad = j;
  bad["openlabel"]["frames"]["0"]["objects"]["3"]["object_data"]["bbox"][0]["attributes"]["boolean"]
     [0]["val"] = "yes";
  EXPECT_NE(first_error(bad.dump()).find("moving: expected true or false"), std::string::npos);

  bad = j;
  bad["openlabel"]["objects"].erase("7");
  EXPECT_NE(first_error(bad.dump()).find("uid '7' is not declared"), std::string::npos);

  bad = j;
  bad["openlabel"]["frames"]["x1"] = bad["openlabel"]["frames"]["0"];
  EXPECT_NE(first_error(bad.dump()).find("frame key must be an integer"), std::string::npos);

  bad = j;
  bad["openlabel"]["frames"]["0"]["frame_properties"]["timestamp"] = "noon";
  EXPECT_NE(first_error(bad.dump()).find("timestamp: expected a number"), std::string::npos);
}

TEST(OpenLabel, OcclusionLevels) {
  EXPECT_EQ(occlusion_level(0.0), "NOT_OCCLUDED");
  EXPECT_EQ(occlusion_level(0.099), "NOT_OCCLUDED");
  EXPECT_EQ(occlusion_level(0.1), "PARTIALLY_OCCLUDED");
  EXPECT_EQ(occlusion_level(0.5), "MOSTLY_OCCLUDED");
}

TEST(OpenLabel, FileRoundTripAndMissingFile) {
  const auto path = std::filesystem::temp_directory_path() / "evfuse_test_openlabel.json";
  ASSERT_TRUE(write_openlabel(path, sample()).ok());
  const auto back = read_openlabel(path);
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back.value(), sample());
  std::filesystem::remove(path);
  const auto missing = read_openlabel(path);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("cannot read"), std::string::npos);
}

}  // namespace
}  // namespace evfuse::io
