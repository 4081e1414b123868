// SPDX-License-Identifier: BSD-3-Clause
// mbfuse_png_decode_bench: the colour and depth PNGs of a TUM folder decoded three ways, from
// memory, each frame's files read once: OpenCV's imdecode (libpng, what the readers use), libspng,
// and libdeflate's whole-buffer inflate with a plain unfilter. Prints ms per frame, the ratios,
// and whether every pixel agrees with OpenCV's. Built only where libspng and libdeflate are found:
// neither earned a place in the readers (benchmarks/README.md, "Decoding PNG").
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <libdeflate.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <spng.h>

namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<unsigned char>;

Bytes ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw std::runtime_error(path.string() + ": cannot read");
  return Bytes(std::istreambuf_iterator<char>(in), {});
}

// Colour as BGR (what imread gives), depth as 16-bit in host order.
cv::Mat DecodeWithSpng(const Bytes& png, bool depth) {
  spng_ctx* ctx = spng_ctx_new(0);
  const int format = depth ? SPNG_FMT_PNG : SPNG_FMT_RGB8;
  spng_ihdr ihdr{};
  size_t size = 0;
  int rc = spng_set_png_buffer(ctx, png.data(), png.size());
  if (rc == 0)
    rc = spng_get_ihdr(ctx, &ihdr);
  if (rc == 0)
    rc = spng_decoded_image_size(ctx, format, &size);
  cv::Mat out;
  if (rc == 0) {
    out.create(
        static_cast<int>(ihdr.height), static_cast<int>(ihdr.width), depth ? CV_16UC1 : CV_8UC3);
    rc = size == out.total() * out.elemSize() ? spng_decode_image(ctx, out.data, size, format, 0)
                                              : SPNG_EOVERFLOW;
  }
  spng_ctx_free(ctx);
  if (rc != 0)
    throw std::runtime_error(std::string("libspng: ") + spng_strerror(rc));
  if (!depth)
    cv::cvtColor(out, out, cv::COLOR_RGB2BGR);
  return out;
}

uint32_t BigEndian32(const unsigned char* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | p[3];
}

int Paeth(int a, int b, int c) {
  const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  return pa <= pb && pa <= pc ? a : (pb <= pc ? b : c);
}

// Only what the project's sequences hold: non-interlaced 8-bit RGB and 16-bit grey.
cv::Mat DecodeWithLibdeflate(const Bytes& png, libdeflate_decompressor* inflater) {
  uint32_t width = 0, height = 0;
  int bit_depth = 0, colour_type = -1, interlace = 0;
  Bytes idat;
  for (size_t at = 8; at + 12 <= png.size();) {
    const uint32_t length = BigEndian32(&png[at]);
    if (length > png.size() - at - 12)
      throw std::runtime_error("libdeflate: a chunk runs past the file");
    const unsigned char* tag = &png[at + 4];
    const unsigned char* data = &png[at + 8];
    if (std::memcmp(tag, "IHDR", 4) == 0 && length >= 13) {
      width = BigEndian32(data);
      height = BigEndian32(data + 4);
      bit_depth = data[8];
      colour_type = data[9];
      interlace = data[12];
    } else if (std::memcmp(tag, "IDAT", 4) == 0) {
      idat.insert(idat.end(), data, data + length);
    } else if (std::memcmp(tag, "IEND", 4) == 0) {
      break;
    }
    at += 12 + length;
  }
  const bool rgb8 = colour_type == 2 && bit_depth == 8;
  const bool grey16 = colour_type == 0 && bit_depth == 16;
  if ((!rgb8 && !grey16) || interlace != 0 || width == 0 || height == 0 || width > 1u << 14 ||
      height > 1u << 14)
    throw std::runtime_error("libdeflate: not a non-interlaced 8-bit RGB or 16-bit grey PNG");
  const size_t pixel = rgb8 ? 3 : 2;
  const size_t stride = width * pixel;
  Bytes raw(height * (stride + 1));
  size_t inflated = 0;
  if (libdeflate_zlib_decompress(
          inflater, idat.data(), idat.size(), raw.data(), raw.size(), &inflated) !=
          LIBDEFLATE_SUCCESS ||
      inflated != raw.size())
    throw std::runtime_error("libdeflate: the image data does not inflate to its size");
  cv::Mat out(static_cast<int>(height), static_cast<int>(width), rgb8 ? CV_8UC3 : CV_16UC1);
  Bytes previous(stride, 0), row(stride);
  for (uint32_t y = 0; y < height; ++y) {
    const unsigned char* line = &raw[y * (stride + 1)];
    const int filter = line[0];
    for (size_t x = 0; x < stride; ++x) {
      const int a = x >= pixel ? row[x - pixel] : 0;
      const int b = previous[x];
      const int c = x >= pixel ? previous[x - pixel] : 0;
      const int predictor = filter == 1   ? a
                            : filter == 2 ? b
                            : filter == 3 ? (a + b) / 2
                            : filter == 4 ? Paeth(a, b, c)
                                          : 0;
      row[x] = static_cast<unsigned char>(line[1 + x] + predictor);
    }
    unsigned char* target = out.ptr(static_cast<int>(y));
    for (uint32_t x = 0; x < width; ++x) {
      if (rgb8) {  // RGB to BGR.
        target[3 * x] = row[3 * x + 2];
        target[3 * x + 1] = row[3 * x + 1];
        target[3 * x + 2] = row[3 * x];
      } else {  // Big-endian samples to host order.
        const uint16_t sample = static_cast<uint16_t>((row[2 * x] << 8) | row[2 * x + 1]);
        std::memcpy(target + 2 * x, &sample, 2);
      }
    }
    std::swap(previous, row);
  }
  return out;
}

