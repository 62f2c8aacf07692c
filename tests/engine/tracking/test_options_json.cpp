// Options structs as JSON (options_json.h): one reader for every block of a panel type's options.

#include <string>

#include <gtest/gtest.h>

#include "engine/tracking/panel_type_config.h"
#include "engine/tracking/tracking_options_json.h"

namespace pm {
namespace {

// A nested struct given in part keeps its ENCLOSING struct's defaults, which differ from the
// nested type's own in several places (setup_options.h builds them with designated initializers
// and lambdas). Reading each nested object onto its type's default would lose them.
TEST(OptionsJson, ANestedBlockGivenInPartKeepsItsEnclosingDefaults) {
  const ReinitializationOptions reinit;
  ASSERT_NE(reinit.refine_lk.pyramid_levels, LkOptions{}.pyramid_levels);  // 4 vs 7
  ASSERT_NE(reinit.refinement.corner_model.enabled, MfRefinementOptions{}.corner_model.enabled);
  auto c = panelTypeConfigFromJson(R"({"reinitialization": {"refine_lk": {"window_px": 9},
                                                             "refinement": {"quality_level": 0.03}},
                                       "setup": {"stereo_corner": {"edges": {"min_edgels": 6}}}})");
  ASSERT_TRUE(c.ok()) << c.message();
  EXPECT_EQ(c->reinitialization.refine_lk.window_px, 9);
  EXPECT_EQ(c->reinitialization.refine_lk.pyramid_levels, reinit.refine_lk.pyramid_levels);
  EXPECT_DOUBLE_EQ(c->reinitialization.refinement.quality_level, 0.03);
  EXPECT_FALSE(c->reinitialization.refinement.corner_model.enabled);
  EXPECT_FALSE(c->reinitialization.refinement.hole_centre.enabled);
  EXPECT_EQ(c->reinitialization.stereo_corner.edges.iterations, reinit.stereo_corner.edges.iterations);
  EXPECT_EQ(c->setup.stereo_corner.edges.min_edgels, 6);
  EXPECT_TRUE(c->setup.stereo_corner.edges.enabled);  // StereoCornerOptions' edges, not CornerEdgeOptions{}
  EXPECT_DOUBLE_EQ(c->setup.stereo_corner.edges.arm_length_px, StereoCornerOptions{}.edges.arm_length_px);
}

// A value of the wrong kind is an error naming the input and the key, in every block.
TEST(OptionsJson, WrongKindsAreErrorsNamingTheKey) {
  auto message = [](const std::string& text) {
    auto c = panelTypeConfigFromJson(text, "door.json");
    return c.ok() ? std::string("(accepted)") : c.message();
  };
  EXPECT_EQ(message(R"({"setup": {"refinement": {"window_px": 9.5}}})"),
            "door.json: setup.refinement.window_px: expected an integer");
  EXPECT_EQ(message(R"({"detection": {"arrival_rule": 1}})"), "door.json: detection.arrival_rule: expected true or false");
  EXPECT_EQ(message(R"({"reinitialization": {"search_radius_px": "96"}})"),
            "door.json: reinitialization.search_radius_px: expected a number");
  EXPECT_EQ(message(R"({"setup": {"gate": 4}})"), "door.json: setup.gate: expected an object");
  EXPECT_EQ(message(R"({"tracking": {"lk": {"residual_gate": "x"}}})"),
            "door.json: tracking: lk.residual_gate: expected a number");
  EXPECT_EQ(message(R"({"calibration": {}})"), "door.json: calibration: unknown key");
  // An enum's unknown name: the value and the input are named.
  const std::string camera = message(R"({"detection": {"arrival_camera": "top"}})");
  EXPECT_NE(camera.find("door.json: detection"), std::string::npos) << camera;
  EXPECT_NE(camera.find("\"top\""), std::string::npos) << camera;
  const std::string tri = message(R"({"tracking": {"triangulation": "dlt"}})");
  EXPECT_NE(tri.find("\"dlt\""), std::string::npos) << tri;
  // An integer where a real number is expected is a number.
  auto c = panelTypeConfigFromJson(R"({"setup": {"stereo_lk": {"residual_max": 500}}})");
  ASSERT_TRUE(c.ok()) << c.message();
  EXPECT_DOUBLE_EQ(c->setup.stereo_lk.residual_max, 500.0);
}

// Written and read back, every block is its defaults again, to the bit.
TEST(OptionsJson, DefaultsRoundTripExactly) {
  const std::string text = panelTypeConfigToJson(PanelTypeConfig{});
  auto c = panelTypeConfigFromJson(text);
  ASSERT_TRUE(c.ok()) << c.message();
  EXPECT_EQ(panelTypeConfigToJson(*c), text);
  const std::string tracking = trackingOptionsToJson(TrackingOptions{});
  auto t = trackingOptionsFromJson(tracking);
  ASSERT_TRUE(t.ok()) << t.message();
  EXPECT_EQ(trackingOptionsToJson(*t), tracking);
}

}  // namespace
}  // namespace pm
