// The PNG writer and a headless EGL frame of the lab through `stoft sim --render`.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "run_stoft.h"
#include "stoft/sim/render.h"

namespace stoft::sim {
namespace {

std::uint32_t be32(const std::uint8_t* p) {
  return (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) | p[3];
}

// Bitwise CRC-32 (no table), independent of the encoder's.
std::uint32_t crc32_bitwise(const std::uint8_t* data, std::size_t n) {
  std::uint32_t c = 0xffffffffU;
  for (std::size_t i = 0; i < n; ++i) {
    c ^= data[i];
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320U & (0U - (c & 1U)));
  }
  return ~c;
}

struct Chunk {
  std::string type;
  std::vector<std::uint8_t> data;
};

// Splits a PNG into chunks, checking each CRC.
std::vector<Chunk> chunks(const std::vector<std::uint8_t>& png) {
  std::vector<Chunk> out;
  const std::uint8_t signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  EXPECT_TRUE(png.size() > 8 && std::equal(signature, signature + 8, png.begin()));
  std::size_t pos = 8;
  while (pos + 12 <= png.size()) {
    const std::uint32_t length = be32(&png[pos]);
    Chunk c;
    c.type.assign(png.begin() + static_cast<std::ptrdiff_t>(pos + 4), png.begin() + static_cast<std::ptrdiff_t>(pos + 8));
    c.data.assign(png.begin() + static_cast<std::ptrdiff_t>(pos + 8),
                  png.begin() + static_cast<std::ptrdiff_t>(pos + 8 + length));
    EXPECT_EQ(be32(&png[pos + 8 + length]), crc32_bitwise(&png[pos + 4], length + 4)) << c.type;
    out.push_back(c);
    pos += 12 + length;
  }
  EXPECT_EQ(pos, png.size());
  return out;
}

// Inflates a zlib stream of stored blocks (all the encoder writes) and checks its Adler-32.
std::vector<std::uint8_t> inflate_stored(const std::vector<std::uint8_t>& z) {
  std::vector<std::uint8_t> out;
  EXPECT_EQ(z[0], 0x78);
  EXPECT_EQ((z[0] * 256 + z[1]) % 31, 0) << "zlib header check";
  std::size_t pos = 2;
  for (bool last = false; !last;) {
    last = (z[pos] & 1) != 0;
    EXPECT_EQ(z[pos] & 6, 0) << "stored block";
    const unsigned len = z[pos + 1] | (z[pos + 2] << 8);
    const unsigned nlen = z[pos + 3] | (z[pos + 4] << 8);
    EXPECT_EQ(len ^ 0xffffU, nlen);
    out.insert(out.end(), z.begin() + static_cast<std::ptrdiff_t>(pos + 5),
               z.begin() + static_cast<std::ptrdiff_t>(pos + 5 + len));
    pos += 5 + len;
  }
  std::uint32_t a = 1, b = 0;
  for (const std::uint8_t byte : out) {
    a = (a + byte) % 65521U;
    b = (b + a) % 65521U;
  }
  EXPECT_EQ(be32(&z[pos]), (b << 16) | a);
  return out;
}

TEST(Png, EncodesRowsExactly) {
  Image image;
  image.width = 300;  // 901 bytes per row: the 65535-byte blocks split rows
  image.height = 200;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      image.rgb.insert(image.rgb.end(), {std::uint8_t(x), std::uint8_t(y), std::uint8_t(x ^ y)});
    }
  }
  const auto parts = chunks(encode_png(image));
  ASSERT_EQ(parts.size(), 3u);
  EXPECT_EQ(parts[0].type, "IHDR");
  EXPECT_EQ(be32(parts[0].data.data()), 300u);
  EXPECT_EQ(be32(parts[0].data.data() + 4), 200u);
  EXPECT_EQ(parts[0].data[8], 8);  // bit depth
  EXPECT_EQ(parts[0].data[9], 2);  // RGB
  EXPECT_EQ(parts[1].type, "IDAT");
  EXPECT_EQ(parts[2].type, "IEND");
  const auto raw = inflate_stored(parts[1].data);
  ASSERT_EQ(raw.size(), 200u * (1 + 900));
  for (int y = 0; y < 200; ++y) {
    EXPECT_EQ(raw[static_cast<std::size_t>(y) * 901], 0) << "filter none";
    EXPECT_TRUE(std::equal(image.rgb.begin() + y * 900, image.rgb.begin() + (y + 1) * 900,
                           raw.begin() + y * 901 + 1));
  }
}