bool Same(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0.0;
}

std::vector<fs::path> PngsIn(const fs::path& folder) {
  std::vector<fs::path> files;
  for (const fs::directory_entry& entry : fs::directory_iterator(folder)) {
    if (entry.path().extension() == ".png")
      files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

int main(int argc, char** argv) try {
  std::string folder;
  int max_frames = 300;
  CLI::App app{"Decode a TUM folder's PNGs with libpng (OpenCV), libspng and libdeflate."};
  app.add_option("folder", folder, "A TUM RGB-D folder (rgb/*.png, depth/*.png)")->required();
  app.add_option("--frames", max_frames, "Frames to decode")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  const std::vector<fs::path> colour = PngsIn(fs::path(folder) / "rgb");
  const std::vector<fs::path> depth = PngsIn(fs::path(folder) / "depth");
  const size_t frames = std::min({colour.size(), depth.size(), static_cast<size_t>(max_frames)});
  if (frames == 0) {
    std::fprintf(
        stderr, "mbfuse_png_decode_bench: %s has no rgb/ and depth/ PNGs\n", folder.c_str());
    return 1;
  }
  libdeflate_decompressor* inflater = libdeflate_alloc_decompressor();
  double libpng_ms = 0.0, spng_ms = 0.0, deflate_ms = 0.0;
  size_t spng_differ = 0, deflate_differ = 0;
  using Clock = std::chrono::steady_clock;
  const auto ms = [](Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
  };
  for (size_t i = 0; i < frames; ++i) {
    const Bytes colour_png = ReadFile(colour[i]);
    const Bytes depth_png = ReadFile(depth[i]);
    const Clock::time_point t0 = Clock::now();
    const cv::Mat bgr = cv::imdecode(colour_png, cv::IMREAD_COLOR);
    const cv::Mat raw = cv::imdecode(depth_png, cv::IMREAD_ANYDEPTH);
    const Clock::time_point t1 = Clock::now();
    const cv::Mat bgr_spng = DecodeWithSpng(colour_png, false);
    const cv::Mat raw_spng = DecodeWithSpng(depth_png, true);
    const Clock::time_point t2 = Clock::now();
    const cv::Mat bgr_deflate = DecodeWithLibdeflate(colour_png, inflater);
    const cv::Mat raw_deflate = DecodeWithLibdeflate(depth_png, inflater);
    const Clock::time_point t3 = Clock::now();
    libpng_ms += ms(t0, t1);
    spng_ms += ms(t1, t2);
    deflate_ms += ms(t2, t3);
    spng_differ += Same(bgr, bgr_spng) && Same(raw, raw_spng) ? 0 : 1;
    deflate_differ += Same(bgr, bgr_deflate) && Same(raw, raw_deflate) ? 0 : 1;
  }
  libdeflate_free_decompressor(inflater);
  const double n = static_cast<double>(frames);
  std::printf("%zu frames of %s (colour + depth, from memory):\n", frames, folder.c_str());
  std::printf("  libpng (OpenCV)     %6.2f ms/frame\n", libpng_ms / n);
  std::printf("  libspng             %6.2f ms/frame  %.2fx libpng's speed, %zu frames differ\n",
              spng_ms / n,
              libpng_ms / spng_ms,
              spng_differ);
  std::printf("  libdeflate+unfilter %6.2f ms/frame  %.2fx libpng's speed, %zu frames differ\n",
              deflate_ms / n,
              libpng_ms / deflate_ms,
              deflate_differ);
  return spng_differ + deflate_differ == 0 ? 0 : 1;
} catch (const std::exception& e) {
  std::fprintf(stderr, "mbfuse_png_decode_bench: %s\n", e.what());
  return 1;
}
