// SPDX-License-Identifier: AGPL-3.0-or-later
#include <gtest/gtest.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "io/image_io.h"
#include "io/png_file.h"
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

// The values whose ·255 in float is exactly k + ½ (a tie the quantisation must break as
// OpenImageIO does), for every k, and a few around each.
std::vector<float> roundingTies() {
  std::vector<float> out;
  for (int k = 0; k < 255; ++k) {
    float v = (float(k) + 0.5f) / 255.0f;
    for (int step = 0; step < 4; ++step) v = std::nextafter(v, 0.0f);
    for (int step = 0; step < 9; ++step, v = std::nextafter(v, 1.0f)) out.push_back(v);
  }
  return out;
}

// The filter byte of each row of a PNG (one IDAT stream, 8-bit RGB), by inflating its data.
std::vector<int> rowFilters(const std::vector<uint8_t>& png, int width, int height) {
  std::vector<uint8_t> packed;
  for (size_t at = 8; at + 12 <= png.size();) {
    const uint32_t n = uint32_t(png[at]) << 24 | uint32_t(png[at + 1]) << 16 |
                       uint32_t(png[at + 2]) << 8 | png[at + 3];
    if (std::string(png.begin() + long(at) + 4, png.begin() + long(at) + 8) == "IDAT")
      packed.insert(packed.end(), png.begin() + long(at) + 8, png.begin() + long(at + 8 + n));
    at += 12 + n;
  }
  std::vector<uint8_t> raw(size_t(height) * (size_t(width) * 3 + 1));
  uLongf size = raw.size();
  EXPECT_EQ(uncompress(raw.data(), &size, packed.data(), packed.size()), Z_OK);
  EXPECT_EQ(size, raw.size());
  std::vector<int> out;
  for (int y = 0; y < height; ++y) out.push_back(raw[size_t(y) * (size_t(width) * 3 + 1)]);
  return out;
}

// The PNG this library encodes and the one OpenImageIO's writer makes of the same image decode,
// through OpenImageIO's reader (libpng), to the same pixels: rounding ties, the ends of the
// range, noise and gradients (so that each of the five row filters is taken), and the texts.
TEST(ImageIo, OwnPngEncoderGivesOpenImageIosPixelsAndTexts) {
  const std::vector<float> ties = roundingTies();
  const int width = 97;
  const int tieRows = int((ties.size() + 3 * width - 1) / (3 * width));
  const int height = 6 * tieRows + 6;  // every sixth row holds ties until they run out
  Image image(width, height);
  uint32_t noise = 12345;
  size_t tie = 0;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      float* px = image.pixel(x, y);
      for (int c = 0; c < 3; ++c) {
        noise = noise * 1664525u + 1013904223u;
        const int band = y % 6;
        px[c] = band == 0 && tie < ties.size() ? ties[tie++]
                : band == 1                   ? float(noise >> 8) / float(1 << 24)
                : band == 2                   ? float(x) / float(width - 1)
                : band == 3                   ? float(y) / float(height)
                : band == 4                   ? (x + y + c) % 2 == 0 ? 0.0f : 1.0f
                                              : 0.0f;
        if (band == 5) {
          // Each byte the mean of the ones to its left and above (band 4: 0 or 255), which
          // the Average filter alone predicts exactly; v/255 quantises back to v.
          const int left = x == 0 ? 0 : int(std::lround(image.pixel(x - 1, y)[c] * 255.0f));
          const int above = int(std::lround(image.pixel(x, y - 1)[c] * 255.0f));
          px[c] = float((left + above) / 2) / 255.0f;
        }
      }
      px[3] = 1.0f;
    }
  const ImageTexts texts = {{"tetrender:scene", "{\"mesh\": \"/tmp/f\u00e9e.vtk\"}"},
                            {"tetrender:version", "9.9.9"}};
  const auto dir = std::filesystem::temp_directory_path();
  const auto own = dir / "tetrender_own.png", theirs = dir / "tetrender_oiio.png";
  writeImage(own.string(), image, {0.0, 0.0, 0.0}, false, texts);
  writeImage(theirs.string(), image, {0.0, 0.0, 0.0}, false, texts, PngEncoder::kPlugin);
  const Image a = readImage(own.string()), b = readImage(theirs.string());
  ASSERT_EQ(a.width, width);
  ASSERT_EQ(a.height, height);
  ASSERT_EQ(b.width, width);
  ASSERT_EQ(b.height, height);
  size_t differ = 0;
  for (size_t i = 0; i < a.rgba.size(); ++i) differ += a.rgba[i] != b.rgba[i];
  EXPECT_EQ(differ, 0u);
  EXPECT_EQ(readImageText(own.string(), "tetrender:scene"), texts[0].second);
  EXPECT_EQ(readImageText(own.string(), "tetrender:version"), texts[1].second);

  std::ifstream in(own, std::ios::binary);
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), {});
  const std::vector<int> filters = rowFilters(bytes, width, height);
  for (int type = 0; type < 5; ++type)
    EXPECT_NE(std::find(filters.begin(), filters.end(), type), filters.end()) << type;
  std::filesystem::remove(own);
  std::filesystem::remove(theirs);
}

TEST(ImageIo, OwnPngEncoderRefusesBadSizesAndTexts) {
  const std::vector<float> pixel(3, 0.5f);
  EXPECT_THROW(encodePngRgb8(0, 1, pixel.data(), {}), std::invalid_argument);
  EXPECT_THROW(encodePngRgb8(1, -1, pixel.data(), {}), std::invalid_argument);
  EXPECT_THROW(encodePngRgb8(1, 1, pixel.data(), {{"", "x"}}), std::invalid_argument);
  EXPECT_THROW(encodePngRgb8(1, 1, pixel.data(), {{std::string(80, 'k'), "x"}}),
               std::invalid_argument);
  EXPECT_THROW(encodePngRgb8(1, 1, pixel.data(), {{"k", std::string("a\0b", 3)}}),
               std::invalid_argument);
  EXPECT_FALSE(encodePngRgb8(1, 1, pixel.data(), {{"k", "v"}}).empty());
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