TEST(Render, SimWritesAHeadlessPng) {
  const std::string path = stoft::testing::test_dir() + "/kick.png";
  const auto r = stoft::testing::run_stoft(
      {"sim", "--scenario", "foot-kick", "--angle", "30", "--render", path});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string file = stoft::testing::read_file(path);
  const std::vector<std::uint8_t> png(file.begin(), file.end());
  const auto parts = chunks(png);
  ASSERT_GE(parts.size(), 3u);
  EXPECT_EQ(be32(parts[0].data.data()), 640u);
  EXPECT_EQ(be32(parts[0].data.data() + 4), 480u);
  const auto raw = inflate_stored(parts[1].data);
  ASSERT_EQ(raw.size(), 480u * (1 + 640 * 3));
  // Not a blank frame: the sky, the grass, the ball and the goal differ.
  std::vector<int> seen(256, 0);
  for (std::size_t i = 1; i < raw.size(); i += 3) seen[raw[i]] = 1;
  int distinct = 0;
  for (const int s : seen) distinct += s;
  EXPECT_GT(distinct, 20);
}

TEST(Render, Mp4WithoutFfmpegIsAClearError) {
  if (ffmpeg_available()) GTEST_SKIP() << "ffmpeg is installed";
  const auto r = stoft::testing::run_stoft(
      {"sim", "--scenario", "foot-kick", "--angle", "0", "--render", stoft::testing::test_dir() + "/k.mp4"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err_lines(), 1);
  EXPECT_NE(r.err.find("ffmpeg"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
}

// make deps installs ffmpeg: frames go in, an MP4 with those frames comes out (read back with
// ffprobe, which comes with it).
TEST(Render, TheVideoEncoderWritesAnMp4OfItsFrames) {
  if (!ffmpeg_available()) GTEST_SKIP() << "ffmpeg is not installed (make deps installs it)";
  const std::string path = stoft::testing::test_dir() + "/frames.mp4";
  std::string why;
  auto encoder = VideoEncoder::open(path, 64, 48, 30, &why);
  ASSERT_NE(encoder, nullptr) << why;
  Image frame;
  frame.width = 64;
  frame.height = 48;
  constexpr int kFrames = 12;
  for (int k = 0; k < kFrames; ++k) {
    frame.rgb.assign(64 * 48 * 3, 0);
    for (int y = 0; y < 48; ++y) {
      for (int x = 0; x < 64; ++x) {
        frame.rgb[static_cast<std::size_t>(3 * (64 * y + x))] = static_cast<std::uint8_t>(4 * x);
        frame.rgb[static_cast<std::size_t>(3 * (64 * y + x) + 1)] = static_cast<std::uint8_t>(20 * k);
      }
    }
    ASSERT_TRUE(encoder->add_frame(frame, &why)) << why;
  }
  ASSERT_TRUE(encoder->close(&why)) << why;
  // An ISO base media file: the first box is `ftyp`.
  std::FILE* f = std::fopen(path.c_str(), "rb");
  ASSERT_NE(f, nullptr);
  unsigned char head[8] = {};
  ASSERT_EQ(std::fread(head, 1, 8, f), 8u);
  std::fclose(f);
  EXPECT_EQ(std::string(reinterpret_cast<char*>(head + 4), 4), "ftyp");
  const std::string probe = "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
                            "stream=nb_read_frames,width,height -of csv=p=0 '" + path + "'";
  std::FILE* pipe = ::popen(probe.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  char line[128] = {};
  const bool read = std::fgets(line, sizeof line, pipe) != nullptr;
  ::pclose(pipe);
  ASSERT_TRUE(read);
  EXPECT_EQ(std::string(line).substr(0, std::string(line).find_last_not_of("\r\n") + 1),
            "64,48," + std::to_string(kFrames));
}

}  // namespace
}  // namespace stoft::sim
