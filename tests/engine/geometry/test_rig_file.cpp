#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include <gtest/gtest.h>

#include "engine/geometry/rig_file.h"
#include "engine/station/default_rigs.h"

namespace pm {
namespace {

namespace fs = std::filesystem;

class RigFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("pm_rigfile_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  void writeText(const std::string& name, const std::string& text) const {
    std::ofstream(path(name)) << text;
  }
  fs::path dir_;
};

bool bitEqual(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST_F(RigFile, RoundTripsBitExactly) {
  StereoRig rig = defaultSspmeRig();
  // Awkward doubles: values with no short decimal form, tiny and subnormal values. (Negative
  // zero is the one double FileStorage cannot keep: it is written as 0.)
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> u(-1, 1);
  rig.left.K(0, 2) = 320.0 + u(rng) / 3.0;
  rig.right.distortion = {u(rng) * 1e-3, u(rng) / 7.0, 1e-300, 4.9406564584124654e-324, u(rng)};
  rig.right_to_left.t += Vec3(u(rng), u(rng), u(rng)) * 1e-7;
  ASSERT_TRUE(writeRigFile(rig, path("rig.yml")).ok());
  auto back = readRigFile(path("rig.yml"));
  ASSERT_TRUE(back.ok()) << back.message();
  EXPECT_EQ(back->name, rig.name);
  EXPECT_EQ(back->left.width, 640);
  EXPECT_EQ(back->right.height, 480);
  for (int i = 0; i < 9; ++i) {
    EXPECT_TRUE(bitEqual(back->left.K.data()[i], rig.left.K.data()[i]));
    EXPECT_TRUE(bitEqual(back->right.K.data()[i], rig.right.K.data()[i]));
    EXPECT_TRUE(bitEqual(back->right_to_left.R.data()[i], rig.right_to_left.R.data()[i]));
  }
  for (int i = 0; i < 3; ++i)
    EXPECT_TRUE(bitEqual(back->right_to_left.t(i), rig.right_to_left.t(i)));
  ASSERT_EQ(back->right.distortion.size(), rig.right.distortion.size());
  for (size_t i = 0; i < rig.right.distortion.size(); ++i)
    EXPECT_TRUE(bitEqual(back->right.distortion[i], rig.right.distortion[i])) << i;
  // Writing what was read gives the same bytes.
  ASSERT_TRUE(writeRigFile(*back, path("again.yml")).ok());
  std::ifstream a(path("rig.yml")), b(path("again.yml"));
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(a), {}),
            std::string(std::istreambuf_iterator<char>(b), {}));
}

TEST_F(RigFile, MissingKeyIsNamed) {
  ASSERT_TRUE(writeRigFile(defaultSspmeRig(), path("rig.yml")).ok());
  std::ifstream in(path("rig.yml"));
  std::string text(std::istreambuf_iterator<char>(in), {});
  // Drop the right camera's K block (the key line and its matrix lines).
  const auto right = text.find("right:");
  const auto k = text.find("   K:", right);
  const auto dist = text.find("   distortion:", k);
  ASSERT_NE(k, std::string::npos);
  writeText("partial.yml", text.substr(0, k) + text.substr(dist));
  auto r = readRigFile(path("partial.yml"));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("missing key 'right.K'"), std::string::npos) << r.message();
  EXPECT_NE(r.message().find("partial.yml"), std::string::npos);
}

TEST_F(RigFile, WrongFilesGiveClearErrors) {
  auto none = readRigFile(path("nope.yml"));
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.message().find("no such file"), std::string::npos);

  writeText("garbage.yml", "\x89PNG\r\n\x1a\n binary garbage : : [");
  auto garbage = readRigFile(path("garbage.yml"));
  ASSERT_FALSE(garbage.ok());
  EXPECT_NE(garbage.message().find("garbage.yml"), std::string::npos);

  writeText("other.yml", "%YAML:1.0\n---\nM1: 3\n");
  auto other = readRigFile(path("other.yml"));
  ASSERT_FALSE(other.ok());
  EXPECT_NE(other.message().find("missing key 'format'"), std::string::npos) << other.message();

  StereoRig bad = defaultSspmeRig();
  ASSERT_TRUE(writeRigFile(bad, path("bad.yml")).ok());
  std::ifstream in(path("bad.yml"));
  std::string text(std::istreambuf_iterator<char>(in), {});
  const auto pos = text.find("image_width: 640");
  text.replace(pos, 16, "image_width: -640");
  writeText("bad.yml", text);
  auto neg = readRigFile(path("bad.yml"));
  ASSERT_FALSE(neg.ok());
  EXPECT_NE(neg.message().find("image size"), std::string::npos) << neg.message();

  bad.right_to_left.R(0, 0) = 2.0;
  EXPECT_FALSE(writeRigFile(bad, path("notrot.yml")).ok());
  EXPECT_FALSE(fs::exists(path("notrot.yml")));
}

}  // namespace
}  // namespace pm
