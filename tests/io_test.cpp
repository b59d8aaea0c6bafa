// SPDX-License-Identifier: AGPL-3.0-or-later
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "io/image_io.h"
#include "io/point_fields.h"
#include "io/raw_volume.h"
#include "io/transfer_function_json.h"

namespace tet {
namespace {

TEST(RawVolume, DimsAndTypeFromTheFileName) {
  const auto parsed = parseRawFileName("/data/fuel_64x32x16_uint16.raw");
  ASSERT_TRUE(parsed);
  EXPECT_EQ(parsed->first.nx, 64u);
  EXPECT_EQ(parsed->first.ny, 32u);
  EXPECT_EQ(parsed->first.nz, 16u);
  EXPECT_EQ(parsed->second, RawType::kUint16);
  EXPECT_FALSE(parseRawFileName("fuel.raw"));
  EXPECT_FALSE(parseRawFileName("fuel_64x64_uint8.raw"));
  EXPECT_FALSE(parseRawFileName("fuel_64x64x64_int7.raw"));
}

TEST(RawVolume, DecodesLittleEndianSamplesOntoTheGrid) {
  const unsigned char bytes[] = {1, 0, 0, 1, 2, 0, 0, 2, 3, 0, 0, 3, 4, 0, 0, 4};
  RawVolumeOptions options;
  options.spacing = {2, 1, 1};
  const TetMesh mesh =
      rawVolumeFromBytes(bytes, sizeof bytes, GridDims{2, 2, 2}, RawType::kUint16, options, "mem");
  ASSERT_EQ(mesh.vertexCount(), 8u);
  EXPECT_EQ(mesh.scalars()[0], 1.0);
  EXPECT_EQ(mesh.scalars()[1], 256.0);
  EXPECT_EQ(mesh.positions()[1], glm::dvec3(2, 0, 0));
  EXPECT_NEAR(mesh.totalVolume(), 2.0, 1e-15);
  EXPECT_THROW(rawVolumeFromBytes(bytes, 15, GridDims{2, 2, 2}, RawType::kUint16, options, "mem"),
               std::runtime_error);
}

TEST(TransferFunctionJson, ReadsParaViewPresetWithAndWithoutOpacity) {
  const auto tf = parseTransferFunctionJson(
      R"([{"Name":"x","ColorSpace":"Diverging","RGBPoints":[0,0,0,1, 10,1,0,0],
           "Points":[0,0,0.5,0, 10,0.5,0.5,0]}])",
      "preset");
  EXPECT_NEAR(tf.color(5).r, 0.5, 1e-15);
  EXPECT_NEAR(tf.opacity(5), 0.25, 1e-15);
  const auto ramp = parseTransferFunctionJson(R"({"RGBPoints":[2,1,1,1, 4,1,1,1]})", "p");
  EXPECT_EQ(ramp.opacity(2), 0.0);
  EXPECT_NEAR(ramp.opacity(3), 0.5, 1e-15);
  EXPECT_EQ(ramp.opacity(4), 1.0);
}

TEST(TransferFunctionJson, ErrorsNameTheSourceAndTheEntry) {
  try {
    parseTransferFunctionJson(R"({"RGBPoints":[0,1,1,"x"]})", "my.json");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("my.json"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("[3]"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parseTransferFunctionJson("[]", "p"), std::runtime_error);
  EXPECT_THROW(parseTransferFunctionJson(R"({"RGBPoints":[0,1.5,1,1]})", "p"), std::runtime_error);
}

// Found by transfer_function_json_fuzzer: a number beyond double's range made nlohmann-json
// throw out_of_range (a std::logic_error), which escaped as a message without the file.
TEST(TransferFunctionJson, NumberTooLargeForADoubleIsAnErrorNamingTheSource) {
  try {
    parseTransferFunctionJson(R"({"RGBPoints":[1e300,0,0,1, 1e3000,1,1,1]})", "big.json");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("big.json: ", 0), 0u) << what;
    EXPECT_NE(what.find("1e3000"), std::string::npos) << what;
  }
}

TEST(PointFields, SelectsByNameMagnitudeAndComponent) {
  const std::vector<PointField> fields = {{"p", 1, {1, 2}}, {"v", 3, {3, 4, 0, 0, 0, 2}}};
  EXPECT_EQ(selectField(fields, "", 2, "f"), (std::vector<double>{1, 2}));
  EXPECT_EQ(selectField(fields, "v", 2, "f"), (std::vector<double>{5, 2}));
  EXPECT_EQ(selectField(fields, "v:mag", 2, "f"), (std::vector<double>{5, 2}));
  EXPECT_EQ(selectField(fields, "v:1", 2, "f"), (std::vector<double>{4, 0}));
  EXPECT_EQ(selectField(fields, "v:x", 2, "f"), (std::vector<double>{3, 0}));
  EXPECT_EQ(selectField(fields, "v:y", 2, "f"), (std::vector<double>{4, 0}));
  EXPECT_EQ(selectField(fields, "v:z", 2, "f"), (std::vector<double>{0, 2}));
  EXPECT_EQ(selectField(fields, "point:v:z", 2, "f"), (std::vector<double>{0, 2}));
  EXPECT_THROW(selectField(fields, "p:y", 2, "f"), std::runtime_error);  // 1 component
  EXPECT_THROW(selectField(fields, "v:3", 2, "f"), std::runtime_error);
  EXPECT_THROW(selectField(fields, "w", 2, "f"), std::runtime_error);
}

TEST(ImageIo, PngRoundTripQuantisesLinearValuesTo8Bits) {
  const auto path = std::filesystem::temp_directory_path() / "tetrender_io_test.png";
  Image image(3, 2);
  for (int i = 0; i < 6; ++i) {
    float* px = image.pixel(i % 3, i / 3);
    px[0] = 0.1f * i, px[1] = 0.5f, px[2] = 1.0f, px[3] = 0.75f;
  }
  writeImage(path.string(), image, {0.0, 0.0, 1.0}, false);
  const Image back = readImage(path.string());
  ASSERT_EQ(back.width, 3);
  ASSERT_EQ(back.height, 2);
  // C + T·background with T = 0.25 and a blue background.
  EXPECT_NEAR(back.pixel(2, 1)[0], 0.5f, 0.5 / 255 + 1e-6);
  EXPECT_NEAR(back.pixel(2, 1)[2], 1.0f, 0.5 / 255 + 1e-6);
  EXPECT_NEAR(back.pixel(0, 0)[1], 0.5f, 0.5 / 255 + 1e-6);
  std::filesystem::remove(path);
}

TEST(ImageIo, ExrKeepsLinearFloatValuesAndAlpha) {
  const auto path = std::filesystem::temp_directory_path() / "tetrender_io_test.exr";
  Image image(2, 2);
  for (int i = 0; i < 4; ++i) {
    float* px = image.pixel(i % 2, i / 2);
    px[0] = 0.001f * (i + 1), px[1] = 0.3f, px[2] = 0.123456f, px[3] = 0.5f;
  }
  writeImage(path.string(), image, {0.0, 0.0, 0.0}, true);
  const Image back = readImage(path.string());
  ASSERT_EQ(back.width, 2);
  EXPECT_FLOAT_EQ(back.pixel(1, 1)[0], 0.004f);  // float, not quantised to 1/255
  EXPECT_FLOAT_EQ(back.pixel(0, 1)[2], 0.123456f);
  EXPECT_FLOAT_EQ(back.pixel(0, 0)[3], 0.5f);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace tet
